// read_soup's back end: the triangle list build_mesh would turn into an OpenMesh mesh, taken from
// the repaired topology directly.
//
// Without cut edges (no non-manifold and no non-orientable edge) the repair's twins are final and
// assemble_mesh's direct build always succeeds: every edge keeps at most two faces running
// opposite ways and each vertex copy is one fan, a path or a cycle of corners. Its vertices, faces
// and boundary are then those of the twins: a vertex is on the boundary when a half-edge at it has
// no twin. With cut edges the assembly may still fall back to add_face and detach faces; rather
// than reproduce that, the mesh is built and read back, so both readers agree in every case.

#include <algorithm>

#include "detail/io_build.h"

namespace citylod::detail
{
namespace
{

void from_topology(const CleanedTopology& cleaned, const LocalPoints& local, LoadedSoup& out)
{
    const RepairedTopology& topology = cleaned.topology;
    out.points.reserve(topology.vertex_source.size());
    for (std::uint32_t source : topology.vertex_source)
    {
        out.points.push_back(local[source]);
    }
    out.triangles.assign(topology.triangles.begin(), topology.triangles.end());
    std::vector<std::uint8_t> boundary(topology.vertex_source.size(), 0);
    for (std::size_t h = 0; h < topology.twin.size(); ++h)
    {
        if (topology.twin[h] == kNoIndex)
        {
            const Triangle& t = topology.triangles[h / 3];
            boundary[t[h % 3]] = 1;
            boundary[t[(h + 1) % 3]] = 1;
        }
    }
    for (std::size_t v = 0; v < boundary.size(); ++v)
    {
        if (boundary[v] != 0)
        {
            out.boundary_vertices.push_back(static_cast<std::uint32_t>(v));
        }
    }
}

void from_mesh(const Mesh& mesh, LoadedSoup& out)
{
    out.points.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices())
    {
        out.points.push_back(mesh.point(v));
        if (mesh.is_boundary(v))
        {
            out.boundary_vertices.push_back(static_cast<std::uint32_t>(v.idx()));
        }
    }
    out.triangles.reserve(mesh.n_faces());
    for (auto f : mesh.faces())
    {
        std::array<std::uint32_t, 3> t{};
        std::size_t k = 0;
        for (auto v : mesh.fv_range(f))
        {
            t[k++] = static_cast<std::uint32_t>(v.idx());
        }
        out.triangles.push_back(t);
    }
}

}  // namespace

Status build_cleaned_soup(const PolygonSoup& soup, std::string_view name,
                          const ReadOptions& options, LoadedSoup& out)
{
    CleanedTopology cleaned;
    Status status = clean_and_repair(soup, name, options, out.report, cleaned);
    if (!status)
    {
        return status;
    }
    out.origin = cleaned.origin;
    const LocalPoints local{soup.points, cleaned.origin};
    if (!cleaned.topology.twin.empty())
    {
        from_topology(cleaned, local, out);
        return Status::success();
    }
    Mesh mesh;
    assemble_mesh(cleaned.topology, local, mesh, out.report);
    from_mesh(mesh, out);
    return Status::success();
}

}  // namespace citylod::detail
