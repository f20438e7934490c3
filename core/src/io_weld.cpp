// Vertex welding: exact (hash on the coordinates' bits) and near (grid hashing + union-find).
// Both are deterministic: every merged group is represented by its lowest index, whatever the order
// in which pairs are found.

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "detail/io_build.h"
#include "detail/io_hash.h"

namespace citylod::detail
{
namespace
{

std::uint64_t coordinate_bits(double x)
{
    return std::bit_cast<std::uint64_t>(x == 0.0 ? 0.0 : x);
}

std::uint64_t position_hash(const Vec3d& p)
{
    return mix_bits(
        coordinate_bits(p[0]) ^
        mix_bits(coordinate_bits(p[1]) ^ mix_bits(coordinate_bits(p[2]) + 0x9E3779B97F4A7C15ULL)));
}

struct CellEntry
{
    std::array<std::int64_t, 3> cell;
    std::uint32_t id;
};

bool cell_less(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b)
{
    return a < b;
}

std::int64_t cell_coordinate(double x, double tolerance)
{
    // Clamped so that absurd tolerances (1e-300) cannot overflow; clamped cells only get crowded.
    constexpr double kLimit = 4.0e18;
    return static_cast<std::int64_t>(std::clamp(std::floor(x / tolerance), -kLimit, kLimit));
}

// Union-find whose root is always the smallest index of its set.
class MinUnionFind
{
public:
    explicit MinUnionFind(std::size_t size) : parent_(size)
    {
        std::iota(parent_.begin(), parent_.end(), 0U);
    }

    std::uint32_t find(std::uint32_t x)
    {
        while (parent_[x] != x)
        {
            parent_[x] = parent_[parent_[x]];
            x = parent_[x];
        }
        return x;
    }

    void unite(std::uint32_t a, std::uint32_t b)
    {
        a = find(a);
        b = find(b);
        if (a < b)
        {
            parent_[b] = a;
        }
        else if (b < a)
        {
            parent_[a] = b;
        }
    }

private:
    std::vector<std::uint32_t> parent_;
};

}  // namespace

std::vector<std::uint32_t> weld_exact(std::span<const Vec3d> points, std::size_t& welded)
{
    std::vector<std::uint32_t> remap(points.size());
    IdHashTable table(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        const Vec3d& p = points[i];
        const auto id = static_cast<std::uint32_t>(i);
        const std::uint32_t found = table.find_or_insert(
            position_hash(p), id, [&](std::uint32_t other) { return points[other] == p; });
        remap[i] = found;
        welded += found != id ? 1U : 0U;
    }
    return remap;
}

void weld_near(const LocalPoints& points, double tolerance, std::vector<std::uint32_t>& remap,
               std::size_t& welded)
{
    std::vector<CellEntry> cells;
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        if (remap[i] == i)
        {
            const Vec3d p = points[i];
            cells.push_back({{cell_coordinate(p[0], tolerance), cell_coordinate(p[1], tolerance),
                              cell_coordinate(p[2], tolerance)},
                             static_cast<std::uint32_t>(i)});
        }
    }
    std::sort(cells.begin(), cells.end(),
              [](const CellEntry& a, const CellEntry& b)
              { return a.cell != b.cell ? cell_less(a.cell, b.cell) : a.id < b.id; });

    MinUnionFind sets(points.size());
    const double tolerance_sq = tolerance * tolerance;
    for (const CellEntry& entry : cells)
    {
        const Vec3d p = points[entry.id];
        for (std::int64_t dx = -1; dx <= 1; ++dx)
        {
            for (std::int64_t dy = -1; dy <= 1; ++dy)
            {
                for (std::int64_t dz = -1; dz <= 1; ++dz)
                {
                    const std::array<std::int64_t, 3> key = {entry.cell[0] + dx, entry.cell[1] + dy,
                                                             entry.cell[2] + dz};
                    auto it = std::lower_bound(cells.begin(), cells.end(), key,
                                               [](const CellEntry& c, const auto& k)
                                               { return cell_less(c.cell, k); });
                    for (; it != cells.end() && it->cell == key; ++it)
                    {
                        // Each pair once; the union's result does not depend on the order.
                        if (it->id > entry.id && (points[it->id] - p).sqrnorm() <= tolerance_sq)
                        {
                            sets.unite(entry.id, it->id);
                        }
                    }
                }
            }
        }
    }
    for (const CellEntry& entry : cells)
    {
        welded += sets.find(entry.id) != entry.id ? 1U : 0U;
    }
    for (std::uint32_t& target : remap)
    {
        target = sets.find(target);
    }
}

}  // namespace citylod::detail
