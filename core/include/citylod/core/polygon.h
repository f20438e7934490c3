#pragma once
//! \file polygon.h
//! Triangulation of simple planar (or nearly planar) polygons given as a 3D vertex loop.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod
{

//! Newell's normal of a polygon loop (not normalised; its length is twice the projected area).
[[nodiscard]] Vec3d newell_normal(std::span<const Vec3d> loop);

//! Ear-clipping triangulation of a simple polygon, done in the plane of its Newell normal so
//! non-convex facades and L-shaped footprints come out right. Returns index triples into \p loop
//! with the loop's orientation. A loop that is not simple (self-intersecting) still gets
//! loop.size()-2 triangles: when no ear is left the remainder is fanned, so no part of the surface
//! is dropped.
[[nodiscard]] std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(
    std::span<const Vec3d> loop);

}  // namespace citylod
