// The terrain of the ground split: a morphological opening of the lowest points, which removes
// what is narrower than the window and keeps the slope of the ground.

#include "../../../tiler/src/detail/terrain.h"

#include <limits>

#include <gtest/gtest.h>

namespace citylod::tiler
{
namespace
{

TEST(Terrain, SlidingMinimumAndMaximum)
{
    const float unknown = std::numeric_limits<float>::infinity();
    std::vector<float> line{5, 3, unknown, 7, 1, 8, 9};
    std::vector<float> low = line;
    detail::sliding_extreme(low, 1, true);
    EXPECT_EQ(low, (std::vector<float>{3, 3, 3, 1, 1, 1, 8}));
    std::vector<float> high = line;
    detail::sliding_extreme(high, 1, false);
    EXPECT_EQ(high, (std::vector<float>{5, 5, 7, 7, 8, 9, 9}));
}

TEST(Terrain, OpeningRemovesABuildingAndKeepsTheSlope)
{
    detail::TerrainGrid terrain(1.0);
    // A 100 m sloped ground (2 %) with a 12 m wide, 10 m high block on it.
    const auto ground = [](double x) { return 0.02 * x; };
    for (int j = 0; j < 40; ++j)
    {
        for (int i = 0; i < 100; ++i)
        {
            const double x = i + 0.5;
            const double y = j + 0.5;
            const bool roof = x > 44 && x < 56 && y > 14 && y < 26;
            terrain.add(Vec3d(x, y, ground(x) + (roof ? 10.0 : 0.0)));
        }
    }
    terrain.finish(30.0);
    EXPECT_NEAR(terrain.height(50.5, 20.5), ground(50.5), 0.35);  // under the block: ground
    EXPECT_NEAR(terrain.height(10.5, 5.5), ground(10.5), 0.35);
    EXPECT_NEAR(terrain.height(90.5, 35.5), ground(90.5), 0.35);
    EXPECT_EQ(terrain.height(500.0, 500.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace citylod::tiler
