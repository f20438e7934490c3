#include "detail/tile_overlap.h"

#include <algorithm>
#include <numeric>

namespace citylod::tiler::detail
{

std::vector<BoxOverlap> box_overlaps(const std::vector<Box3>& boxes, double min_width_m)
{
    // Sweep along x: only tiles whose x ranges overlap are compared, so a grid of n tiles costs
    // about n sqrt(n) box tests rather than n^2.
    std::vector<std::size_t> order(boxes.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t i, std::size_t j)
              { return boxes[i][0] != boxes[j][0] ? boxes[i][0] < boxes[j][0] : i < j; });
    std::vector<BoxOverlap> found;
    for (std::size_t k = 0; k < order.size(); ++k)
    {
        const Box3& p = boxes[order[k]];
        if (box_is_empty(p))
        {
            continue;
        }
        for (std::size_t l = k + 1; l < order.size() && boxes[order[l]][0] < p[3] - min_width_m;
             ++l)
        {
            const Box3& q = boxes[order[l]];
            const Rect2 rect{std::max(p[0], q[0]), std::max(p[1], q[1]), std::min(p[3], q[3]),
                             std::min(p[4], q[4])};
            if (box_is_empty(q) || rect[2] - rect[0] <= min_width_m ||
                rect[3] - rect[1] <= min_width_m)
            {
                continue;
            }
            found.push_back({std::min(order[k], order[l]), std::max(order[k], order[l]), rect});
        }
    }
    std::sort(found.begin(), found.end(),
              [](const BoxOverlap& x, const BoxOverlap& y)
              { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    return found;
}

std::size_t faces_inside(const TileSoup& soup, const Rect2& rect)
{
    std::size_t count = 0;
    for (const Triangle& t : soup.triangles)
    {
        const Vec3d c = (soup.points[t[0]] + soup.points[t[1]] + soup.points[t[2]]) / 3.0;
        count += c[0] > rect[0] && c[0] < rect[2] && c[1] > rect[1] && c[1] < rect[3] ? 1U : 0U;
    }
    return count;
}

}  // namespace citylod::tiler::detail
