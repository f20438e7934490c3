#pragma once
// The parallel sweeps of one filter iteration (Li & Nan 2021, section 3.1). Each sweep is a Jacobi
// pass: element i reads the previous state and writes only its own slot; per-block partial results
// go to block arrays indexed by detail::for_each_block's fixed blocks.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

#include "detail/filter_geometry.h"
#include "detail/filter_grid.h"
#include "detail/filter_topology.h"

namespace citylod::detail
{

// Constants of eq. (2) for one iteration.
struct NormalKernel
{
    double cos_theta = 0.0;           // neighbourhood test, dot > cos theta
    double inverse_beta_scale = 0.0;  // 1 / (1 - cos theta)^2
    double inverse_two_sigma2 = 0.0;  // 1 / (2 sigma_dist^2)
    bool use_alpha = true;
    bool use_beta = true;
};

// Per-block partial results, sized for the larger of the face and vertex block counts.
struct BlockPartials
{
    std::vector<double> sum;
    std::vector<double> max;
    std::vector<std::size_t> count;

    void resize(std::size_t blocks)
    {
        sum.assign(blocks, 0.0);
        max.assign(blocks, 0.0);
        count.assign(blocks, 0);
    }
};

// Eq. (1) normals, areas, centroids and perimeters from \p points. A degenerate face keeps the
// normal it had in \p faces. Per block: sum = perimeter sum, count = degenerate faces.
void compute_face_geometry(const FilterTopology& topology, std::span<const Vec3d> points,
                           std::span<FaceGeometry> faces, BlockPartials& partials);

// Centroids only (between inner vertex sweeps).
void update_centroids(const FilterTopology& topology, std::span<const Vec3d> points,
                      std::span<FaceGeometry> faces);

// Copies the filtered normals into \p faces, as the input of a further filtering pass.
void adopt_filtered_normals(const FilterTopology& topology, std::span<const Vec3d> filtered,
                            std::span<FaceGeometry> faces);

// Median over faces of the per-face mean (1 - n_i . n_j) over vertex-neighbours with defined
// normals, as an angle in degrees. \p scratch holds one value per face.
[[nodiscard]] double normal_dispersion_deg(const FilterTopology& topology,
                                           std::span<const FaceGeometry> faces,
                                           std::vector<double>& scratch);

// Eq. (3) over the adaptive topological neighbourhood.
void filter_normals_topological(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                                const NormalKernel& kernel, std::span<Vec3d> filtered);

// Eq. (3) over the isotropic geometric neighbourhood: faces whose centroid is within \p radius.
void filter_normals_geometric(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                              const FaceGrid& grid, double radius, const NormalKernel& kernel,
                              std::span<Vec3d> filtered);

// Eq. (5), Jacobi: \p out = \p in + displacement, using the centroids in \p faces (of \p in).
// Per block: sum and max of |out - reference| over the vertices.
void update_vertices(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                     std::span<const Vec3d> filtered, std::span<const Vec3d> in,
                     std::span<const Vec3d> reference, std::span<Vec3d> out,
                     BlockPartials& partials);

// Per face, the area-weighted normal (unnormalised) of the faces sharing a vertex with it, each
// counted once per shared vertex: the direction of the surface around the face, which a single
// noise spike does not turn.
void neighbourhood_normals(const FilterTopology& topology, std::span<const Vec3d> points,
                           std::span<Vec3d> out);

// Keeps the vertex update of eq. (5) from folding faces over: a face whose normal in \p out turns
// by more than 90 degrees against its \p reference direction (the input's neighbourhood normal)
// while it agreed with it in \p in is folded, and the moves of its corners are halved, a few
// rounds, then undone, until no face is folded. Jacobi rounds (flags from the current state, then
// each vertex writes its own slot), so the result does not depend on the thread count. \p folded
// holds one flag per face. Returns true when a vertex was moved back (the displacement partials
// of update_vertices are then stale).
[[nodiscard]] bool unfold_vertex_moves(const FilterTopology& topology,
                                       std::span<const Vec3d> reference, std::span<const Vec3d> in,
                                       std::span<Vec3d> out, std::span<std::uint8_t> folded);

// Per block: sum and max of |out - reference| over the vertices.
void update_vertices(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                     std::span<const Vec3d> filtered, std::span<const Vec3d> in,
                     std::span<const Vec3d> reference, std::span<Vec3d> out,
                     BlockPartials& partials);

// Keeps the vertex update of eq. (5) from folding faces over: a face whose normal in \p out turns
// by more than 90 degrees against its filtered normal while it agreed with it in \p in is folded,
// and the moves of its corners are halved, a few rounds, then undone, until no face is folded.
// Jacobi rounds (flags from the current state, then each vertex writes its own slot), so the result
// does not depend on the thread count. \p folded holds one flag per face. Returns true when a
// vertex was moved back (the displacement partials of update_vertices are then stale).
[[nodiscard]] bool unfold_vertex_moves(const FilterTopology& topology,
                                       std::span<const Vec3d> filtered, std::span<const Vec3d> in,
                                       std::span<Vec3d> out, std::span<std::uint8_t> folded);

// Per block: sum and max of |out - reference| over the free vertices, count of free vertices (the
// partials update_vertices writes).
void displacement_partials(const FilterTopology& topology, std::span<const Vec3d> out,
                           std::span<const Vec3d> reference, BlockPartials& partials);

}  // namespace citylod::detail
