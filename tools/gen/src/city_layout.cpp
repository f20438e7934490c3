#include "city_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "citylod/synth/random.h"

namespace citylod::gen::detail
{
namespace
{

constexpr double kGap = 1.0;  // metres of ground at least between two buildings

struct Disc
{
    Vec3d centre;
    double radius = 0.0;
};

struct Places
{
    std::vector<Vec3d> corners_4;                 // interior tile corners for buildings on 4 tiles
    std::vector<Vec3d> corners_3;                 // ... on 3 tiles
    std::vector<std::pair<Vec3d, bool>> borders;  // border midpoints; true: horizontal border
    std::vector<Vec3d> lots;
};

// The interior corners alternate between 4 and 3 tiles, 4 first; then one building on the middle
// of every interior border segment; then the lots, in seeded order.
Places places_of(const TiledCitySpec& spec, const Extent& extent, synth::Random& random)
{
    Places places;
    const double s = spec.tile_size_m;
    int corner = 0;
    for (int l = 1; l < spec.tiles_y; ++l)
    {
        for (int k = 1; k < spec.tiles_x; ++k)
        {
            const Vec3d p(extent[0] + k * s, extent[1] + l * s, 0.0);
            (corner++ % 2 == 0 ? places.corners_4 : places.corners_3).push_back(p);
        }
    }
    for (int k = 1; k < spec.tiles_x; ++k)
    {
        for (int j = 0; j < spec.tiles_y; ++j)
        {
            places.borders.emplace_back(Vec3d(extent[0] + k * s, extent[1] + (j + 0.5) * s, 0.0),
                                        false);
        }
    }
    for (int l = 1; l < spec.tiles_y; ++l)
    {
        for (int i = 0; i < spec.tiles_x; ++i)
        {
            places.borders.emplace_back(Vec3d(extent[0] + (i + 0.5) * s, extent[1] + l * s, 0.0),
                                        true);
        }
    }
    const double lot = spec.lot_size_m;
    const int nx = static_cast<int>(std::floor((extent[2] - extent[0]) / lot));
    const int ny = static_cast<int>(std::floor((extent[3] - extent[1]) / lot));
    const double x0 = extent[0] + 0.5 * ((extent[2] - extent[0]) - nx * lot);
    const double y0 = extent[1] + 0.5 * ((extent[3] - extent[1]) - ny * lot);
    for (int j = 0; j < ny; ++j)
    {
        for (int i = 0; i < nx; ++i)
        {
            places.lots.emplace_back(x0 + (i + 0.5) * lot, y0 + (j + 0.5) * lot, 0.0);
        }
    }
    for (std::size_t i = places.lots.size(); i > 1; --i)
    {
        std::swap(places.lots[i - 1], places.lots[random.next() % i]);
    }
    return places;
}

bool fits(const Disc& disc, const std::vector<Disc>& placed, const Extent& extent)
{
    if (disc.centre[0] - disc.radius < extent[0] + kGap ||
        disc.centre[0] + disc.radius > extent[2] - kGap ||
        disc.centre[1] - disc.radius < extent[1] + kGap ||
        disc.centre[1] + disc.radius > extent[3] - kGap)
    {
        return false;
    }
    return std::none_of(
        placed.begin(), placed.end(),
        [&](const Disc& other)
        { return (other.centre - disc.centre).norm() < other.radius + disc.radius + kGap; });
}

int quadrants_covered(const CityBuilding& building, const Vec3d& corner, double min_area)
{
    int covered = 0;
    for (const double sx : {-1.0, 1.0})
    {
        for (const double sy : {-1.0, 1.0})
        {
            covered += footprint_area_in_quadrant(building, corner, sx, sy) > min_area ? 1 : 0;
        }
    }
    return covered;
}

std::string building_id(std::size_t index)
{
    char text[16];
    std::snprintf(text, sizeof(text), "B%04zu", index + 1);
    return text;
}

// Tries to place \p building so it covers exactly \p tiles quadrants of \p corner, its centroid on
// the corner or moved out along a diagonal; true when it found a place (building moved).
bool place_on_corner(CityBuilding& building, const Vec3d& corner, int tiles,
                     std::vector<Disc>& placed, const Extent& extent)
{
    const Vec3d centroid = footprint_centroid(building);
    const double radius = footprint_radius(building, centroid);
    std::vector<Vec3d> targets{corner};
    for (double t = 0.25; t <= radius; t += 0.25)
    {
        for (const double sx : {1.0, -1.0})
        {
            for (const double sy : {1.0, -1.0})
            {
                targets.push_back(corner + Vec3d(sx, sy, 0.0) * (t / std::numbers::sqrt2));
            }
        }
    }
    const double min_area = 0.5;  // m2: a part smaller than this does not count as on the tile
    for (const Vec3d& target : targets)
    {
        CityBuilding moved = building;
        move_building(moved, centroid, 0.0, target - centroid);
        const Disc disc{target, radius};
        // Exactly `tiles` quadrants hold a real part and the others nothing at all.
        if (quadrants_covered(moved, corner, min_area) == tiles &&
            quadrants_covered(moved, corner, 0.0) == tiles && fits(disc, placed, extent))
        {
            building = std::move(moved);
            placed.push_back(disc);
            return true;
        }
    }
    return false;
}

}  // namespace

Result<std::vector<CityBuilding>> place_synthetic(const TiledCitySpec& spec, const Extent& extent)
{
    synth::Random random(spec.seed * 2 + 5);
    const Places places = places_of(spec, extent, random);
    std::vector<CityBuilding> buildings;
    std::vector<Disc> placed;
    const std::size_t wanted =
        spec.building_count == 0 ? std::numeric_limits<std::size_t>::max() : spec.building_count;
    const auto add = [&](CityBuilding building, const Vec3d& pivot, double yaw, const Vec3d& target)
    {
        move_building(building, pivot, yaw, target - pivot);
        const Vec3d centre = footprint_centroid(building);
        const Disc disc{centre, footprint_radius(building, centre)};
        if (buildings.size() >= wanted || !fits(disc, placed, extent))
        {
            return;
        }
        placed.push_back(disc);
        building.id = building_id(buildings.size());
        buildings.push_back(std::move(building));
    };

    std::size_t corner_3 = 0;
    for (std::size_t c = 0; c < places.corners_4.size(); ++c)
    {
        CityBuilding hip = synthetic_building(synth::Shape::hip);
        add(hip, footprint_centroid(hip), 0.0, places.corners_4[c]);
        if (corner_3 < places.corners_3.size())
        {
            // The L's notch corner (7, 9) on the tile corner: the L covers three quadrants.
            CityBuilding ell = synthetic_building(synth::Shape::l_shape);
            add(ell, Vec3d(7.0, 9.0, 0.0), 0.0, places.corners_3[corner_3++]);
        }
    }
    for (const auto& [point, horizontal] : places.borders)
    {
        // The ridge crosses the border at right angles (a ridge on the border would make slivers).
        CityBuilding gable = synthetic_building(synth::Shape::gable);
        add(gable, footprint_centroid(gable), horizontal ? 0.5 * std::numbers::pi : 0.0, point);
    }
    for (const Vec3d& lot : places.lots)
    {
        const synth::Shape shape = spec.shapes[random.next() % spec.shapes.size()];
        const double yaw = spec.random_yaw ? 2.0 * std::numbers::pi * random.uniform() : 0.0;
        CityBuilding building = synthetic_building(shape);
        const Vec3d centroid = footprint_centroid(building);
        const double radius = footprint_radius(building, centroid);
        const double slack = std::max(0.0, 0.5 * spec.lot_size_m - radius - kGap);
        const Vec3d jitter((2.0 * random.uniform() - 1.0) * slack,
                           (2.0 * random.uniform() - 1.0) * slack, 0.0);
        add(building, centroid, yaw, lot + jitter);
    }
    if (spec.building_count > 0 && buildings.size() < spec.building_count)
    {
        return Status::error(Errc::bad_params,
                             "building_count: only " + std::to_string(buildings.size()) +
                                 " buildings fit on the tiles; use more or larger tiles");
    }
    if (buildings.empty())
    {
        return Status::error(Errc::bad_params, "tile_size_m: no building fits on the tiles");
    }
    return buildings;
}

Status place_on_lattice(std::vector<CityBuilding>& buildings, const TiledCitySpec& spec,
                        const Extent& extent)
{
    synth::Random random(spec.seed * 2 + 5);
    const Places places = places_of(spec, extent, random);
    std::vector<Disc> placed;
    std::vector<bool> done(buildings.size(), false);
    const auto first_free = [&](auto&& try_place)
    {
        for (std::size_t b = 0; b < buildings.size(); ++b)
        {
            if (!done[b] && try_place(buildings[b]))
            {
                done[b] = true;
                return;
            }
        }
    };
    std::size_t corner_3 = 0;
    for (const Vec3d& corner : places.corners_4)
    {
        first_free([&](CityBuilding& b) { return place_on_corner(b, corner, 4, placed, extent); });
        if (corner_3 < places.corners_3.size())
        {
            const Vec3d other = places.corners_3[corner_3++];
            first_free([&](CityBuilding& b)
                       { return place_on_corner(b, other, 3, placed, extent); });
        }
    }
    const auto place_at = [&](CityBuilding& b, const Vec3d& target)
    {
        const Vec3d centroid = footprint_centroid(b);
        const Disc disc{target, footprint_radius(b, centroid)};
        if (!fits(disc, placed, extent))
        {
            return false;
        }
        move_building(b, centroid, 0.0, target - centroid);
        placed.push_back(disc);
        return true;
    };
    for (const auto& border : places.borders)
    {
        first_free([&](CityBuilding& b) { return place_at(b, border.first); });
    }
    for (const Vec3d& lot : places.lots)
    {
        first_free([&](CityBuilding& b) { return place_at(b, lot); });
    }
    const auto left = static_cast<std::size_t>(std::count(done.begin(), done.end(), false));
    if (left > 0)
    {
        return Status::error(Errc::bad_params, "tile_size_m: " + std::to_string(left) + " of " +
                                                   std::to_string(buildings.size()) +
                                                   " buildings do not fit on the tiles; use "
                                                   "more or larger tiles");
    }
    return Status::success();
}

}  // namespace citylod::gen::detail
