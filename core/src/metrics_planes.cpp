// Plane fidelity of a result to ground-truth planes (docs/metrics.md): which true planes the result
// still has, and how well its faces follow them.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "citylod/core/metrics.h"

#include "detail/param_checks.h"

namespace citylod
{
namespace
{

// True planes this close in orientation (and within the offset tolerance) are one plane: a row of
// houses has one street facade, which a generator or a segmentation may list once per house.
constexpr double kCoplanarAngleDeg = 1.0;
constexpr double kUnitNormalTolerance = 1e-6;

double to_radians(double degrees)
{
    return degrees * std::numbers::pi / 180.0;
}

double to_degrees(double radians)
{
    return radians * 180.0 / std::numbers::pi;
}

Status bad(const std::string& what)
{
    return Status::error(Errc::bad_params, "plane fidelity params: " + what);
}

Status validate_planes(std::span<const ReferencePlane> truth)
{
    for (std::size_t k = 0; k < truth.size(); ++k)
    {
        const Vec3d& n = truth[k].plane.normal;
        const std::string name = "plane " + std::to_string(k) + ": ";
        if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2]) ||
            !std::isfinite(truth[k].plane.d))
        {
            return Status::error(Errc::bad_params, name + "normal or d is not finite");
        }
        if (std::abs(n.norm() - 1.0) > kUnitNormalTolerance)
        {
            return Status::error(Errc::bad_params, name + "normal is not a unit vector");
        }
        if (!std::isfinite(truth[k].area_m2) || !(truth[k].area_m2 > 0.0))
        {
            return Status::error(Errc::bad_params, name + "area must be positive");
        }
    }
    return Status::success();
}

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t k)
{
    while (parent[k] != k)
    {
        parent[k] = parent[parent[k]];
        k = parent[k];
    }
    return k;
}

// Group of each plane (the smallest index of its coplanar set).
std::vector<std::size_t> coplanar_groups(const std::vector<Plane>& planes, double offset_tolerance)
{
    const double cos_coplanar = std::cos(to_radians(kCoplanarAngleDeg));
    std::vector<std::size_t> parent(planes.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    for (std::size_t i = 0; i < planes.size(); ++i)
    {
        for (std::size_t j = i + 1; j < planes.size(); ++j)
        {
            const double c = OpenMesh::dot(planes[i].normal, planes[j].normal);
            if (std::abs(c) < cos_coplanar)
            {
                continue;
            }
            const double offset = c > 0.0 ? planes[i].d - planes[j].d : planes[i].d + planes[j].d;
            if (std::abs(offset) <= offset_tolerance)
            {
                const std::size_t a = find_root(parent, i);
                const std::size_t b = find_root(parent, j);
                parent[std::max(a, b)] = std::min(a, b);
            }
        }
    }
    std::vector<std::size_t> group(planes.size());
    for (std::size_t k = 0; k < planes.size(); ++k)
    {
        group[k] = find_root(parent, k);
    }
    return group;
}

struct FaceAssignment
{
    std::int32_t plane = -1;
    double area = 0.0;
    double angle_deg = 0.0;
};

}  // namespace

Status validate(const PlaneFidelityParams& params)
{
    if (!(params.angle_tolerance_deg > 0.0 && params.angle_tolerance_deg < 90.0))
    {
        return bad("angle_tolerance_deg must be in (0, 90)");
    }
    if (!detail::finite_non_negative(params.offset_tolerance_m) ||
        !detail::finite_non_negative(params.offset_tolerance_ratio) ||
        !detail::finite_non_negative(params.diagonal_m))
    {
        return bad(
            "offset_tolerance_m, offset_tolerance_ratio and diagonal_m must be finite and "
            ">= 0");
    }
    if (!(params.min_coverage > 0.0 && params.min_coverage <= 1.0))
    {
        return bad("min_coverage must be in (0, 1]");
    }
    return Status::success();
}

Result<PlaneFidelity> measure_plane_fidelity(std::span<const ReferencePlane> truth,
                                             const Mesh& result, const PlaneFidelityParams& params)
{
    if (Status valid = validate(params); !valid)
    {
        return valid;
    }
    if (Status valid = validate_planes(truth); !valid)
    {
        return valid;
    }
    std::vector<FaceHandle> faces;
    faces.reserve(result.n_faces());
    for (auto f : result.faces())
    {
        faces.push_back(f);
    }
    if (faces.empty())
    {
        return Status::error(Errc::empty_mesh, "result: no face");
    }
    for (auto v : result.vertices())
    {
        const Vec3d& p = result.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        {
            return Status::error(Errc::invalid_geometry,
                                 "result: vertex " + std::to_string(v.idx()) + " is not finite");
        }
    }

    PlaneFidelity fidelity;
    fidelity.true_planes = truth.size();
    const double diagonal =
        params.diagonal_m > 0.0 ? params.diagonal_m : bounding_box(result).diagonal();
    const double tolerance = params.offset_tolerance_m > 0.0
                                 ? params.offset_tolerance_m
                                 : params.offset_tolerance_ratio * diagonal;
    fidelity.offset_tolerance_m = tolerance;
    // The truth is in world coordinates, the result's points relative to its origin o:
    // n.(p + o) + d = 0 is n.p + (d + n.o) = 0.
    const Vec3d origin = mesh_origin(result);
    std::vector<Plane> planes(truth.size());
    for (std::size_t k = 0; k < truth.size(); ++k)
    {
        planes[k].normal = truth[k].plane.normal;
        planes[k].d = truth[k].plane.d + OpenMesh::dot(truth[k].plane.normal, origin);
    }
    const std::vector<std::size_t> group = coplanar_groups(planes, tolerance);

    // Each face is judged on its own, in parallel, into its own slot.
    const double cos_tolerance = std::cos(to_radians(params.angle_tolerance_deg));
    std::vector<FaceAssignment> assigned(faces.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, faces.size(), 256),
        [&](const tbb::blocked_range<std::size_t>& range)
        {
            for (std::size_t i = range.begin(); i != range.end(); ++i)
            {
                std::array<Vec3d, 3> c{};
                std::size_t k = 0;
                for (auto v : result.fv_range(faces[i]))
                {
                    c[std::min<std::size_t>(k++, 2)] = result.point(v);
                }
                const Vec3d cross = OpenMesh::cross(c[1] - c[0], c[2] - c[0]);
                const double twice_area = cross.norm();
                FaceAssignment& a = assigned[i];
                a.area = 0.5 * twice_area;
                if (!(twice_area > 0.0))
                {
                    continue;
                }
                const Vec3d normal = cross / twice_area;
                double best_offset = 0.0;
                double best_cos = 0.0;
                for (std::size_t p = 0; p < planes.size(); ++p)
                {
                    const double cos_angle = std::abs(OpenMesh::dot(normal, planes[p].normal));
                    if (cos_angle < cos_tolerance)
                    {
                        continue;
                    }
                    double offset = 0.0;
                    for (const Vec3d& corner : c)
                    {
                        offset = std::max(offset, std::abs(planes[p].signed_distance(corner)));
                    }
                    if (offset > tolerance)
                    {
                        continue;
                    }
                    // Best plane: the nearest, then the best aligned, then the lowest index.
                    if (a.plane < 0 || offset < best_offset ||
                        (offset == best_offset && cos_angle > best_cos))
                    {
                        a.plane = static_cast<std::int32_t>(p);
                        best_offset = offset;
                        best_cos = cos_angle;
                    }
                }
                if (a.plane >= 0)
                {
                    a.angle_deg = to_degrees(std::acos(std::min(1.0, best_cos)));
                }
            }
        });

    // Serial reduction in face order: the sums have the same bits for any thread count.
    std::vector<double> group_covered(planes.size(), 0.0);
    std::vector<double> group_deviation(planes.size(), 0.0);
    std::vector<double> group_area(planes.size(), 0.0);
    double assigned_area = 0.0;
    double deviation_sum = 0.0;
    for (const FaceAssignment& a : assigned)
    {
        if (a.plane < 0)
        {
            fidelity.unassigned_area_m2 += a.area;
            continue;
        }
        const std::size_t g = group[static_cast<std::size_t>(a.plane)];
        group_covered[g] += a.area;
        group_deviation[g] += a.area * a.angle_deg;
        assigned_area += a.area;
        deviation_sum += a.area * a.angle_deg;
    }
    for (std::size_t k = 0; k < planes.size(); ++k)
    {
        group_area[group[k]] += truth[k].area_m2;
    }
    fidelity.planes.resize(planes.size());
    for (std::size_t k = 0; k < planes.size(); ++k)
    {
        const std::size_t g = group[k];
        PlaneMatch& match = fidelity.planes[k];
        match.covered_area_m2 = group_covered[g] * truth[k].area_m2 / group_area[g];
        match.coverage = std::min(1.0, group_covered[g] / group_area[g]);
        match.present = match.coverage >= params.min_coverage;
        match.normal_deviation_deg =
            group_covered[g] > 0.0 ? group_deviation[g] / group_covered[g] : 0.0;
        fidelity.planes_present += match.present ? 1U : 0U;
    }
    fidelity.share_present = planes.empty() ? 1.0
                                            : static_cast<double>(fidelity.planes_present) /
                                                  static_cast<double>(planes.size());
    fidelity.area_weighted_normal_deviation_deg =
        assigned_area > 0.0 ? deviation_sum / assigned_area : 0.0;
    return fidelity;
}

}  // namespace citylod
