#pragma once
// Where the buildings of a tiled city stand: deliberate straddlers on the tile borders and corners
// first, then a lattice of lots.

#include <array>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/gen/tiled_city.h"

#include "city_model.h"

namespace citylod::gen::detail
{

// The city extent in city-local coordinates: minx, miny, maxx, maxy.
using Extent = std::array<double, 4>;

// Seeded synthetic buildings on the extent [0, tiles_x * s] x [0, tiles_y * s] (ids B0001...).
[[nodiscard]] Result<std::vector<CityBuilding>> place_synthetic(const TiledCitySpec& spec,
                                                                const Extent& extent);

// Moves the given buildings (in order) onto the straddler places and lots of the extent, by
// translations only; bad_params when they do not all fit.
[[nodiscard]] Status place_on_lattice(std::vector<CityBuilding>& buildings,
                                      const TiledCitySpec& spec, const Extent& extent);

}  // namespace citylod::gen::detail
