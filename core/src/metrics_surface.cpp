// Flattening a mesh for the metrics and drawing area-uniform samples on it (see
// detail/metrics_surface.h).

#include "detail/metrics_surface.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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
    std::vector<FaceHandle> faces;
    faces.reserve(mesh.n_faces());
    for (auto f : mesh.faces())
    {
        faces.push_back(f);
    }
    // Each face fills its own slot in parallel (the mesh is only read); the first bad face in
    // face order is reported, whatever the thread count.
    constexpr std::size_t kNoFace = std::numeric_limits<std::size_t>::max();
    std::vector<double> area(faces.size());
    surface.triangles.resize(faces.size());
    std::atomic<std::size_t> first_bad{kNoFace};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t i = range.begin(); i != range.end(); ++i)
                          {
                              const HalfedgeHandle h0 = mesh.halfedge_handle(faces[i]);
                              const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
                              const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
                              auto& t = surface.triangles[i];
                              t[0] = mesh.point(mesh.to_vertex_handle(h0)) + shift;
                              t[1] = mesh.point(mesh.to_vertex_handle(h1)) + shift;
                              t[2] = mesh.point(mesh.to_vertex_handle(h2)) + shift;
                              if (!finite(t[0]) || !finite(t[1]) || !finite(t[2]))
                              {
                                  std::size_t seen = first_bad.load();
                                  while (i < seen && !first_bad.compare_exchange_weak(seen, i))
                                  {
                                  }
                              }
                              area[i] = 0.5 * OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
                          }
                      });
    if (const std::size_t bad = first_bad.load(); bad != kNoFace)
    {
        return Status::error(Errc::invalid_geometry, std::string(name) + ": face " +
                                                         std::to_string(faces[bad].idx()) +
                                                         " has a non-finite corner");
    }
    surface.cumulative_area.resize(faces.size());
    double total = 0.0;
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        total += area[i];
        surface.cumulative_area[i] = total;
    }
    if (!(total > 0.0))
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
