// Stage 2, planar structure extraction: Li & Nan 2021, section 3.2, Algorithm 1.
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings. ISPRS Journal of
//   Photogrammetry and Remote Sensing 173 (2021), section 3.2 and Algorithm 1.
//
// Pipeline (each step in its own file, see detail/segment_internal.h):
//   1. region growing on the filtered normals (segment_grow.cpp)
//   2. region graph, small-region reassignment (eq. 6) and coplanar merging (segment_refine.cpp)
//   3. least-squares planes, area-weighted PCA (here), and their regularization
//      (segment_regularize.cpp, ours)
//   4. contour edges, intersection lines, vertex projection (segment_contour.cpp)

#include "citylod/core/segment.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

#include "detail/param_checks.h"
#include "detail/segment_internal.h"
#include "detail/stage_invariants.h"

namespace citylod
{
namespace
{

// Automatic thresholds are multiples of the mean edge length e, capped by the value they would
// have on a mesh that is 30 edge lengths across (D = 30 e). The cap only bites on coarse meshes,
// where e no longer measures the noise but the building's own parts (a clean LoD2 model has edges
// as long as its walls), and where a threshold of a few e would swallow whole walls.
constexpr double kCoarseEdgesAcross = 30.0;
constexpr double kMinAreaEdges2 = 2.0;       // min region area, in e^2 (about 4-5 triangles)
constexpr double kMinWidthEdges = 1.0;       // min region width, in e (one row of faces)
constexpr double kFitEdges = 0.5;            // eq. (6) fitting threshold, in e
constexpr double kMergeOffsetEdges = 0.25;   // coplanar merge RMS offset, in e
constexpr double kMergeAngleDeg = 10.0;      // coplanar merge angle
constexpr double kMaxProjectionEdges = 3.0;  // contour projection limit, in e

double automatic(double requested, double value)
{
    return requested > 0.0 ? requested : value;
}

bool valid_angle(double value, bool allow_zero)
{
    return std::isfinite(value) && (allow_zero ? value >= 0.0 : value > 0.0) && value < 90.0;
}

Status check_mesh(const Mesh& mesh, std::span<const Vec3d> face_normals)
{
    std::size_t active = 0;
    for (const FaceHandle f : mesh.faces())
    {
        (void)f;
        ++active;
    }
    if (active == 0)
    {
        return Status::error(Errc::empty_mesh, "segment: the mesh has no face");
    }
    if (!face_normals.empty() && face_normals.size() != mesh.n_faces())
    {
        return Status::error(Errc::bad_params, "segment: " + std::to_string(face_normals.size()) +
                                                   " face normals for " +
                                                   std::to_string(mesh.n_faces()) + " faces");
    }
    for (const VertexHandle v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                "segment: vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
        }
    }
    return Status::success();
}

// Final planes from a second pass whose moments are taken about each region's own centroid, so
// the covariance does not lose digits to the distance between region and reference point.
void fit_region_planes(const Mesh& mesh, const detail::FaceTopology& faces,
                       std::span<const std::int32_t> region, std::int32_t count,
                       const Vec3d& reference, std::vector<Region>& regions)
{
    const detail::RegionFaces grouped = detail::group_faces(region, count);
    const std::vector<Vec3d> references(grouped.regions(), reference);
    const std::vector<detail::AreaMoments> coarse =
        detail::region_moments(mesh, faces, grouped, references);
    std::vector<Vec3d> centre(static_cast<std::size_t>(count));
    for (std::size_t r = 0; r < centre.size(); ++r)
    {
        centre[r] = coarse[r].centroid() + reference;
    }
    const std::vector<detail::AreaMoments> moments =
        detail::region_moments(mesh, faces, grouped, centre);
    regions.assign(static_cast<std::size_t>(count), Region{});
    for (std::size_t r = 0; r < regions.size(); ++r)
    {
        const detail::PlaneFit fit = detail::fit_plane(moments[r]);
        Region& out = regions[r];
        out.area_m2 = moments[r].area;
        out.faces = grouped.of(static_cast<std::int32_t>(r)).size();
        out.centroid = centre[r] + moments[r].centroid();
        out.rms_m = fit.rms_m;
        if (fit.valid)
        {
            out.plane = detail::shift_plane(fit.plane, -centre[r]);
        }
        else
        {
            out.plane = Plane{Vec3d(0.0, 0.0, 1.0), -centre[r][2]};
        }
    }
}

}  // namespace

const char* to_string(SeedOrder order)
{
    switch (order)
    {
        case SeedOrder::flatness:
            return "flatness";
        case SeedOrder::face_index:
            return "face_index";
    }
    return "unknown";
}

Status validate(const SegmentParams& params)
{
    const auto bad = [](const std::string& what)
    { return Status::error(Errc::bad_params, "segment: " + what); };
    if (!valid_angle(params.angle_tolerance_deg, false))
    {
        return bad("angle_tolerance_deg must be in (0, 90)");
    }
    if (!detail::finite_non_negative(params.min_region_area_m2))
    {
        return bad("min_region_area_m2 must be finite and >= 0");
    }
    if (!detail::finite_non_negative(params.min_region_width_m))
    {
        return bad("min_region_width_m must be finite and >= 0");
    }
    if (!detail::finite_non_negative(params.fit_threshold_m))
    {
        return bad("fit_threshold_m must be finite and >= 0");
    }
    if (!valid_angle(params.merge_angle_deg, true))
    {
        return bad("merge_angle_deg must be in [0, 90)");
    }
    if (!detail::finite_non_negative(params.merge_offset_m))
    {
        return bad("merge_offset_m must be finite and >= 0");
    }
    if (!valid_angle(params.projection_min_angle_deg, false))
    {
        return bad("projection_min_angle_deg must be in (0, 90)");
    }
    if (!detail::finite_non_negative(params.max_projection_m))
    {
        return bad("max_projection_m must be finite and >= 0");
    }
    if (!detail::finite_non_negative(params.regularize_sigmas))
    {
        return bad("regularize_sigmas must be finite and >= 0");
    }
    if (!valid_angle(params.regularize_max_deg, true))
    {
        return bad("regularize_max_deg must be in [0, 90)");
    }
    if (!detail::finite_non_negative(params.position_noise_m))
    {
        return bad("position_noise_m must be finite and >= 0");
    }
    if (params.seed_order != SeedOrder::flatness && params.seed_order != SeedOrder::face_index)
    {
        return bad("unknown seed_order");
    }
    return Status::success();
}

Result<Structure> segment(Mesh& mesh, std::span<const Vec3d> face_normals,
                          const SegmentParams& params,
                          std::span<const std::uint8_t> locked_vertices)
{
    const auto start = std::chrono::steady_clock::now();
    if (Status status = validate(params); !status)
    {
        return status;
    }
    if (Status status = check_mesh(mesh, face_normals); !status)
    {
        return status;
    }
    const double edge = mean_edge_length(mesh);
    const BoundingBox box = bounding_box(mesh);
    const double diagonal = box.diagonal();
    if (!(edge > 0.0))
    {
        return Status::error(Errc::invalid_geometry, "segment: all edges have zero length");
    }
    const double scale = std::min(edge, diagonal / kCoarseEdgesAcross);

    Structure structure;
    SegmentStats& stats = structure.stats;
    stats.mean_edge_length_m = edge;
    stats.bbox_diagonal_m = diagonal;
    stats.angle_tolerance_deg = params.angle_tolerance_deg;
    stats.min_region_area_m2 = automatic(params.min_region_area_m2, kMinAreaEdges2 * scale * scale);
    stats.min_region_width_m = automatic(params.min_region_width_m, kMinWidthEdges * scale);
    stats.fit_threshold_m = automatic(params.fit_threshold_m, kFitEdges * scale);
    stats.merge_angle_deg = automatic(params.merge_angle_deg, kMergeAngleDeg);
    stats.merge_offset_m = automatic(params.merge_offset_m, kMergeOffsetEdges * scale);
    stats.max_projection_m = automatic(params.max_projection_m, kMaxProjectionEdges * edge);

    auto lap = std::chrono::steady_clock::now();
    const auto elapsed = [&lap]
    {
        const auto now = std::chrono::steady_clock::now();
        const double seconds = std::chrono::duration<double>(now - lap).count();
        lap = now;
        return seconds;
    };
    const detail::FaceTopology faces = detail::build_face_topology(mesh, face_normals);
    std::vector<std::int32_t> region;
    const std::int32_t coarse =
        detail::grow_regions(faces, params.angle_tolerance_deg, params.seed_order, region);
    stats.coarse_regions = static_cast<std::size_t>(coarse);
    stats.grow_seconds = elapsed();

    const Vec3d reference = box.centre();
    detail::RefineCounts refine_counts;
    const std::int32_t count = detail::refine_regions(
        mesh, faces, region, coarse, reference,
        detail::RefineThresholds{.min_region_area_m2 = stats.min_region_area_m2,
                                 .min_region_width_m = stats.min_region_width_m,
                                 .fit_threshold_m = stats.fit_threshold_m,
                                 .merge_coplanar = params.merge_coplanar,
                                 .merge_angle_deg = stats.merge_angle_deg,
                                 .merge_offset_m = stats.merge_offset_m},
        refine_counts);
    stats.small_regions_reassigned = refine_counts.small_regions_reassigned;
    stats.small_regions_ungrouped = refine_counts.small_regions_ungrouped;
    stats.regions_merged = refine_counts.regions_merged;
    stats.refine_seconds = elapsed();

    std::vector<Region> by_first_face;
    fit_region_planes(mesh, faces, region, count, reference, by_first_face);
    if (params.regularize)
    {
        stats.regularize_sigmas = params.regularize_sigmas;
        stats.regularize_max_deg = params.regularize_max_deg;
        stats.position_noise_m = params.position_noise_m;
        const detail::RegularizeCounts snapped = detail::regularize_planes(
            mesh, faces, region,
            detail::RegularizeSettings{.sigmas = params.regularize_sigmas,
                                       .max_deg = params.regularize_max_deg,
                                       .position_noise_m = params.position_noise_m},
            by_first_face);
        stats.planes_snapped_horizontal = snapped.horizontal;
        stats.planes_snapped_vertical = snapped.vertical;
        stats.planes_snapped_azimuth = snapped.azimuth;
        stats.main_azimuth_deg = snapped.main_azimuth_deg;
    }
    // Largest first: callers listing planes see the main facades and roofs at the top. The ids from
    // refine_regions follow each region's smallest face, so stable sorting breaks ties by it.
    std::vector<std::int32_t> order(static_cast<std::size_t>(count));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int32_t a, std::int32_t b)
                     {
                         return by_first_face[static_cast<std::size_t>(a)].area_m2 >
                                by_first_face[static_cast<std::size_t>(b)].area_m2;
                     });
    std::vector<std::int32_t> rank(static_cast<std::size_t>(count));
    structure.regions.resize(static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < order.size(); ++i)
    {
        rank[static_cast<std::size_t>(order[i])] = static_cast<std::int32_t>(i);
        structure.regions[i] = by_first_face[static_cast<std::size_t>(order[i])];
    }
    structure.face_region.assign(region.size(), -1);
    for (std::size_t f = 0; f < region.size(); ++f)
    {
        if (region[f] >= 0)
        {
            structure.face_region[f] = rank[static_cast<std::size_t>(region[f])];
        }
        else if (faces.active[f] != 0)
        {
            ++stats.ungrouped_faces;
        }
    }
    stats.regions = structure.regions.size();
    stats.fit_seconds = elapsed();

    detail::find_contours(mesh, params.projection_min_angle_deg, structure);
    stats.contour_edges = structure.contour_edges.size();
    if (params.project_contours && !structure.contour_edges.empty())
    {
        const detail::ProjectionCounts moved =
            detail::project_contour_vertices(mesh, structure, params.projection_min_angle_deg,
                                             stats.max_projection_m, locked_vertices);
        stats.contour_vertices_projected = moved.contour_vertices_projected;
        stats.corner_vertices_projected = moved.corner_vertices_projected;
        stats.projections_skipped_parallel = moved.skipped_parallel;
        stats.projections_skipped_far = moved.skipped_far;
        stats.projections_reverted = moved.reverted;
        mesh.update_face_normals();
    }
    stats.contour_seconds = elapsed();
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Debug builds: one label per face, each naming a region, and contour projection kept the
    // (checked finite) input finite.
    assert(structure.face_region.size() == mesh.n_faces());
    assert(detail::labels_in_range(structure.face_region, structure.regions.size()));
    assert(detail::points_finite(mesh));
    return structure;
}

}  // namespace citylod
