#pragma once
// The terrain of the `components` ground split: the lowest point of each grid cell over the whole
// city, opened morphologically (erosion then dilation over a square window), which removes what
// is narrower than the window (buildings, trees, cars) and keeps the slope of the ground. Cells
// are anchored at multiples of the cell size, not at the tiles, so moving the tile grid changes
// nothing.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::tiler::detail
{

class TerrainGrid
{
public:
    explicit TerrainGrid(double cell_m = 1.0) : cell_(cell_m) {}

    void add(const Vec3d& p);
    //! Ends the accumulation; \p window_m is the width of the opening's window.
    void finish(double window_m);
    //! Terrain height below (x, y); +infinity where no cell within the window saw a point.
    [[nodiscard]] double height(double x, double y) const;
    [[nodiscard]] std::size_t bytes() const;

private:
    double cell_;
    std::unordered_map<std::uint64_t, float> lowest_;
    std::int64_t i0_ = 0;
    std::int64_t j0_ = 0;
    std::int64_t nx_ = 0;
    std::int64_t ny_ = 0;
    std::vector<float> grid_;
};

//! One pass of a sliding minimum (or maximum) of half-width \p radius along a strided line;
//! +infinity entries (no data) are skipped by the minimum and ignored by the maximum.
void sliding_extreme(std::vector<float>& line, int radius, bool minimum);

}  // namespace citylod::tiler::detail
