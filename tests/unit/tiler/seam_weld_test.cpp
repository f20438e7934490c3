// The streamed seam weld against a brute-force weld of the same borders (every vertex against
// every vertex of every other tile), and the sweep's bound on what it holds.

#include "../../../tiler/src/detail/seam_weld.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace citylod::tiler::detail
{
namespace
{

struct WeldInput
{
    std::vector<TileBorder> borders;
    std::vector<Box3> boxes;
};

// A grid of square tiles whose sides share vertices up to a jitter well under the tolerance; a few
// lone vertices have no twin, and three tiles (if asked) hold
// a chain that would weld two vertices of one tile together.
WeldInput tile_grid(int nx, int ny, double tolerance, unsigned seed, bool crowded_seam)
{
    constexpr double kSide = 10.0;
    constexpr int kPerSide = 12;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.2 * tolerance, 0.2 * tolerance);
    std::uniform_real_distribution<double> height(0.0, 5.0);
    std::uniform_real_distribution<double> along(0.0, kSide);
    // Tile indices are a shuffle of the grid: the weld must not rely on them being in space order.
    std::vector<int> index_of(static_cast<std::size_t>(nx * ny));
    std::iota(index_of.begin(), index_of.end(), 0);
    std::shuffle(index_of.begin(), index_of.end(), rng);
    WeldInput input;
    input.borders.resize(index_of.size());
    input.boxes.resize(index_of.size());
    // The seam points of the whole grid: every tile takes the ones on its outline.
    std::vector<Vec3d> seam_points;
    for (int gx = 0; gx <= nx; ++gx)
    {
        for (int gy = 0; gy <= ny; ++gy)
        {
            for (int k = 0; k < kPerSide; ++k)
            {
                const double t = kSide * k / kPerSide;
                seam_points.emplace(seam_points.end(), gx * kSide, gy * kSide + t, height(rng));
                if (k > 0)  // the grid corner once
                {
                    seam_points.emplace(seam_points.end(), gx * kSide + t, gy * kSide, height(rng));
                }
            }
        }
    }
    for (int gx = 0; gx < nx; ++gx)
    {
        for (int gy = 0; gy < ny; ++gy)
        {
            const auto tile =
                static_cast<std::size_t>(index_of[static_cast<std::size_t>(gx * ny + gy)]);
            const double x0 = gx * kSide;
            const double y0 = gy * kSide;
            std::vector<Vec3d> points;
            for (const Vec3d& p : seam_points)
            {
                if (p[0] >= x0 - 1e-9 && p[0] <= x0 + kSide + 1e-9 && p[1] >= y0 - 1e-9 &&
                    p[1] <= y0 + kSide + 1e-9)
                {
                    points.push_back(p + Vec3d(jitter(rng), jitter(rng), jitter(rng)));
                }
            }
            for (int lone = 0; lone < 3; ++lone)
            {
                points.emplace_back(x0 + along(rng), y0, height(rng) + 10.0);
            }
            if (crowded_seam)
            {
                // At the corner of tiles (0,0), (1,0) and (0,1), a chain of mutual nearest pairs
                // a1-b, b-c, c-a2 whose ends are two vertices of tile (0,0).
                const Vec3d corner(kSide, kSide, 20.0);
                const Vec3d step(0.3 * tolerance, 0.0, 0.0);
                if (gx == 0 && gy == 0)
                {
                    points.push_back(corner);
                    points.push_back(corner + 3.0 * step);
                }
                else if (gx == 1 && gy == 0)
                {
                    points.push_back(corner + step);
                }
                else if (gx == 0 && gy == 1)
                {
                    points.push_back(corner + 2.0 * step);
                }
            }
            TileBorder& border = input.borders[tile];
            Box3 box = empty_box();
            grow(box, Vec3d(x0, y0, 0.0));
            grow(box, Vec3d(x0 + kSide, y0 + kSide, 5.0));
            for (std::size_t k = 0; k < points.size(); ++k)
            {
                // Soup indices with gaps, ascending, as a tile's boundary list is.
                border.vertices.push_back(static_cast<std::uint32_t>(3 * k + 1));
                border.positions.push_back(points[k]);
                grow(box, points[k]);
            }
            input.boxes[tile] = box;
        }
    }
    return input;
}

using TileSeams = std::vector<std::vector<SeamVertex>>;

// Every vertex's nearest vertex in every other tile by a full scan; mutual pairs joined.
TileSeams brute_force_weld(const WeldInput& input, double tolerance, std::size_t& ambiguous)
{
    std::vector<std::pair<std::size_t, std::size_t>> nodes;  // (tile, k), in (tile, k) order
    for (std::size_t t = 0; t < input.borders.size(); ++t)
    {
        for (std::size_t k = 0; k < input.borders[t].vertices.size(); ++k)
        {
            nodes.push_back({t, k});
        }
    }
    const auto position = [&](std::size_t n)
    { return input.borders[nodes[n].first].positions[nodes[n].second]; };
    std::vector<std::map<std::size_t, std::size_t>> nearest(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        std::map<std::size_t, std::pair<double, std::size_t>> best;
        for (std::size_t j = 0; j < nodes.size(); ++j)
        {
            const double d2 = (position(i) - position(j)).sqrnorm();
            if (nodes[j].first == nodes[i].first || d2 > tolerance * tolerance)
            {
                continue;
            }
            auto [slot, inserted] = best.try_emplace(nodes[j].first, d2, j);
            if (!inserted && std::pair(d2, j) < slot->second)
            {
                slot->second = {d2, j};
            }
        }
        for (const auto& [tile, found] : best)
        {
            nearest[i][tile] = found.second;
        }
    }
    std::vector<std::size_t> parent(nodes.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    const auto root = [&](std::size_t n)
    {
        while (parent[n] != n)
        {
            n = parent[n];
        }
        return n;
    };
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        for (const auto& [tile, j] : nearest[i])
        {
            const auto back = nearest[j].find(nodes[i].first);
            if (back != nearest[j].end() && back->second == i)
            {
                const std::size_t a = root(i);
                const std::size_t b = root(j);
                parent[std::max(a, b)] = std::min(a, b);
            }
        }
    }
    std::map<std::size_t, std::vector<std::size_t>> clusters;
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
        clusters[root(i)].push_back(i);
    }
    TileSeams seams(input.borders.size());
    ambiguous = 0;
    std::uint32_t next = 0;
    for (const auto& [unused, members] : clusters)
    {
        if (members.size() < 2)
        {
            continue;
        }
        std::set<std::size_t> tiles;
        Vec3d sum(0.0, 0.0, 0.0);
        for (std::size_t n : members)
        {
            tiles.insert(nodes[n].first);
            sum += position(n);
        }
        if (tiles.size() != members.size())
        {
            ++ambiguous;
            continue;
        }
        for (std::size_t n : members)
        {
            const auto [t, k] = nodes[n];
            seams[t].push_back(
                {input.borders[t].vertices[k], next, sum / static_cast<double>(members.size())});
        }
        ++next;
    }
    for (auto& seam : seams)
    {
        std::sort(seam.begin(), seam.end(),
                  [](const SeamVertex& a, const SeamVertex& b) { return a.vertex < b.vertex; });
    }
    return seams;
}

struct StreamedWeld
{
    TileSeams seams;
    std::vector<std::vector<SeamMember>> clusters;
    SeamWeldStats stats;
    std::size_t reads = 0;
};

StreamedWeld streamed_weld(const WeldInput& input, double tolerance)
{
    StreamedWeld out;
    out.seams.resize(input.borders.size());
    std::vector<int> emitted(input.borders.size(), 0);
    const BorderReader read = [&](std::size_t tile)
    {
        ++out.reads;
        return input.borders[tile];
    };
    const SeamTileSink keep = [&](std::size_t tile, std::vector<SeamVertex>&& seam)
    {
        ++emitted[tile];
        out.seams[tile] = std::move(seam);
    };
    const SeamClusterSink list = [&](std::uint32_t cluster, std::span<const SeamMember> members)
    {
        EXPECT_EQ(cluster, out.clusters.size());
        out.clusters.emplace_back(members.begin(), members.end());
    };
    out.stats = weld_seams(input.boxes, tolerance, read, keep, list);
    EXPECT_TRUE(std::all_of(emitted.begin(), emitted.end(), [](int n) { return n == 1; }))
        << "every tile's welded vertices are handed out exactly once";
    return out;
}

// Positions bit for bit, and the same vertices in one cluster (cluster numbers may differ).
void expect_same_weld(const TileSeams& streamed, const TileSeams& reference)
{
    ASSERT_EQ(streamed.size(), reference.size());
    std::map<std::uint32_t, std::uint32_t> cluster_map;
    std::size_t welded = 0;
    for (std::size_t t = 0; t < reference.size(); ++t)
    {
        ASSERT_EQ(streamed[t].size(), reference[t].size()) << "tile " << t;
        for (std::size_t k = 0; k < reference[t].size(); ++k)
        {
            const SeamVertex& s = streamed[t][k];
            const SeamVertex& r = reference[t][k];
            ASSERT_EQ(s.vertex, r.vertex) << "tile " << t;
            EXPECT_EQ(s.position, r.position) << "tile " << t << " vertex " << s.vertex;
            auto [slot, inserted] = cluster_map.try_emplace(s.cluster, r.cluster);
            EXPECT_EQ(slot->second, r.cluster) << "tile " << t << " vertex " << s.vertex;
            ++welded;
        }
    }
    EXPECT_GT(welded, 0u);
}

TEST(SeamWeld, StreamedWeldEqualsTheBruteForceWeld)
{
    for (unsigned seed : {1u, 2u, 3u})
    {
        const double tolerance = 0.1;
        const WeldInput input = tile_grid(4, 3, tolerance, seed, seed == 2);
        std::size_t ambiguous = 0;
        const TileSeams reference = brute_force_weld(input, tolerance, ambiguous);
        const StreamedWeld streamed = streamed_weld(input, tolerance);
        SCOPED_TRACE(seed);
        expect_same_weld(streamed.seams, reference);
        EXPECT_EQ(streamed.stats.ambiguous_clusters, ambiguous);
        EXPECT_EQ(streamed.reads, input.borders.size());
        if (seed == 2)
        {
            EXPECT_GE(ambiguous, 1u) << "the crowded seam point is left unwelded";
        }
    }
}

TEST(SeamWeld, ClustersListTheirMembersInTileOrder)
{
    const double tolerance = 0.1;
    const WeldInput input = tile_grid(3, 3, tolerance, 7, false);
    const StreamedWeld streamed = streamed_weld(input, tolerance);
    ASSERT_EQ(streamed.clusters.size(), streamed.stats.clusters);
    std::size_t corners = 0;
    for (std::size_t c = 0; c < streamed.clusters.size(); ++c)
    {
        const auto& members = streamed.clusters[c];
        ASSERT_GE(members.size(), 2u);
        corners += members.size() == 4 ? 1 : 0;
        for (std::size_t m = 0; m < members.size(); ++m)
        {
            if (m > 0)
            {
                EXPECT_LT(members[m - 1].tile, members[m].tile) << "one vertex per tile, sorted";
            }
            EXPECT_EQ(seam_cluster(streamed.seams[members[m].tile], members[m].vertex),
                      static_cast<std::int64_t>(c));
        }
    }
    EXPECT_EQ(corners, 4u) << "a 3 x 3 grid has four inner corners, each joining four tiles";
    EXPECT_EQ(seam_cluster(streamed.seams[0], 0), -1) << "not a border vertex";
}

TEST(SeamWeld, HoldsTheSweepFrontNotTheCity)
{
    const double tolerance = 0.1;
    const int ny = 5;
    std::vector<std::size_t> peaks;
    for (int nx : {4, 12})
    {
        const WeldInput input = tile_grid(nx, ny, tolerance, 11, false);
        const StreamedWeld streamed = streamed_weld(input, tolerance);
        std::size_t largest = 0;
        for (const TileBorder& border : input.borders)
        {
            largest = std::max(largest, border.vertices.size());
        }
        // Entering a column holds it, the column before (still reachable) and the one before
        // that (out of reach, but its clusters with the column before are not final yet).
        EXPECT_LE(streamed.stats.peak_tiles_held, static_cast<std::size_t>(3 * ny)) << nx;
        EXPECT_LE(streamed.stats.peak_vertices_held, 3 * static_cast<std::size_t>(ny) * largest);
        peaks.push_back(streamed.stats.peak_tiles_held);
    }
    EXPECT_EQ(peaks[0], peaks[1]) << "three times the city, the same front";
}

TEST(SeamWeld, NothingToWeldWithoutATolerance)
{
    const WeldInput input = tile_grid(2, 2, 0.1, 3, false);
    const StreamedWeld streamed = streamed_weld(input, 0.0);
    EXPECT_EQ(streamed.reads, 0u);
    for (const auto& seam : streamed.seams)
    {
        EXPECT_TRUE(seam.empty());
    }
}

}  // namespace
}  // namespace citylod::tiler::detail
