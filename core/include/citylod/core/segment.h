#pragma once
//! \file segment.h
//! Stage 2: planar structure extraction (Li & Nan 2021, section 3.2, Algorithm 1): region growing
//! on the filtered normals, the region adjacency graph, small-region reassignment (eq. 6),
//! coplanar merging, least-squares planes and contour edges.
//!
//! All length and area thresholds default to 0 = automatic: they are multiples of the scale
//! s = min(e, D / 30), e the mesh's mean edge length and D its bounding-box diagonal (the cap only
//! bites on coarse meshes, fewer than 30 edges across), so a 10 m shed and a 200 m tower need no
//! tuning. The values actually used are reported in SegmentStats. See docs/segment.md.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

//! Order in which region growing picks its seeds.
enum class SeedOrder
{
    //! Flattest faces first (smallest normal deviation from their edge neighbours), ties by index.
    flatness,
    //! By face index, as Algorithm 1's A.front().
    face_index,
};

[[nodiscard]] const char* to_string(SeedOrder order);

struct SegmentParams
{
    //! Region growing tolerance (Algorithm 1, step 8): a face joins a region when its normal is
    //! within this angle of the region's running area-weighted mean normal. Paper section 4: 15.
    double angle_tolerance_deg = 15.0;
    // The thresholds below are 0 = automatic; the values used land in SegmentStats.
    //! Regions smaller than this are reassigned or left ungrouped (eq. 6). The paper gives no
    //! value; automatic: 2 s^2 (about 4-5 triangles).
    double min_region_area_m2 = 0.0;
    //! Regions narrower than this are treated like small ones: strips one or two faces wide along
    //! creases, where filtering leaves faces with in-between normals. Width = sqrt(12 lambda_2),
    //! lambda_2 the middle eigenvalue of the region's area covariance (exact for a rectangle).
    //! Not in the paper; automatic: 1 s (one row of faces).
    double min_region_width_m = 0.0;
    //! Mean |vertex-plane distance| allowed for a reassignment (eq. 6 divided by the vertex
    //! count). The paper gives no value; automatic: 0.5 s.
    double fit_threshold_m = 0.0;
    //! Adjacent regions whose planes are within this angle ... The paper gives no value;
    //! automatic: 10 deg (below the growing tolerance, above the noise left after filtering).
    double merge_angle_deg = 0.0;
    //! ... and whose faces each stay within this RMS distance of the merged plane are merged.
    //! The paper gives no value; automatic: 0.25 s.
    double merge_offset_m = 0.0;
    //! Run the coplanar merging step (section 3.2).
    bool merge_coplanar = true;
    //! Move contour vertices onto the planes' intersection lines and, where three or more regions
    //! meet, onto their intersection point (section 3.2; the corners are ours).
    bool project_contours = true;
    //! Planes closer than this angle count as parallel: no line or corner is formed with them.
    //! Chosen by us: their intersection is too ill-conditioned to snap to.
    double projection_min_angle_deg = 5.0;
    //! A contour vertex that would move further than this stays in place. Automatic: 3 e.
    double max_projection_m = 0.0;
    //! Chosen by us: flattest seeds first, see docs/segment.md.
    SeedOrder seed_order = SeedOrder::flatness;

    // Plane regularization (ours, not in the paper; docs/segment.md). Buildings have vertical
    // walls, horizontal flat roofs and walls aligned with a few main directions, but a small plane
    // under noise cannot show it: 30 vertices with 0.1 m noise over 1.5 m fix a normal to only
    // about 2.5 deg. A plane is snapped to vertical, horizontal or a main azimuth only when its
    // deviation is within regularize_sigmas standard errors of its own normal estimate, so large
    // planes that truly lean (a drainage slope, a leaning wall) keep their measured normal. Up is
    // +z: every frame of the project is z-up.
    //! Run the plane regularization after the least-squares planes (before contour projection,
    //! so lines and corners use the regularized planes).
    bool regularize = true;
    //! k: snap when the deviation is at most k standard errors of the normal in that direction,
    //! read as a confidence level: a horizontal snap fixes two parameters of the normal and is
    //! held to the chi-square(2) quantile of the same confidence (3.44 for k = 3). Chosen by us:
    //! 3 sigma, a regular plane is kept at 99.7 % while a 2 deg lean on 50 m^2 stays measured.
    double regularize_sigmas = 3.0;
    //! Never snap a normal further than this, however noisy its plane. Chosen by us: below the
    //! pitch of real roofs (oblique pitches are never snapped).
    double regularize_max_deg = 10.0;
    //! Standard deviation of the input's position noise, metres; 0 = the RMS of each region's
    //! interior vertices about their own plane (docs/segment.md, 4b).
    //! After filtering the regions are smooth and their RMS hides the noise the plane was estimated
    //! from, so simplify() sets it from FilterReport::rms_total_displacement_m
    //! (segment_params_after_filter, simplify.h).
    double position_noise_m = 0.0;
};

struct Region
{
    Plane plane;  //!< least-squares (area-weighted) plane, unit normal along the faces' normals
    double area_m2 = 0.0;
    std::size_t faces = 0;
    Vec3d centroid{0.0, 0.0, 0.0};  //!< area centroid of the faces (mesh-local coordinates)
    double rms_m = 0.0;             //!< RMS distance of the faces (as fitted) to the plane
    // What plane regularization did (all false: the plane is the least-squares one).
    bool snapped_horizontal = false;  //!< normal set to +z or -z
    bool snapped_vertical = false;    //!< normal's z component removed
    bool snapped_azimuth = false;     //!< normal turned about z onto a main direction
};

struct SegmentStats
{
    std::size_t coarse_regions = 0;  //!< after region growing
    //! Small or narrow regions moved into a neighbour (eq. 6).
    std::size_t small_regions_reassigned = 0;
    //! Small or narrow regions whose faces stay ungrouped.
    std::size_t small_regions_ungrouped = 0;
    std::size_t regions_merged = 0;  //!< coplanar merges
    std::size_t regions = 0;         //!< final planar regions
    std::size_t ungrouped_faces = 0;
    std::size_t contour_edges = 0;
    //! Contour vertices moved onto an intersection line.
    std::size_t contour_vertices_projected = 0;
    //! Contour vertices moved onto the intersection point of three or more planes.
    std::size_t corner_vertices_projected = 0;
    //! Contour vertices left in place: their planes are near-parallel.
    std::size_t projections_skipped_parallel = 0;
    //! Contour vertices left in place: they would have moved more than max_projection_m.
    std::size_t projections_skipped_far = 0;
    //! Projections undone because a face would have folded over or collapsed.
    std::size_t projections_reverted = 0;
    // Plane regularization: planes snapped to each kind of direction (a wall can be counted both
    // vertical and azimuth).
    std::size_t planes_snapped_horizontal = 0;
    std::size_t planes_snapped_vertical = 0;
    std::size_t planes_snapped_azimuth = 0;
    //! The building's main horizontal direction (normals of walls), in [0, 90) deg from +x; 0 when
    //! regularization was off or found no wall.
    double main_azimuth_deg = 0.0;
    // The thresholds actually used (after automatic scaling), and the scales they came from.
    double angle_tolerance_deg = 0.0;
    double min_region_area_m2 = 0.0;
    double min_region_width_m = 0.0;
    double fit_threshold_m = 0.0;
    double merge_angle_deg = 0.0;
    double merge_offset_m = 0.0;
    double max_projection_m = 0.0;
    double regularize_sigmas = 0.0;   //!< 0 when regularization is off
    double regularize_max_deg = 0.0;  //!< 0 when regularization is off
    //! The position noise used (SegmentParams::position_noise_m); 0 = each region's interior RMS.
    double position_noise_m = 0.0;
    double mean_edge_length_m = 0.0;
    double bbox_diagonal_m = 0.0;
    double seconds = 0.0;          //!< whole call
    double grow_seconds = 0.0;     //!< topology arrays and region growing
    double refine_seconds = 0.0;   //!< region graph, small regions, coplanar merging
    double fit_seconds = 0.0;      //!< final least-squares planes and their regularization
    double contour_seconds = 0.0;  //!< contour edges and vertex projection
};

//! The intersection line of the two planes along a contour edge.
struct ContourLine
{
    std::int32_t region_a = -1;  //!< region_a < region_b
    std::int32_t region_b = -1;
    //! The point of the line closest to the edge's midpoint (before projection).
    Vec3d point{0.0, 0.0, 0.0};
    //! Unit; zero when the planes are near-parallel (no line).
    Vec3d direction{0.0, 0.0, 0.0};
};

//! The planar structure of a mesh. Face and vertex indices are OpenMesh indices of the mesh that
//! was segmented (no garbage collection in between). Planes and points are mesh-local (see
//! mesh_origin()).
struct Structure
{
    //! Per face: region index, -1 = ungrouped.
    std::vector<std::int32_t> face_region;
    //! Ordered by decreasing area, ties by the region's smallest face index.
    std::vector<Region> regions;
    //! The region adjacency graph G: pairs (a < b) of regions with faces sharing an edge, sorted.
    std::vector<std::pair<std::int32_t, std::int32_t>> region_graph;
    //! Edge indices whose two faces are in different regions (both grouped), increasing.
    std::vector<std::uint32_t> contour_edges;
    //! Parallel to contour_edges.
    std::vector<ContourLine> contour_lines;
    SegmentStats stats;
};

//! \return bad_params with a reason when a field is out of range (angles in (0, 90) deg, lengths,
//! areas and regularize_sigmas finite and >= 0).
[[nodiscard]] Status validate(const SegmentParams& params);

//! Segments \p mesh. \p face_normals are the filtered normals (FilterReport::face_normals), indexed
//! by face; when empty the geometric face normals are used. With params.project_contours the mesh's
//! contour vertices are moved and its face normals updated, except \p locked_vertices (when not
//! empty, one entry per vertex, non-zero = never moved: the collapse's locks). Deterministic
//! whatever the number of TBB threads.
//! \return bad_params (invalid params, or face_normals.size() != mesh.n_faces()), empty_mesh (no
//! face), invalid_geometry (non-finite points, or all edges of zero length).
[[nodiscard]] Result<Structure> segment(Mesh& mesh, std::span<const Vec3d> face_normals,
                                        const SegmentParams& params = {},
                                        std::span<const std::uint8_t> locked_vertices = {});

}  // namespace citylod
