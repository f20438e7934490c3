#pragma once
// Exact clipping of a triangle soup at axis-parallel lines (tile borders).

#include <array>
#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::gen::detail
{

struct Soup
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::uint32_t, 3>> faces;
    std::vector<int> face_part;  // carried to every piece
};

// Cuts every face crossing the line p[axis] = c into pieces on either side. A point made on an
// edge is computed once per edge (from its lower-index end, with p[axis] set to c exactly), so
// pieces on both sides share it bit for bit; orientation and face labels are kept. Faces touching
// the line with a corner or an edge stay whole.
void split_at(Soup& soup, int axis, double c);

[[nodiscard]] double face_area(const Soup& soup, std::size_t face);

}  // namespace citylod::gen::detail
