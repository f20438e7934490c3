// Surface distances between a reference and a result mesh (docs/metrics.md).
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings. ISPRS Journal of
//   Photogrammetry and Remote Sensing 173 (2021), section 4: the fitting error, distances from the
//   original vertices to the closest faces of the simplified model, mean and RMS.
//   P. Cignoni, C. Rocchini, R. Scopigno. Metro: measuring error on simplified surfaces. Computer
//   Graphics Forum 17 (2), 1998: both directions on surface samples, the symmetric Hausdorff
//   distance.

#include "citylod/core/metrics.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/metrics_surface.h"
#include "detail/triangle_bvh.h"

namespace citylod
{
namespace
{

// Queries per block. Blocks are fixed whatever the thread count, each reduces its own distances
// and the blocks are summed in order, so the figures have the same bits on 1 or N threads.
constexpr std::size_t kQueryBlock = 1024;

struct PartialStats
{
    double sum = 0.0;
    double sum_squared = 0.0;
    double max = 0.0;
};

template <class PointAt>
DistanceStats distance_stats(std::size_t count, const PointAt& point_at,
                             const detail::TriangleBvh& surface)
{
    DistanceStats stats;
    stats.samples = count;
    if (count == 0)
    {
        return stats;
    }
    const std::size_t blocks = (count + kQueryBlock - 1) / kQueryBlock;
    std::vector<PartialStats> partial(blocks);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t b = range.begin(); b != range.end(); ++b)
                          {
                              PartialStats s;
                              // Consecutive queries are close to each other: the last answer is
                              // a good first guess (it changes the speed, never the result).
                              std::uint32_t hint = detail::TriangleBvh::kNoTriangle;
                              const std::size_t end = std::min(count, (b + 1) * kQueryBlock);
                              for (std::size_t i = b * kQueryBlock; i < end; ++i)
                              {
                                  const auto hit = surface.closest(point_at(i), hint);
                                  hint = hit.triangle;
                                  const double d = std::sqrt(hit.distance_squared);
                                  s.sum += d;
                                  s.sum_squared += hit.distance_squared;
                                  s.max = std::max(s.max, d);
                              }
                              partial[b] = s;
                          }
                      });
    PartialStats total;
    for (const PartialStats& s : partial)
    {
        total.sum += s.sum;
        total.sum_squared += s.sum_squared;
        total.max = std::max(total.max, s.max);
    }
    const auto n = static_cast<double>(count);
    stats.mean = total.sum / n;
    stats.rms = std::sqrt(total.sum_squared / n);
    stats.max = total.max;
    return stats;
}

std::size_t sample_count(const ErrorParams& params, const detail::FlatSurface& surface)
{
    return params.samples > 0 ? params.samples
                              : std::max(params.min_samples, surface.triangles.size());
}

}  // namespace

Status validate(const ErrorParams& params)
{
    if (params.samples == 0 && params.min_samples == 0)
    {
        return Status::error(Errc::bad_params,
                             "error params: samples and min_samples are both 0 (no sample)");
    }
    return Status::success();
}

Result<SurfaceError> measure_surface_error(const Mesh& reference, const Mesh& result,
                                           const ErrorParams& params)
{
    const auto start = std::chrono::steady_clock::now();
    if (Status valid = validate(params); !valid)
    {
        return valid;
    }
    // Everything happens in the reference's local frame: the origins differ by a few whole
    // metres at most between files of one city, so the shift loses nothing.
    const Vec3d shift = mesh_origin(result) - mesh_origin(reference);
    std::array<detail::FlatSurface, 2> surfaces;
    std::array<detail::TriangleBvh, 2> trees;
    std::array<Status, 2> statuses;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, 2, 1),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                          {
                              statuses[k] = detail::flatten_surface(
                                  k == 0 ? reference : result,
                                  k == 0 ? Vec3d(0.0, 0.0, 0.0) : shift,
                                  k == 0 ? "reference" : "result", surfaces[k]);
                              if (statuses[k].ok())
                              {
                                  trees[k] = detail::TriangleBvh(surfaces[k].triangles);
                              }
                          }
                      });
    for (const Status& status : statuses)
    {
        if (!status.ok())
        {
            return status;
        }
    }
    const detail::FlatSurface& ref = surfaces[0];
    const detail::FlatSurface& res = surfaces[1];
    const detail::TriangleBvh& ref_tree = trees[0];
    const detail::TriangleBvh& res_tree = trees[1];
    // One stream for both surfaces: measuring B against A then draws the very samples of A
    // against B, so the symmetric figures (Hausdorff, mean_symmetric) do not depend on the order.
    const std::uint64_t stream = detail::splitmix64_at(params.seed, 0);
    const std::size_t ref_samples = sample_count(params, ref);
    const std::size_t res_samples = sample_count(params, res);

    SurfaceError error;
    error.reference_to_result = distance_stats(
        ref.vertices.size(), [&](std::size_t i) { return ref.vertices[i]; }, res_tree);
    error.result_vertices_to_reference = distance_stats(
        res.vertices.size(), [&](std::size_t i) { return res.vertices[i]; }, ref_tree);
    error.reference_samples_to_result = distance_stats(
        ref_samples,
        [&](std::size_t i) { return detail::area_sample(ref, i, ref_samples, stream); }, res_tree);
    error.result_to_reference = distance_stats(
        res_samples,
        [&](std::size_t i) { return detail::area_sample(res, i, res_samples, stream); }, ref_tree);
    error.hausdorff =
        std::max({error.reference_to_result.max, error.result_to_reference.max,
                  error.reference_samples_to_result.max, error.result_vertices_to_reference.max});
    error.mean_symmetric =
        0.5 * (error.reference_samples_to_result.mean + error.result_to_reference.mean);
    error.bbox_diagonal = bounding_box(reference).diagonal();
    error.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return error;
}

}  // namespace citylod
