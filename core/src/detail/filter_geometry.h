#pragma once
// Per-face state of one filter iteration, packed into one cache line: the filtering sweep reads it
// for every neighbour, so centroid, area and normal arrive with a single miss.

#include "citylod/core/mesh.h"

namespace citylod::detail
{

struct alignas(64) FaceGeometry
{
    Vec3d centroid{0.0, 0.0, 0.0};
    double area = 0.0;
    Vec3d normal{0.0, 0.0, 0.0};  // eq. (1); the previous one (or zero) when the face is degenerate
    double perimeter = 0.0;  // with border edges counted twice (see FilterTopology::border_edges)
};

static_assert(sizeof(FaceGeometry) == 64);

}  // namespace citylod::detail
