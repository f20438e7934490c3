// The OpenMesh mesh of a repaired topology.
//
// The repair leaves an oriented 2-manifold: every edge has one face, or two running opposite ways,
// and the faces around every vertex form one fan. For such a triangle list the halfedge structure
// is fully determined, so it is built directly through OpenMesh's low-level kernel calls (new_edge,
// new_face, set_next_halfedge_handle ...), with the twins the repair already knows, instead of
// add_face, which re-derives the same adjacency with circulator searches and boundary relinking.
// On a 1.5M-triangle grid this takes 0.3 s against 0.65 s for add_face + update_face_normals(),
// the largest single step of a read. The result is checked as it is built (each twin pair runs
// opposite ways, one boundary gap per vertex, each vertex's circulation reaches all its faces); if
// anything is off, the mesh is rebuilt with add_face, which gives any face it still refuses its own
// vertex copies (counted as faces_detached).

#include "detail/io_build.h"
#include "detail/io_edges.h"

namespace citylod::detail
{
namespace
{

Vec3d unit_normal(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const Vec3d n = OpenMesh::cross(b - a, c - a);
    const double length = n.norm();
    return length > 0.0 ? n / length : Vec3d(0.0, 0.0, 0.0);
}

void add_vertices(const RepairedTopology& topology, const LocalPoints& points, Mesh& mesh)
{
    mesh.reserve(topology.vertex_source.size(), topology.edge_bound, topology.triangles.size());
    for (std::uint32_t source : topology.vertex_source)
    {
        mesh.add_vertex(points[source]);
    }
}

// The twins the repair did not provide, from the edges of the final triangles; false when an edge
// has more than two faces or two running the same way.
bool find_twins(const RepairedTopology& topology, std::vector<std::uint32_t>& twin)
{
    const VertexCorners vc = vertex_corners(topology.triangles, topology.vertex_source.size());
    twin.assign(3 * topology.triangles.size(), kNoIndex);
    bool manifold = true;
    for_each_edge(
        topology.triangles, vc,
        [&](std::uint32_t /*v*/, std::span<const EdgeUse> uses)
        {
            if (uses.size() > 2 || (uses.size() == 2 && uses[0].forward == uses[1].forward))
            {
                manifold = false;
            }
            else if (uses.size() == 2)
            {
                twin[uses[0].halfedge] = uses[1].halfedge;
                twin[uses[1].halfedge] = uses[0].halfedge;
            }
        });
    return manifold;
}

// False (mesh half built) when the triangles are not an oriented manifold after all.
bool build_directly(const RepairedTopology& topology, std::span<const std::uint32_t> twin,
                    const LocalPoints& points, Mesh& mesh)
{
    const std::span<const Triangle> triangles = topology.triangles;
    const std::size_t vertex_count = topology.vertex_source.size();
    add_vertices(topology, points, mesh);

    // Edges in face order, as add_face would create them; halfedge[3 f + s] is the OpenMesh
    // halfedge of the triangles' half-edge 3 f + s.
    std::vector<int> halfedge(3 * triangles.size(), -1);
    for (std::uint32_t h = 0; h < halfedge.size(); ++h)
    {
        if (halfedge[h] >= 0)
        {
            continue;
        }
        const Triangle& t = triangles[face_of(h)];
        const std::uint32_t from = t[slot_of(h)];
        const std::uint32_t to = t[next_slot(slot_of(h))];
        const HalfedgeHandle forward =
            mesh.new_edge(VertexHandle(static_cast<int>(from)), VertexHandle(static_cast<int>(to)));
        halfedge[h] = forward.idx();
        const std::uint32_t g = twin[h];
        if (g != kNoIndex)
        {
            const Triangle& u = triangles[face_of(g)];
            if (twin[g] != h || halfedge[g] >= 0 || u[slot_of(g)] != to ||
                u[next_slot(slot_of(g))] != from)
            {
                return false;
            }
            halfedge[g] = mesh.opposite_halfedge_handle(forward).idx();
        }
    }

    std::vector<int> out(vertex_count, -1);  // an outgoing halfedge of each vertex
    std::vector<std::size_t> corners(vertex_count, 0);
    for (std::size_t f = 0; f < triangles.size(); ++f)
    {
        const FaceHandle face = mesh.new_face();
        const int* h = halfedge.data() + 3 * f;
        for (std::uint32_t s = 0; s < 3; ++s)
        {
            mesh.set_face_handle(HalfedgeHandle(h[s]), face);
            mesh.set_next_halfedge_handle(HalfedgeHandle(h[s]), HalfedgeHandle(h[next_slot(s)]));
            const std::uint32_t v = triangles[f][s];
            ++corners[v];
            if (out[v] < 0)
            {
                out[v] = h[s];
            }
        }
        // As add_face does: the face's halfedge ends at corner 0, so its vertex circulator (which
        // reports the halfedges' targets) lists the corners in their input order.
        mesh.set_halfedge_handle(face, HalfedgeHandle(h[2]));
    }

    // Boundary halfedges: at most one leaves each vertex (one fan), and it follows the one that
    // arrives there. A boundary vertex points at its boundary halfedge, as OpenMesh expects.
    const auto halfedge_count = static_cast<int>(mesh.n_halfedges());
    std::vector<int> boundary_out(vertex_count, -1);
    for (int i = 0; i < halfedge_count; ++i)
    {
        const HalfedgeHandle h(i);
        if (mesh.face_handle(h).is_valid())
        {
            continue;
        }
        int& slot = boundary_out[static_cast<std::size_t>(mesh.from_vertex_handle(h).idx())];
        if (slot >= 0)
        {
            return false;
        }
        slot = i;
    }
    for (int i = 0; i < halfedge_count; ++i)
    {
        const HalfedgeHandle h(i);
        if (!mesh.face_handle(h).is_valid())
        {
            const int next = boundary_out[static_cast<std::size_t>(mesh.to_vertex_handle(h).idx())];
            if (next < 0)
            {
                return false;
            }
            mesh.set_next_halfedge_handle(h, HalfedgeHandle(next));
        }
    }
    for (std::size_t v = 0; v < vertex_count; ++v)
    {
        if (out[v] < 0)
        {
            return false;
        }
        const int outgoing = boundary_out[v] >= 0 ? boundary_out[v] : out[v];
        mesh.set_halfedge_handle(VertexHandle(static_cast<int>(v)), HalfedgeHandle(outgoing));
    }

    // One fan per vertex: circulating from its halfedge reaches all of its faces.
    for (std::size_t v = 0; v < vertex_count; ++v)
    {
        const HalfedgeHandle first = mesh.halfedge_handle(VertexHandle(static_cast<int>(v)));
        std::size_t faces = 0;
        std::size_t steps = 0;
        HalfedgeHandle h = first;
        do
        {
            faces += mesh.face_handle(h).is_valid() ? 1U : 0U;
            h = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(h));
        } while (h != first && ++steps <= corners[v] + 1);
        if (faces != corners[v] || h != first)
        {
            return false;
        }
    }
    return true;
}

void build_with_add_face(const RepairedTopology& topology, const LocalPoints& points, Mesh& mesh,
                         LoadReport& report)
{
    add_vertices(topology, points, mesh);
    for (const Triangle& t : topology.triangles)
    {
        const VertexHandle a(static_cast<int>(t[0]));
        const VertexHandle b(static_cast<int>(t[1]));
        const VertexHandle c(static_cast<int>(t[2]));
        if (!mesh.add_face(a, b, c).is_valid())
        {
            // Keep the face on its own vertex copies rather than lose it.
            mesh.add_face(mesh.add_vertex(mesh.point(a)), mesh.add_vertex(mesh.point(b)),
                          mesh.add_vertex(mesh.point(c)));
            ++report.faces_detached;
        }
    }
}

}  // namespace

void assemble_mesh(const RepairedTopology& topology, const LocalPoints& points, Mesh& mesh,
                   LoadReport& report)
{
    std::vector<std::uint32_t> found;
    const bool have_twins = !topology.twin.empty() || find_twins(topology, found);
    if (!have_twins ||
        !build_directly(topology, topology.twin.empty() ? found : topology.twin, points, mesh))
    {
        mesh.clear();
        build_with_add_face(topology, points, mesh, report);
    }
    // Face f is triangle f on both paths. Normals from the triangle list are much faster than
    // update_face_normals()'s circulators and the same up to rounding.
    for (std::size_t f = 0; f < topology.triangles.size(); ++f)
    {
        const Triangle& t = topology.triangles[f];
        const FaceHandle face(static_cast<int>(f));
        const auto corner = [&](std::uint32_t v)
        { return mesh.point(VertexHandle(static_cast<int>(v))); };
        mesh.set_normal(face, unit_normal(corner(t[0]), corner(t[1]), corner(t[2])));
    }
}

}  // namespace citylod::detail
