// Simplifies a tetrahedron through the installed library; exits 0 when the core ran and kept a
// valid mesh.
#include <citylod/core/simplify.h>
#include <cstdio>

int main()
{
    citylod::Mesh mesh;
    const auto a = mesh.add_vertex({0, 0, 0});
    const auto b = mesh.add_vertex({1, 0, 0});
    const auto c = mesh.add_vertex({0, 1, 0});
    const auto d = mesh.add_vertex({0, 0, 1});
    mesh.add_face(a, c, b);
    mesh.add_face(a, b, d);
    mesh.add_face(b, c, d);
    mesh.add_face(c, a, d);
    const auto report = citylod::simplify(mesh);
    std::printf("%s: %zu vertices\n", report.ok() ? "ok" : report.status.detail.c_str(),
                mesh.n_vertices());
    return report.ok() && mesh.n_vertices() == 4 ? 0 : 1;
}
