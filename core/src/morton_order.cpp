#include "detail/morton_order.h"

#include <algorithm>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace citylod::detail
{
namespace
{

// Spreads the low 21 bits of x to every third bit.
[[nodiscard]] std::uint64_t spread_bits(std::uint64_t x)
{
    x &= 0x1FFFFFULL;
    x = (x | (x << 32)) & 0x1F00000000FFFFULL;
    x = (x | (x << 16)) & 0x1F0000FF0000FFULL;
    x = (x | (x << 8)) & 0x100F00F00F00F00FULL;
    x = (x | (x << 4)) & 0x10C30C30C30C30C3ULL;
    x = (x | (x << 2)) & 0x1249249249249249ULL;
    return x;
}

}  // namespace

std::vector<std::uint32_t> morton_face_order(const Mesh& mesh)
{
    const std::size_t nf = mesh.n_faces();
    const BoundingBox box = bounding_box(mesh);
    const Vec3d extent = box.max - box.min;
    const double largest = std::max({extent[0], extent[1], extent[2], 1e-300});
    const double cells = static_cast<double>((1U << 21) - 1U);
    const double scale = cells / largest;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(nf);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1024),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t f = range.begin(); f != range.end(); ++f)
                          {
                              const FaceHandle face(static_cast<int>(f));
                              if (mesh.status(face).deleted())
                              {
                                  keys[f] = {std::numeric_limits<std::uint64_t>::max(),
                                             static_cast<std::uint32_t>(f)};
                                  continue;
                              }
                              // Corners in halfedge order from the face's halfedge.
                              Vec3d centroid(0.0, 0.0, 0.0);
                              HalfedgeHandle h = mesh.halfedge_handle(face);
                              for (int k = 0; k < 3; ++k)
                              {
                                  centroid += mesh.point(mesh.from_vertex_handle(h));
                                  h = mesh.next_halfedge_handle(h);
                              }
                              centroid = (centroid / 3.0 - box.min) * scale;
                              std::uint64_t code = 0;
                              for (std::size_t axis = 0; axis < 3; ++axis)
                              {
                                  const double q = std::clamp(centroid[axis], 0.0, cells);
                                  code |= spread_bits(static_cast<std::uint64_t>(q)) << axis;
                              }
                              keys[f] = {code, static_cast<std::uint32_t>(f)};
                          }
                      });
    std::sort(keys.begin(), keys.end());
    std::vector<std::uint32_t> order(nf);
    for (std::size_t i = 0; i < nf; ++i)
    {
        order[i] = keys[i].second;
    }
    return order;
}

}  // namespace citylod::detail
