#pragma once
// Overlapping tiles: exports whose tiles repeat the surface near their borders instead of cutting
// it there. The seam weld cannot join such tiles (it only merges border vertices), so buildings
// near those borders would come out with doubled faces; the city reports them.

#include <array>
#include <cstddef>
#include <vector>

#include "tile_soup.h"

namespace citylod::tiler::detail
{

//! Chosen by us: tiles cut along their borders overlap by nothing (their boxes touch), tiles that
//! keep whole triangles across a border by up to about two edges; a real overlap is wider.
inline constexpr double kOverlapEdges = 5.0;
//! Chosen by us: a few faces of both tiles in the overlap can be stray slivers; more is surface.
inline constexpr std::size_t kOverlapMinFaces = 10;

//! xy rectangle minx, miny, maxx, maxy.
using Rect2 = std::array<double, 4>;

struct BoxOverlap
{
    std::size_t a = 0;
    std::size_t b = 0;  //!< a < b
    Rect2 rect{};       //!< the intersection of their xy extents
};

//! Pairs of tiles whose xy boxes overlap by more than \p min_width_m both ways, in (a, b) order.
[[nodiscard]] std::vector<BoxOverlap> box_overlaps(const std::vector<Box3>& boxes,
                                                   double min_width_m);

//! Faces of \p soup whose centroid lies inside \p rect.
[[nodiscard]] std::size_t faces_inside(const TileSoup& soup, const Rect2& rect);

}  // namespace citylod::tiler::detail
