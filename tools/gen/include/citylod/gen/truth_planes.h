#pragma once
//! \file truth_planes.h
//! Ground truth of a generated mesh as a planes file, in the shape `citylod segment --planes`
//! writes: {"planes": [{"normal": [..], "d": .., "area": .., "faces": n}], "ungrouped_faces": k}
//! in world coordinates, plus string keys saying where the data came from ("source", "shape",
//! "file" ...).

#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/synth/building.h"

namespace citylod::gen
{

//! \p building's planes are in mesh-local coordinates; \p origin is added (mesh_origin). Keys are
//! sorted (as segment's), numbers written with full precision.
[[nodiscard]] std::string truth_planes_json(
    const synth::SyntheticBuilding& building, const Vec3d& origin,
    const std::vector<std::pair<std::string, std::string>>& info);

}  // namespace citylod::gen
