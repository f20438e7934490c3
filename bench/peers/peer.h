#pragma once
//! \file peer.h
//! The simplifiers the peer benchmark compares, behind one signature: same input mesh, same
//! vertex budget, a result mesh in the input's frame and the time the simplification took.

#include <cstddef>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::peers
{

enum class Method
{
    citylod,            //!< the paper's pipeline: filter, segment, hierarchical collapse
    citylod_no_filter,  //!< ablation: no bilateral filtering
    citylod_gh,         //!< ablation: plain Garland-Heckbert quadrics on citylod's engine
    cgal_gh,            //!< CGAL Surface_mesh_simplification, Garland-Heckbert plane policies
    cgal_lt,            //!< CGAL Surface_mesh_simplification, Lindstrom-Turk cost and placement
    meshopt,            //!< meshoptimizer's meshopt_simplify
};

[[nodiscard]] const char* to_string(Method method);
[[nodiscard]] const std::vector<Method>& all_methods();

struct PeerResult
{
    Mesh mesh;
    double seconds = 0.0;  //!< simplification only (no I/O, no conversion)
    bool ok = false;
    std::string error;
};

//! Simplifies a copy of \p input to at most \p target_vertices vertices (as close as the method
//! gets; meshoptimizer only takes an index budget, so it is searched for the vertex budget).
[[nodiscard]] PeerResult run_peer(Method method, const Mesh& input, std::size_t target_vertices);

PeerResult run_cgal(const Mesh& input, std::size_t target_vertices, bool lindstrom_turk);
PeerResult run_meshopt(const Mesh& input, std::size_t target_vertices);
//! One meshopt_simplify call with an index budget, no search: what a user who sets the budget pays.
PeerResult run_meshopt_once(const Mesh& input, std::size_t target_indices);
PeerResult run_citylod(const Mesh& input, std::size_t target_vertices, Method variant);

//! Indexed triangles of a mesh (positions relative to the mesh's origin), and back.
struct TriangleSoup
{
    std::vector<double> positions;  //!< x,y,z per vertex
    std::vector<unsigned> indices;  //!< 3 per triangle
};
[[nodiscard]] TriangleSoup to_soup(const Mesh& mesh);
[[nodiscard]] Mesh from_soup(const TriangleSoup& soup, const Vec3d& origin);

}  // namespace citylod::peers
