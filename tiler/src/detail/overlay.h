#pragma once
// Exact clipping of a mesh triangle against the footprint cells (vertical prisms): the triangle
// is cut along every outline segment crossing it, and each piece gets one owner (cells.h).
//
// Every consumer (each building, each remainder, each job) cuts a triangle the same way, and the
// vertices on a triangle edge are computed from that edge and the cutting segment alone, with the
// edge's endpoints and the segment's in a canonical order: the two triangles of an edge get the
// same cut points bit for bit, so the pieces of neighbouring triangles weld exactly, and the
// pieces of one triangle partition it (no face shared or lost between owners).
//
// Why hand-written: GEOS clips in 2D and would lose the facades (vertical triangles project to
// segments) and cannot promise the shared-edge cut points; the cutting and the point-in-polygon
// test must also use the same segments to agree. OGR/GEOS does the 2D work on the footprints
// themselves (validity, buffering, reprojection, reference points).

#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

#include "cells.h"

namespace citylod::tiler::detail
{

//! A convex planar piece of a triangle, in the triangle's orientation, and its owner (-1: the
//! remainder).
struct Piece
{
    std::vector<Vec3d> polygon;
    std::int32_t owner = -1;
};

//! Appends the pieces of triangle (a, b, c) to \p out. A triangle no segment crosses is one
//! piece (the triangle itself).
void overlay_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c, const CellIndex& cells,
                      std::vector<Piece>& out);

//! Appends triangles covering a convex piece: a fan from its first corner, or from its centre
//! when a fan triangle would be degenerate (collinear corners).
void triangulate_piece(const std::vector<Vec3d>& polygon, std::vector<std::array<Vec3d, 3>>& out);

//! Below this fraction of its longest edge squared a triangle has no area (as core's builder).
inline constexpr double kZeroAreaRatio = 1e-12;

[[nodiscard]] bool zero_area_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c);

}  // namespace citylod::tiler::detail
