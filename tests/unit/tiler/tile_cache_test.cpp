// The bounded tile cache and the scratch file behind it: decoded tiles alive at once stay within
// the byte budget plus the tiles callers still hold, concurrent requests decode a tile once, and a
// spilled tile comes back bit for bit.

#include "../../../tiler/src/detail/tile_cache.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../../../tiler/src/detail/tile_spill.h"

namespace citylod::tiler::detail
{
namespace
{

// A decoded tile that counts how many of its kind are alive, and the most ever alive at once.
struct Counted
{
    static inline std::atomic<int> alive{0};
    static inline std::atomic<int> most{0};
    std::size_t tile = 0;

    explicit Counted(std::size_t t) : tile(t)
    {
        const int now = ++alive;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now))
        {
        }
    }
    ~Counted() { --alive; }
    Counted(const Counted&) = delete;
    Counted& operator=(const Counted&) = delete;
};

TEST(TileCache, DecodedTilesAliveNeverExceedTheBoundPlusTheTilesInUse)
{
    constexpr std::size_t kTiles = 40;
    constexpr std::size_t kTileBytes = 1000;
    constexpr std::size_t kKept = 3;  // the budget holds three tiles
    constexpr int kThreads = 4;
    Counted::alive = 0;
    Counted::most = 0;
    std::vector<std::atomic<int>> loads(kTiles);
    {
        TileCache<Counted> cache(
            kKept * kTileBytes,
            [&](std::size_t t) -> Result<std::shared_ptr<const Counted>>
            {
                ++loads[t];
                return std::shared_ptr<const Counted>(std::make_shared<Counted>(t));
            },
            [](const Counted&) { return kTileBytes; });
        std::vector<std::thread> threads;
        std::atomic<bool> wrong{false};
        for (int k = 0; k < kThreads; ++k)
        {
            threads.emplace_back(
                [&, k]
                {
                    std::mt19937 random(static_cast<unsigned>(k));
                    for (int i = 0; i < 2000; ++i)
                    {
                        // A building holds up to two tiles at once, as a load across a seam does.
                        const std::size_t a = random() % kTiles;
                        const std::size_t b = (a + 1) % kTiles;
                        auto first = cache.get(a);
                        auto second = cache.get(b);
                        if (!first || !second || (*first)->tile != a || (*second)->tile != b)
                        {
                            wrong = true;
                        }
                        if (cache.used_bytes() > kKept * kTileBytes)
                        {
                            wrong = true;
                        }
                    }
                });
        }
        for (std::thread& thread : threads)
        {
            thread.join();
        }
        EXPECT_FALSE(wrong);
        EXPECT_LE(Counted::alive.load(), static_cast<int>(kKept));
    }
    // At most the budget's tiles in the cache plus the two each thread holds (one of them may be
    // the newest tile, kept even past the budget).
    EXPECT_LE(Counted::most.load(), static_cast<int>(kKept) + 2 * kThreads);
    EXPECT_GT(Counted::most.load(), 0);
    EXPECT_EQ(Counted::alive.load(), 0);
    // Tiles were dropped and decoded again: the bound was exercised, not avoided.
    int total = 0;
    for (const auto& count : loads)
    {
        total += count.load();
    }
    EXPECT_GT(total, static_cast<int>(kTiles));
}

TEST(TileCache, ConcurrentRequestsForOneTileDecodeItOnce)
{
    std::atomic<int> loads{0};
    TileCache<int> cache(
        1 << 20,
        [&](std::size_t t) -> Result<std::shared_ptr<const int>>
        {
            ++loads;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            return std::shared_ptr<const int>(std::make_shared<int>(static_cast<int>(t)));
        },
        [](const int&) { return std::size_t{4}; });
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k)
    {
        threads.emplace_back([&] { EXPECT_EQ(**cache.get(7), 7); });
    }
    for (std::thread& thread : threads)
    {
        thread.join();
    }
    EXPECT_EQ(loads.load(), 1);
}

TileSoup sample_soup(std::size_t n, double shift)
{
    TileSoup soup;
    for (std::size_t i = 0; i < n; ++i)
    {
        // Values with full mantissas, so that any rounding on the way would show.
        const Vec3d p(84000.0 + std::sqrt(2.0 + static_cast<double>(i)) + shift,
                      447000.0 + std::cbrt(3.0 + static_cast<double>(i)), -0.0 + std::sin(i));
        soup.points.push_back(p);
        grow(soup.bbox, p);
    }
    for (std::uint32_t i = 0; i + 2 < n; ++i)
    {
        soup.triangles.push_back({i, i + 1, i + 2});
    }
    for (std::uint32_t i = 0; i < n; i += 3)
    {
        soup.boundary_vertices.push_back(i);
    }
    return soup;
}

void expect_same_soup(const TileSoup& a, const TileSoup& b)
{
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i)
    {
        for (int k = 0; k < 3; ++k)
        {
            EXPECT_EQ(std::signbit(a.points[i][k]), std::signbit(b.points[i][k]));
            EXPECT_EQ(a.points[i][k], b.points[i][k]);
        }
    }
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.boundary_vertices, b.boundary_vertices);
    EXPECT_EQ(a.bbox, b.bbox);
}

TEST(TileSpill, GivesBackEachTileBitForBit)
{
    TileSpill spill(4);
    const TileSoup first = sample_soup(1000, 0.0);
    const TileSoup second = sample_soup(37, 0.5);
    const TileSoup empty;
    ASSERT_TRUE(spill.put(2, first));
    ASSERT_TRUE(spill.put(0, second));
    ASSERT_TRUE(spill.put(3, empty));
    EXPECT_FALSE(spill.has(1));
    EXPECT_FALSE(spill.get(1).has_value());
    EXPECT_FALSE(spill.put(4, first));  // no such slot
    std::vector<std::thread> threads;
    for (int k = 0; k < 3; ++k)
    {
        threads.emplace_back(
            [&]
            {
                for (int i = 0; i < 20; ++i)
                {
                    const std::optional<TileSoup> a = spill.get(2);
                    const std::optional<TileSoup> b = spill.get(0);
                    ASSERT_TRUE(a && b);
                    expect_same_soup(*a, first);
                    expect_same_soup(*b, second);
                }
            });
    }
    for (std::thread& thread : threads)
    {
        thread.join();
    }
    const std::optional<TileSoup> none = spill.get(3);
    ASSERT_TRUE(none.has_value());
    EXPECT_TRUE(none->triangles.empty());
}

TEST(TileSpill, GivesBackATilesGridBitForBit)
{
    TileSpill spill(2);
    const TileSoup soup = sample_soup(5000, 0.0);
    const TriangleGrid grid(soup);
    EXPECT_FALSE(spill.put_grid(0, grid));  // no tile record yet
    ASSERT_TRUE(spill.put(0, soup));
    EXPECT_FALSE(spill.get_grid(0).has_value());
    ASSERT_TRUE(spill.put_grid(0, grid));
    EXPECT_FALSE(spill.put_grid(0, grid));  // once per tile
    const std::optional<TriangleGrid> back = spill.get_grid(0);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->bytes(), grid.bytes());
    const Box3& b = soup.bbox;
    std::size_t found = 0;
    for (int i = 0; i < 8; ++i)
    {
        for (int j = 0; j < 8; ++j)
        {
            const double x = b[0] + (b[3] - b[0]) * i / 8.0;
            const double y = b[1] + (b[4] - b[1]) * j / 8.0;
            const double w = (b[3] - b[0]) / 5.0;
            EXPECT_EQ(back->query(x, y, x + w, y + w), grid.query(x, y, x + w, y + w));
            found += grid.query(x, y, x + w, y + w).size();
        }
    }
    EXPECT_GT(found, 0U);
    // The soup record is untouched by the grid written after it.
    const std::optional<TileSoup> again = spill.get(0);
    ASSERT_TRUE(again.has_value());
    expect_same_soup(*again, soup);
}

}  // namespace
}  // namespace citylod::tiler::detail
