#pragma once
// The buildings of a tiled city before they are joined with the ground: exact polygon models
// without their ground surface, in city-local coordinates (relative to SRSOrigin).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/gen/cityjson.h"
#include "citylod/synth/building.h"
#include "citylod/synth/model.h"

namespace citylod::gen::detail
{

using Ring3 = std::vector<Vec3d>;

struct CityBuilding
{
    std::string id;
    std::string shape;
    synth::PolygonModel model;  // no ground polygons; walls end on the footprint outline
    // Outline loops at the foot of the walls, counter-clockwise seen from above; their points are
    // exactly the model's wall-bottom corners, so the ground can meet the walls edge to edge.
    std::vector<Ring3> footprint;
    std::vector<std::pair<std::string, std::string>> attributes;
};

// A synthetic shape, its bottom removed, footprint from the bottom polygon; local frame of the
// shape (metres, z = 0 at the foot).
[[nodiscard]] CityBuilding synthetic_building(synth::Shape shape);

// A CityJSON building, ground surfaces removed (the footprint is their union), in the frame of
// \p frame_origin (CRS coordinates of the city-local origin).
[[nodiscard]] Result<CityBuilding> cityjson_building(const CityJsonBuilding& building,
                                                     const Vec3d& model_origin,
                                                     const Vec3d& frame_origin);

// Rotates by \p yaw (radians, about the vertical through \p pivot) and then translates by
// \p offset; the same input point always maps to the same output point.
void move_building(CityBuilding& building, const Vec3d& pivot, double yaw, const Vec3d& offset);

// Area centroid of the footprint (xy) and the radius of the smallest disc around it holding it.
[[nodiscard]] Vec3d footprint_centroid(const CityBuilding& building);
[[nodiscard]] double footprint_radius(const CityBuilding& building, const Vec3d& centre);

// Footprint area in the quadrant of \p corner given by the signs (+1 / -1) in x and y.
[[nodiscard]] double footprint_area_in_quadrant(const CityBuilding& building, const Vec3d& corner,
                                                double sx, double sy);

// Removes the polygons for which \p drop is true and renumbers surfaces and truth planes.
void remove_polygons(synth::PolygonModel& model, const std::vector<bool>& drop);

}  // namespace citylod::gen::detail
