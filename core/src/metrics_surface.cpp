// Flattening a mesh for the metrics and drawing area-uniform samples on it (see
// detail/metrics_surface.h).

#include "detail/metrics_surface.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace citylod::detail
{
namespace
{

bool finite(const Vec3d& p)
{
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

}  // namespace

Status flatten_surface(const Mesh& mesh, const Vec3d& shift, std::string_view name,
                       FlatSurface& surface)
{
    surface = {};
    surface.triangles.reserve(mesh.n_faces());
    surface.cumulative_area.reserve(mesh.n_faces());
    double area = 0.0;
    for (auto f : mesh.faces())
    {
        std::array<Vec3d, 3> t{};
        std::size_t k = 0;
        for (auto v : mesh.fv_range(f))
        {
            if (k < 3)
            {
                t[k] = mesh.point(v) + shift;
            }
            ++k;
        }
        if (k != 3)
        {
            return Status::error(Errc::not_triangle_mesh,
                                 std::string(name) + ": face " + std::to_string(f.idx()) +
                                     " has " + std::to_string(k) + " corners");
        }
        if (!finite(t[0]) || !finite(t[1]) || !finite(t[2]))
        {
            return Status::error(Errc::invalid_geometry,
                                 std::string(name) + ": face " + std::to_string(f.idx()) +
                                     " has a non-finite corner");
        }
        area += 0.5 * OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
        surface.triangles.push_back(t);
        surface.cumulative_area.push_back(area);
    }
    if (!(area > 0.0))
    {
        return Status::error(Errc::empty_mesh,
                             std::string(name) + ": no face of positive area to measure");
    }
    surface.vertices.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices())
    {
        if (!mesh.is_isolated(v))
        {
            surface.vertices.push_back(mesh.point(v) + shift);
        }
    }
    return Status::success();
}

Vec3d area_sample(const FlatSurface& surface, std::size_t index, std::size_t count,
                  std::uint64_t stream, std::uint32_t* triangle)
{
    const auto k = static_cast<std::uint64_t>(index) * 3;
    const double r0 = unit_interval(splitmix64_at(stream, k));
    const double r1 = unit_interval(splitmix64_at(stream, k + 1));
    const double r2 = unit_interval(splitmix64_at(stream, k + 2));
    const double total = surface.area();
    const double target = (static_cast<double>(index) + r0) / static_cast<double>(count) * total;
    const auto& cumulative = surface.cumulative_area;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    if (it == cumulative.end())
    {
        // target rounded up to the total: the last triangle of positive area.
        it = std::lower_bound(cumulative.begin(), cumulative.end(), total);
    }
    const auto t = static_cast<std::size_t>(it - cumulative.begin());
    if (triangle != nullptr)
    {
        *triangle = static_cast<std::uint32_t>(t);
    }
    // Uniform on the triangle: sqrt(r1) spreads the samples evenly from corner a to edge bc.
    const double s = std::sqrt(r1);
    const auto& c = surface.triangles[t];
    return c[0] * (1.0 - s) + c[1] * (s * (1.0 - r2)) + c[2] * (s * r2);
}

}  // namespace citylod::detail
