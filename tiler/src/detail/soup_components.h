#pragma once
// Connected components of a tile soup and the ground rule of the `components` split.

#include <cstdint>
#include <vector>

#include "terrain.h"
#include "tile_soup.h"

namespace citylod::tiler::detail
{

//! Per face: its component among the faces with keep[f] != 0 (faces sharing a vertex are
//! connected), numbered in the order of their lowest face; -1 for the other faces.
[[nodiscard]] std::vector<std::int32_t> soup_components(const TileSoup& soup,
                                                        const std::vector<char>& keep,
                                                        std::int32_t& count);

struct GroundRule
{
    double height_m = 0.5;
    double max_slope_deg = 50.0;
};

//! Per face: 1 when all its corners are at most rule.height_m above the terrain and its normal
//! is within rule.max_slope_deg of vertical (either way up).
[[nodiscard]] std::vector<char> ground_faces(const TileSoup& soup, const TerrainGrid& terrain,
                                             const GroundRule& rule);

}  // namespace citylod::tiler::detail
