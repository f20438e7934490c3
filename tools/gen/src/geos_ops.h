#pragma once
// 2D polygon operations through GEOS (a dependency of GDAL): constrained Delaunay triangulation of
// polygons with holes, and the union of footprint parts.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::gen::detail
{

using Point2 = std::array<double, 2>;
using Ring2 = std::vector<Point2>;  // no repeated closing point

// Triangulates the polygon rings[0] with holes rings[1..] (GEOS's constrained Delaunay: no
// Steiner points, every ring edge is kept). Triangles index the rings' points concatenated in
// order and are counter-clockwise. parse_error names \p what when GEOS rejects the polygon.
[[nodiscard]] Result<std::vector<std::array<std::uint32_t, 3>>> constrained_triangulation(
    const std::vector<Ring2>& rings, const std::string& what);

// Union of simple polygons (outer rings only): one outer ring per resulting polygon,
// counter-clockwise, holes dropped. parse_error when GEOS cannot build them.
[[nodiscard]] Result<std::vector<Ring2>> union_outlines(const std::vector<Ring2>& rings,
                                                        const std::string& what);

// Triangulates \p outer minus the union of \p holes (which may touch or overlap) with GEOS:
// constrained Delaunay triangles as corner coordinates, counter-clockwise. Corners are input
// corners except where the union made new ones.
[[nodiscard]] Result<std::vector<std::array<Point2, 3>>> triangulate_difference(
    const Ring2& outer, const std::vector<Ring2>& holes, const std::string& what);

// Is the polygon rings[0] with holes rings[1..] valid (OGC simple features)?
[[nodiscard]] bool polygon_is_valid(const std::vector<Ring2>& rings);

// Signed area (counter-clockwise positive).
[[nodiscard]] double signed_area(const Ring2& ring);

}  // namespace citylod::gen::detail
