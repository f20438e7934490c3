#pragma once
// The pieces of segment() (segment.cpp), each in its own file:
//   segment_grow.cpp     face topology arrays and region growing (Algorithm 1, steps 1-10)
//   segment_refine.cpp   region graph, small-region reassignment (eq. 6), coplanar merging
//   segment_regularize.cpp  snapping noisy planes to vertical, horizontal and main azimuths
//   segment_contour.cpp  contour edges, intersection lines and vertex projection

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/segment.h"

#include "segment_moments.h"

namespace citylod::detail
{

// Flat per-face arrays: the hot loops never touch OpenMesh handles or properties.
struct FaceTopology
{
    std::vector<std::array<std::uint32_t, 3>> corners;    // vertex indices
    std::vector<std::array<std::int32_t, 3>> neighbours;  // face across each edge, -1 = none
    std::vector<Vec3d> normals;                           // input normals, non-finite -> 0
    std::vector<double> areas;
    std::vector<std::uint8_t> active;  // 0 for deleted faces
};

// Builds the arrays from the mesh (parallel, each face writes its own slot).
[[nodiscard]] FaceTopology build_face_topology(const Mesh& mesh,
                                               std::span<const Vec3d> face_normals);

// Region growing over edge-adjacent faces; returns the number of regions and fills \p region
// (-1 for inactive faces only: every active face gets a region).
[[nodiscard]] std::int32_t grow_regions(const FaceTopology& faces, double angle_tolerance_deg,
                                        SeedOrder seed_order, std::vector<std::int32_t>& region);

// The faces of each region, contiguous and in face order (CSR).
struct RegionFaces
{
    std::vector<std::uint32_t> offsets;  // one more than the regions
    std::vector<std::uint32_t> faces;

    [[nodiscard]] std::size_t regions() const { return offsets.empty() ? 0 : offsets.size() - 1; }

    [[nodiscard]] std::span<const std::uint32_t> of(std::int32_t r) const
    {
        const auto i = static_cast<std::size_t>(r);
        return {faces.data() + offsets[i], offsets[i + 1] - offsets[i]};
    }
};

// Faces with region -1 are in no region.
[[nodiscard]] RegionFaces group_faces(std::span<const std::int32_t> region,
                                      std::int32_t region_count);

// Per region moments of its faces, points relative to \p centres[r] (one per region). Regions are
// summed in parallel, each over its faces in face order as a serial pass over the faces would, so
// the sums are the same whatever the thread count.
[[nodiscard]] std::vector<AreaMoments> region_moments(const Mesh& mesh, const FaceTopology& faces,
                                                      const RegionFaces& grouped,
                                                      std::span<const Vec3d> centres);

struct RefineThresholds
{
    double min_region_area_m2 = 0.0;
    double min_region_width_m = 0.0;
    double fit_threshold_m = 0.0;
    bool merge_coplanar = true;
    double merge_angle_deg = 0.0;
    double merge_offset_m = 0.0;
};

struct RefineCounts
{
    std::size_t small_regions_reassigned = 0;
    std::size_t small_regions_ungrouped = 0;
    std::size_t regions_merged = 0;
};

// Small-region reassignment and coplanar merging on the region graph. Rewrites \p region in place
// with final, compact region ids (-1 = ungrouped), numbered in the order of their smallest face.
// \return the number of final regions.
[[nodiscard]] std::int32_t refine_regions(const Mesh& mesh, const FaceTopology& faces,
                                          std::vector<std::int32_t>& region,
                                          std::int32_t region_count, const Vec3d& reference,
                                          const RefineThresholds& thresholds, RefineCounts& counts);

struct RegularizeSettings
{
    double sigmas = 3.0;
    double max_deg = 10.0;
    double position_noise_m = 0.0;  // 0 = each region's own residual
};

struct RegularizeCounts
{
    std::size_t horizontal = 0;
    std::size_t vertical = 0;
    std::size_t azimuth = 0;
    double main_azimuth_deg = 0.0;
};

// Snaps the planes of \p regions (final ids of \p region, least-squares planes fitted to the
// current points) to horizontal, vertical and the main azimuth where the data cannot tell them
// apart, sets their snapped_* flags and re-fits offset and RMS for the new normal.
[[nodiscard]] RegularizeCounts regularize_planes(const Mesh& mesh, const FaceTopology& faces,
                                                 std::span<const std::int32_t> region,
                                                 const RegularizeSettings& settings,
                                                 std::span<Region> regions);

// Finds the contour edges of \p structure (face_region and regions must be final) and fills
// contour_edges and contour_lines.
void find_contours(const Mesh& mesh, double min_angle_deg, Structure& structure);

struct ProjectionCounts
{
    std::size_t contour_vertices_projected = 0;
    std::size_t corner_vertices_projected = 0;
    std::size_t skipped_parallel = 0;
    std::size_t skipped_far = 0;
    std::size_t reverted = 0;
};

// Moves the vertices of the contour edges onto the intersection of their regions' planes.
//! \p locked: empty or one entry per vertex, non-zero = left in place.
[[nodiscard]] ProjectionCounts project_contour_vertices(Mesh& mesh, const Structure& structure,
                                                        double min_angle_deg, double max_move_m,
                                                        std::span<const std::uint8_t> locked);

// Shared by contour lines and vertex projection: the least-squares point of a set of planes
// closest to \p p (minimum-norm correction). Directions in which the normals span less than
// \p min_eigenvalue are left free: two planes then give the closest point on their intersection
// line, three or more in general position their common point. \p rank receives the number of
// constrained directions.
[[nodiscard]] Vec3d project_onto_planes(const Vec3d& p, std::span<const Plane> planes,
                                        double min_eigenvalue, int& rank);

}  // namespace citylod::detail
