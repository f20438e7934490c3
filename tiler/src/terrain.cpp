#include "detail/terrain.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace citylod::tiler::detail
{
namespace
{

constexpr float kUnknown = std::numeric_limits<float>::infinity();

std::uint64_t pack(std::int64_t i, std::int64_t j)
{
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32U) |
           static_cast<std::uint64_t>(static_cast<std::uint32_t>(j));
}

void unpack(std::uint64_t key, std::int64_t& i, std::int64_t& j)
{
    i = static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32U));
    j = static_cast<std::int32_t>(static_cast<std::uint32_t>(key & 0xFFFFFFFFULL));
}

}  // namespace

void TerrainGrid::add(const Vec3d& p)
{
    const auto i = static_cast<std::int64_t>(std::floor(p[0] / cell_));
    const auto j = static_cast<std::int64_t>(std::floor(p[1] / cell_));
    const auto z = static_cast<float>(p[2]);
    auto [it, inserted] = lowest_.try_emplace(pack(i, j), z);
    if (!inserted)
    {
        it->second = std::min(it->second, z);
    }
}

void sliding_extreme(std::vector<float>& line, int radius, bool minimum)
{
    const auto n = static_cast<std::int64_t>(line.size());
    std::vector<float> out(line.size(), kUnknown);
    std::deque<std::int64_t> window;  // indices of candidates, values monotonic
    const auto better = [&](float a, float b) { return minimum ? a <= b : a >= b; };
    for (std::int64_t i = 0; i < n + radius; ++i)
    {
        if (i < n && line[static_cast<std::size_t>(i)] != kUnknown)
        {
            while (!window.empty() && better(line[static_cast<std::size_t>(i)],
                                             line[static_cast<std::size_t>(window.back())]))
            {
                window.pop_back();
            }
            window.push_back(i);
        }
        const std::int64_t centre = i - radius;
        while (!window.empty() && window.front() < centre - radius)
        {
            window.pop_front();
        }
        if (centre >= 0 && centre < n && !window.empty())
        {
            out[static_cast<std::size_t>(centre)] = line[static_cast<std::size_t>(window.front())];
        }
    }
    line.swap(out);
}

void TerrainGrid::finish(double window_m)
{
    if (lowest_.empty())
    {
        return;
    }
    std::int64_t imin = std::numeric_limits<std::int64_t>::max();
    std::int64_t jmin = imin;
    std::int64_t imax = std::numeric_limits<std::int64_t>::min();
    std::int64_t jmax = imax;
    for (const auto& [key, z] : lowest_)
    {
        std::int64_t i = 0;
        std::int64_t j = 0;
        unpack(key, i, j);
        imin = std::min(imin, i);
        imax = std::max(imax, i);
        jmin = std::min(jmin, j);
        jmax = std::max(jmax, j);
    }
    i0_ = imin;
    j0_ = jmin;
    nx_ = imax - imin + 1;
    ny_ = jmax - jmin + 1;
    grid_.assign(static_cast<std::size_t>(nx_ * ny_), kUnknown);
    for (const auto& [key, z] : lowest_)
    {
        std::int64_t i = 0;
        std::int64_t j = 0;
        unpack(key, i, j);
        grid_[static_cast<std::size_t>((j - j0_) * nx_ + (i - i0_))] = z;
    }
    lowest_.clear();
    const int radius = std::max(1, static_cast<int>(std::ceil(0.5 * window_m / cell_)));
    const auto pass = [&](bool minimum)
    {
        std::vector<float> line;
        for (std::int64_t j = 0; j < ny_; ++j)
        {
            line.assign(grid_.begin() + j * nx_, grid_.begin() + (j + 1) * nx_);
            sliding_extreme(line, radius, minimum);
            std::copy(line.begin(), line.end(), grid_.begin() + j * nx_);
        }
        line.resize(static_cast<std::size_t>(ny_));
        for (std::int64_t i = 0; i < nx_; ++i)
        {
            for (std::int64_t j = 0; j < ny_; ++j)
            {
                line[static_cast<std::size_t>(j)] = grid_[static_cast<std::size_t>(j * nx_ + i)];
            }
            sliding_extreme(line, radius, minimum);
            for (std::int64_t j = 0; j < ny_; ++j)
            {
                grid_[static_cast<std::size_t>(j * nx_ + i)] = line[static_cast<std::size_t>(j)];
            }
        }
    };
    pass(true);
    pass(false);
}

double TerrainGrid::height(double x, double y) const
{
    const auto i = static_cast<std::int64_t>(std::floor(x / cell_)) - i0_;
    const auto j = static_cast<std::int64_t>(std::floor(y / cell_)) - j0_;
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_)
    {
        return std::numeric_limits<double>::infinity();
    }
    return static_cast<double>(grid_[static_cast<std::size_t>(j * nx_ + i)]);
}

std::size_t TerrainGrid::bytes() const
{
    return grid_.capacity() * sizeof(float);
}

}  // namespace citylod::tiler::detail
