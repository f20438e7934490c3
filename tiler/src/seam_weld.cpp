#include "detail/seam_weld.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace citylod::tiler::detail
{
namespace
{

struct Node
{
    std::uint32_t tile;
    std::uint32_t vertex;
    Vec3d p;
};

struct CellKey
{
    std::int64_t x, y, z;
    bool operator==(const CellKey& other) const
    {
        return x == other.x && y == other.y && z == other.z;
    }
};

struct CellHash
{
    std::size_t operator()(const CellKey& k) const
    {
        std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
        h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
        h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
        return static_cast<std::size_t>(h);
    }
};

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i)
{
    while (parent[i] != i)
    {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

}  // namespace

SeamWeld weld_seams(const std::vector<TileBorder>& borders, double tolerance_m)
{
    SeamWeld weld;
    weld.tile_vertices.resize(borders.size());
    std::vector<Node> nodes;
    for (std::size_t t = 0; t < borders.size(); ++t)
    {
        for (std::size_t k = 0; k < borders[t].vertices.size(); ++k)
        {
            nodes.push_back(Node{static_cast<std::uint32_t>(t), borders[t].vertices[k],
                                 borders[t].positions[k]});
        }
    }
    if (nodes.empty() || borders.size() < 2 || !(tolerance_m > 0.0))
    {
        return weld;
    }
    const double cell = tolerance_m;
    const auto key_of = [&](const Vec3d& p)
    {
        return CellKey{static_cast<std::int64_t>(std::floor(p[0] / cell)),
                       static_cast<std::int64_t>(std::floor(p[1] / cell)),
                       static_cast<std::int64_t>(std::floor(p[2] / cell))};
    };
    std::unordered_map<CellKey, std::vector<std::size_t>, CellHash> grid;
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        grid[key_of(nodes[i].p)].push_back(i);
    }

    // For every node, its nearest node in each other tile within the tolerance (ties: lower id).
    const double tol2 = tolerance_m * tolerance_m;
    std::vector<std::vector<std::pair<std::uint32_t, std::size_t>>> nearest(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        const CellKey k = key_of(nodes[i].p);
        std::vector<std::pair<std::uint32_t, std::pair<double, std::size_t>>> best;
        for (std::int64_t dz = -1; dz <= 1; ++dz)
        {
            for (std::int64_t dy = -1; dy <= 1; ++dy)
            {
                for (std::int64_t dx = -1; dx <= 1; ++dx)
                {
                    auto found = grid.find(CellKey{k.x + dx, k.y + dy, k.z + dz});
                    if (found == grid.end())
                    {
                        continue;
                    }
                    for (std::size_t j : found->second)
                    {
                        if (nodes[j].tile == nodes[i].tile)
                        {
                            continue;
                        }
                        const double d2 = (nodes[j].p - nodes[i].p).sqrnorm();
                        if (d2 > tol2)
                        {
                            continue;
                        }
                        auto slot =
                            std::find_if(best.begin(), best.end(),
                                         [&](const auto& b) { return b.first == nodes[j].tile; });
                        const std::pair<double, std::size_t> candidate{d2, j};
                        if (slot == best.end())
                        {
                            best.push_back({nodes[j].tile, candidate});
                        }
                        else if (candidate < slot->second)
                        {
                            slot->second = candidate;
                        }
                    }
                }
            }
        }
        for (const auto& b : best)
        {
            nearest[i].push_back({b.first, b.second.second});
        }
    }

    std::vector<std::size_t> parent(nodes.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        for (const auto& [tile, j] : nearest[i])
        {
            const auto back = std::find_if(nearest[j].begin(), nearest[j].end(),
                                           [&](const auto& b) { return b.first == nodes[i].tile; });
            if (back != nearest[j].end() && back->second == i)
            {
                const std::size_t a = find_root(parent, i);
                const std::size_t b = find_root(parent, j);
                if (a != b)
                {
                    parent[std::max(a, b)] = std::min(a, b);
                }
            }
        }
    }

    std::vector<std::vector<std::size_t>> groups;
    std::unordered_map<std::size_t, std::size_t> group_of_root;
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        const std::size_t root = find_root(parent, i);
        auto [it, inserted] = group_of_root.try_emplace(root, groups.size());
        if (inserted)
        {
            groups.emplace_back();
        }
        groups[it->second].push_back(i);
    }
    for (std::vector<std::size_t>& group : groups)
    {
        if (group.size() < 2)
        {
            continue;
        }
        // Nodes are in (tile, vertex) order already: borders are per tile, vertices sorted.
        bool same_tile_twice = false;
        for (std::size_t k = 1; k < group.size(); ++k)
        {
            same_tile_twice = same_tile_twice || nodes[group[k]].tile == nodes[group[k - 1]].tile;
        }
        if (same_tile_twice)
        {
            ++weld.ambiguous_clusters;
            continue;
        }
        Vec3d sum(0.0, 0.0, 0.0);
        std::vector<SeamMember> members;
        for (std::size_t i : group)
        {
            sum += nodes[i].p;
            members.push_back(SeamMember{nodes[i].tile, nodes[i].vertex});
        }
        const auto cluster = static_cast<std::uint32_t>(weld.clusters.size());
        weld.clusters.push_back(std::move(members));
        weld.positions.push_back(sum / static_cast<double>(group.size()));
        for (std::size_t i : group)
        {
            weld.tile_vertices[nodes[i].tile].push_back({nodes[i].vertex, cluster});
        }
    }
    // Kept for the city's life, one entry per border vertex of every tile: no growth slack.
    weld.clusters.shrink_to_fit();
    weld.positions.shrink_to_fit();
    for (auto& list : weld.tile_vertices)
    {
        std::sort(list.begin(), list.end());
        list.shrink_to_fit();
    }
    return weld;
}

std::int64_t seam_cluster(const SeamWeld& weld, std::uint32_t tile, std::uint32_t vertex)
{
    const auto& list = weld.tile_vertices[tile];
    const auto found = std::lower_bound(list.begin(), list.end(),
                                        std::pair<std::uint32_t, std::uint32_t>{vertex, 0});
    if (found == list.end() || found->first != vertex)
    {
        return -1;
    }
    return static_cast<std::int64_t>(found->second);
}

}  // namespace citylod::tiler::detail
