// CGAL's edge collapse with Garland-Heckbert plane quadrics or Lindstrom-Turk, stopped at a vertex
// budget. CGAL's stop predicates count edges, so a visitor counts collapses to know the vertices.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <chrono>
#include <cstddef>
#include <exception>

#include "peer.h"

namespace citylod::peers
{
namespace
{

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

struct CollapseCounter : SMS::Edge_collapse_visitor_base<SurfaceMesh>
{
    std::size_t* collapses = nullptr;
    void OnCollapsed(const SMS::Edge_profile<SurfaceMesh>&, SurfaceMesh::Vertex_index)
    {
        ++*collapses;
    }
};

struct VertexBudget
{
    std::size_t initial_vertices = 0;
    std::size_t target_vertices = 0;
    const std::size_t* collapses = nullptr;

    template <class Profile>
    bool operator()(const double&, const Profile&, std::size_t, std::size_t) const
    {
        return initial_vertices - *collapses <= target_vertices;
    }
};

SurfaceMesh to_cgal(const Mesh& input)
{
    SurfaceMesh mesh;
    const TriangleSoup soup = to_soup(input);
    std::vector<SurfaceMesh::Vertex_index> handles;
    for (std::size_t i = 0; i + 2 < soup.positions.size(); i += 3)
    {
        handles.push_back(mesh.add_vertex(
            Kernel::Point_3(soup.positions[i], soup.positions[i + 1], soup.positions[i + 2])));
    }
    for (std::size_t i = 0; i + 2 < soup.indices.size(); i += 3)
    {
        mesh.add_face(handles[soup.indices[i]], handles[soup.indices[i + 1]],
                      handles[soup.indices[i + 2]]);
    }
    return mesh;
}

Mesh from_cgal(const SurfaceMesh& mesh, const Vec3d& origin)
{
    TriangleSoup soup;
    std::vector<unsigned> remap(mesh.num_vertices() + mesh.number_of_removed_vertices(), 0);
    for (const auto v : mesh.vertices())
    {
        remap[v.idx()] = static_cast<unsigned>(soup.positions.size() / 3);
        const auto& p = mesh.point(v);
        soup.positions.insert(soup.positions.end(), {p.x(), p.y(), p.z()});
    }
    for (const auto f : mesh.faces())
    {
        for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
        {
            soup.indices.push_back(remap[v.idx()]);
        }
    }
    return from_soup(soup, origin);
}

}  // namespace

PeerResult run_cgal(const Mesh& input, std::size_t target_vertices, bool lindstrom_turk)
{
    PeerResult result;
    try
    {
        SurfaceMesh mesh = to_cgal(input);
        std::size_t collapses = 0;
        CollapseCounter visitor;
        visitor.collapses = &collapses;
        const VertexBudget stop{mesh.number_of_vertices(), target_vertices, &collapses};
        const auto start = std::chrono::steady_clock::now();
        if (lindstrom_turk)
        {
            SMS::edge_collapse(mesh, stop,
                               CGAL::parameters::get_cost(SMS::LindstromTurk_cost<SurfaceMesh>())
                                   .get_placement(SMS::LindstromTurk_placement<SurfaceMesh>())
                                   .visitor(visitor));
        }
        else
        {
            SMS::GarlandHeckbert_plane_policies<SurfaceMesh, Kernel> policies(mesh);
            SMS::edge_collapse(mesh, stop,
                               CGAL::parameters::get_cost(policies.get_cost())
                                   .get_placement(policies.get_placement())
                                   .visitor(visitor));
        }
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        mesh.collect_garbage();
        result.mesh = from_cgal(mesh, mesh_origin(input));
        result.ok = true;
    }
    catch (const std::exception& error)
    {
        result.error = error.what();
    }
    return result;
}

}  // namespace citylod::peers
