#pragma once
// The whole city as one exact polygon model: the buildings and a ground TIN with a hole at every
// footprint, triangulated so the ground meets the walls edge to edge.

#include <vector>

#include "citylod/core/status.h"
#include "citylod/gen/tiled_city.h"

#include "city_layout.h"
#include "city_model.h"

namespace citylod::gen::detail
{

struct CitySurface
{
    synth::PolygonModel model;     // part = building index, -1 for the ground; explicit planes
    std::vector<int> plane_begin;  // per building: its first truth plane in model
    std::vector<int> plane_count;
    int ground_plane = -1;  // the flat ground's plane, -1 for a terrain TIN
};

[[nodiscard]] Result<CitySurface> assemble_city(const std::vector<CityBuilding>& buildings,
                                                const Extent& extent, const TiledCitySpec& spec);

}  // namespace citylod::gen::detail
