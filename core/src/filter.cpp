// Stage 1: feature-preserving mesh filtering.
//   S. Li, L. Nan, "Feature-preserving 3D mesh simplification for urban buildings", ISPRS Journal
//   of Photogrammetry and Remote Sensing 173 (2021), section 3.1.
// Each iteration: face normals from the current points (eq. 1), one bilateral filtering of them
// (eq. 2-3) over the adaptive topological or the isotropic geometric neighbourhood, then the vertex
// update (eq. 5) towards the planes of the filtered normals. The readings of the garbled formulas
// (neighbour area A_fj in eq. 3, filtered normal in eq. 5) follow docs/filter.md.

#include "citylod/core/filter.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "detail/filter_blocks.h"
#include "detail/filter_grid.h"
#include "detail/filter_sweeps.h"
#include "detail/filter_topology.h"
#include "detail/param_checks.h"
#include "detail/stage_invariants.h"

namespace citylod
{
namespace
{

using Clock = std::chrono::steady_clock;

constexpr int kMaxIterations = 10'000;
constexpr int kMaxPasses = 100;
// Beyond ten edge lengths a geometric query visits thousands of faces; nothing gains from it.
constexpr double kMaxGeometricRadiusRatio = 10.0;

[[nodiscard]] double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

[[nodiscard]] Status bad(const std::string& what)
{
    return Status::error(Errc::bad_params, "filter: " + what);
}

[[nodiscard]] Status check_mesh(const Mesh& mesh)
{
    if (mesh.n_faces() == 0)
    {
        return Status::error(Errc::empty_mesh, "filter: the mesh has no face");
    }
    constexpr std::size_t kMaxIndex = std::numeric_limits<std::uint32_t>::max() - 1U;
    if (mesh.n_faces() > kMaxIndex || mesh.n_vertices() > kMaxIndex)
    {
        return Status::error(Errc::invalid_geometry,
                             "filter: more elements than 32-bit indices hold");
    }
    for (auto v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                "filter: vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
        }
    }
    return Status::success();
}

// The starting "previous normal" of each face: the mesh's stored normal when it is a unit vector,
// so that a face that is degenerate from the start still has a direction if the mesh knew one.
void initial_normals(const Mesh& mesh, const detail::FilterTopology& topology,
                     std::span<detail::FaceGeometry> faces)
{
    // Each face writes its own slot; the reads follow the Morton order, so spread them over cores.
    detail::for_each_block(
        topology.n_faces,
        [&](std::size_t begin, std::size_t end, std::size_t /*block*/)
        {
            for (std::size_t f = begin; f < end; ++f)
            {
                if (topology.face_alive[f] == 0)
                {
                    continue;
                }
                const Vec3d& n = mesh.normal(FaceHandle(static_cast<int>(topology.face_order[f])));
                const double length2 = n.sqrnorm();
                if (std::isfinite(length2) && std::abs(length2 - 1.0) < 1e-6)
                {
                    faces[f].normal = n;
                }
            }
        });
}

struct Reduced
{
    double sum = 0.0;
    double max = 0.0;
    std::size_t count = 0;
};

[[nodiscard]] Reduced reduce(const detail::BlockPartials& partials, std::size_t blocks,
                             bool with_max)
{
    Reduced r;
    for (std::size_t b = 0; b < blocks; ++b)
    {
        r.sum += partials.sum[b];
        r.count += partials.count[b];
        if (with_max)
        {
            r.max = std::max(r.max, partials.max[b]);
        }
    }
    return r;
}

}  // namespace

const char* to_string(Neighbourhood mode)
{
    switch (mode)
    {
        case Neighbourhood::automatic:
            return "automatic";
        case Neighbourhood::topological:
            return "topological";
        case Neighbourhood::geometric:
            return "geometric";
    }
    return "unknown";
}

bool neighbourhood_from_string(std::string_view name, Neighbourhood& mode)
{
    if (name == "auto" || name == "automatic")
    {
        mode = Neighbourhood::automatic;
    }
    else if (name == "topological")
    {
        mode = Neighbourhood::topological;
    }
    else if (name == "geometric")
    {
        mode = Neighbourhood::geometric;
    }
    else
    {
        return false;
    }
    return true;
}

Status validate(const FilterParams& params)
{
    if (params.iterations < 0 || params.iterations > kMaxIterations)
    {
        return bad("iterations must be in [0, " + std::to_string(kMaxIterations) + "]");
    }
    if (!(params.theta_deg > 0.0 && params.theta_deg <= 90.0))
    {
        return bad("theta_deg must be in (0, 90]");
    }
    if (params.neighbourhood != Neighbourhood::automatic &&
        params.neighbourhood != Neighbourhood::topological &&
        params.neighbourhood != Neighbourhood::geometric)
    {
        return bad("unknown neighbourhood mode");
    }
    if (!detail::finite_non_negative(params.stop_displacement_ratio))
    {
        return bad("stop_displacement_ratio must be finite and >= 0");
    }
    if (!detail::finite_non_negative(params.sigma_dist_m))
    {
        return bad("sigma_dist_m must be finite and >= 0 (0 = mean edge length)");
    }
    if (!(params.geometric_radius_ratio > 0.0 &&
          params.geometric_radius_ratio <= kMaxGeometricRadiusRatio))
    {
        return bad("geometric_radius_ratio must be in (0, 10]");
    }
    if (!(params.crumpled_dispersion_deg >= 0.0 && params.crumpled_dispersion_deg <= 180.0))
    {
        return bad("crumpled_dispersion_deg must be in [0, 180]");
    }
    if (params.max_geometric_iterations < 0)
    {
        return bad("max_geometric_iterations must be >= 0");
    }
    if (params.normal_passes < 1 || params.normal_passes > kMaxPasses)
    {
        return bad("normal_passes must be in [1, " + std::to_string(kMaxPasses) + "]");
    }
    if (params.vertex_sweeps < 1 || params.vertex_sweeps > kMaxPasses)
    {
        return bad("vertex_sweeps must be in [1, " + std::to_string(kMaxPasses) + "]");
    }
    return Status::success();
}

Result<FilterReport> filter(Mesh& mesh, const FilterParams& params)
{
    if (Status status = validate(params); !status)
    {
        return status;
    }
    if (Status status = check_mesh(mesh); !status)
    {
        return status;
    }

    FilterReport report;
    const Clock::time_point setup_start = Clock::now();
    const detail::FilterTopology topology =
        detail::build_filter_topology(mesh, params.fix_boundary);
    if (topology.edge_weight_sum == 0)
    {
        return Status::error(Errc::empty_mesh, "filter: every face of the mesh is deleted");
    }
    const std::size_t nf = topology.n_faces;
    const std::size_t nv = topology.n_vertices;
    const std::size_t face_blocks = detail::block_count(nf);
    const std::size_t vertex_blocks = detail::block_count(nv);

    // Everything the iterations touch is allocated here, once.
    std::vector<Vec3d> points(nv);
    for (std::size_t v = 0; v < nv; ++v)
    {
        points[v] = mesh.point(VertexHandle(static_cast<int>(topology.vertex_order[v])));
    }
    std::vector<Vec3d> next_points(nv);
    std::vector<Vec3d> start_points(params.vertex_sweeps > 1 ? nv : 0);
    std::vector<detail::FaceGeometry> faces(nf);
    initial_normals(mesh, topology, faces);
    std::vector<Vec3d> filtered(nf, Vec3d(0.0, 0.0, 0.0));
    std::vector<std::uint8_t> folded(nf, 0);
    // The folds are judged against the input's surface, not the filtered normals: a face that turns
    // over takes its filtered normal with it (docs/filter.md, Robustness).
    std::vector<Vec3d> fold_reference(nf);
    detail::neighbourhood_normals(topology, points, fold_reference);
    detail::BlockPartials partials;
    partials.resize(std::max(face_blocks, vertex_blocks));
    std::vector<double> dispersion_scratch;
    detail::FaceGrid grid;
    report.seconds_per_iteration.reserve(static_cast<std::size_t>(params.iterations));
    report.fixed_vertices = static_cast<std::size_t>(
        std::count(topology.vertex_fixed.begin(), topology.vertex_fixed.end(), std::uint8_t{1}));

    const double cos_theta = std::cos(params.theta_deg * M_PI / 180.0);
    detail::NormalKernel kernel;
    kernel.cos_theta = cos_theta;
    kernel.inverse_beta_scale = 1.0 / ((1.0 - cos_theta) * (1.0 - cos_theta));
    kernel.use_alpha = params.use_alpha;
    kernel.use_beta = params.use_beta;
    report.setup_seconds = seconds_since(setup_start);

    // Automatic mode stays geometric while the dispersion says crumpled, and never returns to it.
    bool auto_geometric = params.neighbourhood == Neighbourhood::automatic;
    for (int iteration = 0; iteration < params.iterations; ++iteration)
    {
        const Clock::time_point start = Clock::now();
        detail::compute_face_geometry(topology, points, faces, partials);
        const Reduced face_sums = reduce(partials, face_blocks, false);
        const double mean_edge = face_sums.sum / static_cast<double>(topology.edge_weight_sum);
        if (iteration == 0)
        {
            report.degenerate_faces = face_sums.count;
        }
        if (!(mean_edge > 0.0) || !std::isfinite(mean_edge))
        {
            break;  // every vertex at one point: nothing to filter
        }
        const double sigma = params.sigma_dist_m > 0.0 ? params.sigma_dist_m : mean_edge;
        report.sigma_dist_m = sigma;
        kernel.inverse_two_sigma2 = 1.0 / (2.0 * sigma * sigma);

        if (iteration == 0)
        {
            report.initial_dispersion_deg =
                detail::normal_dispersion_deg(topology, faces, dispersion_scratch);
        }
        if (auto_geometric)
        {
            const double dispersion =
                iteration == 0 ? report.initial_dispersion_deg
                               : detail::normal_dispersion_deg(topology, faces, dispersion_scratch);
            auto_geometric = dispersion > params.crumpled_dispersion_deg &&
                             report.geometric_iterations < params.max_geometric_iterations;
        }
        const bool geometric = params.neighbourhood == Neighbourhood::geometric || auto_geometric;
        const double radius = params.geometric_radius_ratio * mean_edge;
        detail::NormalKernel geometric_kernel = kernel;
        if (geometric)
        {
            // A crumpled input's normals are too irregular to select neighbours by (the reason for
            // the isotropic neighbourhood, paper 3.1), and as irregular for weighting them: a
            // normal weight narrower than the noise keeps each face to itself. See docs/filter.md.
            geometric_kernel.use_beta =
                params.use_beta && (!auto_geometric || params.crumpled_use_beta);
            grid.build(faces, topology.face_alive, radius);
            report.geometric_radius_m = radius;
            ++report.geometric_iterations;
        }
        for (int pass = 0; pass < params.normal_passes; ++pass)
        {
            if (pass > 0)
            {
                detail::adopt_filtered_normals(topology, filtered, faces);
            }
            if (geometric)
            {
                detail::filter_normals_geometric(topology, faces, grid, radius, geometric_kernel,
                                                 filtered);
            }
            else
            {
                detail::filter_normals_topological(topology, faces, kernel, filtered);
            }
        }

        if (params.vertex_sweeps > 1)
        {
            std::copy(points.begin(), points.end(), start_points.begin());
        }
        for (int sweep = 0; sweep < params.vertex_sweeps; ++sweep)
        {
            if (sweep > 0)
            {
                detail::update_centroids(topology, points, faces);
            }
            const std::span<const Vec3d> reference =
                params.vertex_sweeps > 1 ? start_points : points;
            detail::update_vertices(topology, faces, filtered, points, reference, next_points,
                                    partials);
            if (detail::unfold_vertex_moves(topology, fold_reference, points, next_points, folded))
            {
                detail::displacement_partials(topology, next_points, reference, partials);
            }
            std::swap(points, next_points);
        }
        const Reduced moved = reduce(partials, vertex_blocks, true);
        report.max_displacement_m = moved.max;
        report.mean_displacement_m =
            moved.count > 0 ? moved.sum / static_cast<double>(moved.count) : 0.0;
        report.iterations_run = iteration + 1;
        report.seconds_per_iteration.push_back(seconds_since(start));
        if (moved.max < params.stop_displacement_ratio * mean_edge)
        {
            report.converged = true;
            break;
        }
    }

    if (report.geometric_iterations == 0)
    {
        report.neighbourhood_used = Neighbourhood::topological;
    }
    else if (report.geometric_iterations == report.iterations_run)
    {
        report.neighbourhood_used = Neighbourhood::geometric;
    }
    else
    {
        report.neighbourhood_used = Neighbourhood::automatic;
    }

    // The mesh gets the filtered points and the normals of its new geometry; the report keeps the
    // filtered normals (or, without any iteration, the geometric ones).
    detail::compute_face_geometry(topology, points, faces, partials);
    if (params.iterations == 0)
    {
        report.degenerate_faces = reduce(partials, face_blocks, false).count;
    }
    // The mesh still holds the input positions here; serial, so the sum is deterministic.
    double squared_sum = 0.0;
    std::size_t free_vertices = 0;
    for (std::size_t v = 0; v < nv; ++v)
    {
        const VertexHandle vh(static_cast<int>(topology.vertex_order[v]));
        if (!mesh.status(vh).deleted())
        {
            if (topology.vertex_fixed[v] == 0 && !topology.faces_of_vertex(v).empty())
            {
                squared_sum += (points[v] - mesh.point(vh)).sqrnorm();
                ++free_vertices;
            }
            mesh.set_point(vh, points[v]);
        }
    }
    report.rms_total_displacement_m =
        free_vertices > 0 ? std::sqrt(squared_sum / static_cast<double>(free_vertices)) : 0.0;
    report.face_normals.assign(nf, Vec3d(0.0, 0.0, 0.0));
    for (std::size_t f = 0; f < nf; ++f)
    {
        if (topology.face_alive[f] == 0)
        {
            continue;
        }
        const std::uint32_t mesh_face = topology.face_order[f];
        mesh.set_normal(FaceHandle(static_cast<int>(mesh_face)), faces[f].normal);
        report.face_normals[mesh_face] = report.iterations_run > 0 ? filtered[f] : faces[f].normal;
    }
    // The input was checked finite; the vertex update must keep it so (debug builds).
    assert(detail::points_finite(mesh));
    return report;
}

}  // namespace citylod
