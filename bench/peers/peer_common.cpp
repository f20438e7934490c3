#include <chrono>
#include <utility>

#include "peer.h"

namespace citylod::peers
{

const char* to_string(Method method)
{
    switch (method)
    {
        case Method::citylod:
            return "citylod";
        case Method::citylod_no_filter:
            return "citylod --no-filter";
        case Method::citylod_gh:
            return "citylod --metric gh";
        case Method::cgal_gh:
            return "CGAL GH";
        case Method::cgal_lt:
            return "CGAL LT";
        case Method::meshopt:
            return "meshoptimizer";
    }
    return "?";
}

const std::vector<Method>& all_methods()
{
    static const std::vector<Method> methods{Method::citylod,    Method::citylod_no_filter,
                                             Method::citylod_gh, Method::cgal_gh,
                                             Method::cgal_lt,    Method::meshopt};
    return methods;
}

PeerResult run_peer(Method method, const Mesh& input, std::size_t target_vertices)
{
    switch (method)
    {
        case Method::cgal_gh:
            return run_cgal(input, target_vertices, false);
        case Method::cgal_lt:
            return run_cgal(input, target_vertices, true);
        case Method::meshopt:
            return run_meshopt(input, target_vertices);
        default:
            return run_citylod(input, target_vertices, method);
    }
}

TriangleSoup to_soup(const Mesh& mesh)
{
    TriangleSoup soup;
    std::vector<unsigned> remap(mesh.n_vertices(), ~0U);
    for (const auto v : mesh.vertices())
    {
        remap[v.idx()] = static_cast<unsigned>(soup.positions.size() / 3);
        const auto& p = mesh.point(v);
        soup.positions.insert(soup.positions.end(), {p[0], p[1], p[2]});
    }
    for (const auto f : mesh.faces())
    {
        for (const auto v : mesh.fv_range(f))
        {
            soup.indices.push_back(remap[v.idx()]);
        }
    }
    return soup;
}

Mesh from_soup(const TriangleSoup& soup, const Vec3d& origin)
{
    Mesh mesh;
    std::vector<VertexHandle> handles;
    handles.reserve(soup.positions.size() / 3);
    for (std::size_t i = 0; i + 2 < soup.positions.size(); i += 3)
    {
        handles.push_back(mesh.add_vertex(
            Vec3d(soup.positions[i], soup.positions[i + 1], soup.positions[i + 2])));
    }
    for (std::size_t i = 0; i + 2 < soup.indices.size(); i += 3)
    {
        // A peer may return a triangle OpenMesh cannot add (complex edge); the benchmark measures
        // the rest rather than failing the whole case.
        (void)mesh.add_face(handles[soup.indices[i]], handles[soup.indices[i + 1]],
                            handles[soup.indices[i + 2]]);
    }
    for (const auto v : mesh.vertices())
    {
        if (mesh.is_isolated(v))
        {
            mesh.delete_vertex(v, false);
        }
    }
    mesh.garbage_collection();
    set_mesh_origin(mesh, origin);
    return mesh;
}

}  // namespace citylod::peers
