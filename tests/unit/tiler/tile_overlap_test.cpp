// Overlapping tiles (issue 7): tiles that repeat the surface across their border are reported,
// tiles cut at their borders, or holding whole triangles across them, are not.

#include "../../../tiler/src/detail/tile_overlap.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/tiler/city.h"

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

using testing::TriList;

std::string overlap_warnings(const City& city)
{
    std::string found;
    for (const std::string& warning : city.warnings())
    {
        if (warning.find(" overlap (") != std::string::npos)
        {
            found += warning + "\n";
        }
    }
    return found;
}

// A 40 m x 20 m ground of 0.5 m cells written as two tiles: faces whose centroid is west of
// x = split + overlap / 2 go to the first tile, east of split - overlap / 2 to the second, so the
// tiles repeat a band of width `overlap` (none when 0: each face in exactly one tile, whole).
Result<std::shared_ptr<const City>> open_two_tiles(const testing::ScratchDir& dir, double overlap)
{
    TriList ground;
    testing::add_grid(ground, Vec3d(0, 0, 0), Vec3d(40, 0, 0), Vec3d(0, 20, 0), 80, 40);
    TriList west;
    TriList east;
    const double split = 20.1;
    for (const auto& t : ground)
    {
        const double cx = (t[0][0] + t[1][0] + t[2][0]) / 3.0;
        if (cx < split + overlap / 2)
        {
            west.push_back(t);
        }
        if (cx >= split - overlap / 2)
        {
            east.push_back(t);
        }
    }
    const auto export_dir = dir.path() / "export";
    testing::write_obj(west, export_dir / "Data" / "Tile_+000_+000" / "Tile_+000_+000.obj");
    testing::write_obj(east, export_dir / "Data" / "Tile_+001_+000" / "Tile_+001_+000.obj");
    testing::write_metadata(export_dir, "EPSG:7415", &testing::kDelftOrigin);
    CityInputSpec spec;
    spec.input = export_dir;
    spec.split = SplitStrategy::components;
    return City::open(spec);
}

TEST(TileOverlap, TilesRepeatingTheSurfaceAcrossTheirBorderAreReported)
{
    const testing::ScratchDir dir;
    Result<std::shared_ptr<const City>> city = open_two_tiles(dir, 3.0);
    ASSERT_TRUE(city) << city.status.detail;
    const std::string warnings = overlap_warnings(**city);
    EXPECT_NE(warnings.find("tiles Tile_+000_+000 and Tile_+001_+000 overlap"), std::string::npos)
        << warnings;
    EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << warnings;
    EXPECT_EQ(warnings.find('\n'), warnings.size() - 1) << "one line per pair";
}

TEST(TileOverlap, TilesKeepingWholeTrianglesAcrossTheBorderAreNotReported)
{
    const testing::ScratchDir dir;
    Result<std::shared_ptr<const City>> city = open_two_tiles(dir, 0.0);
    ASSERT_TRUE(city) << city.status.detail;
    EXPECT_EQ(overlap_warnings(**city), "");
}

TEST(TileOverlap, TilesCutAtTheirBordersAreNotReported)
{
    const testing::ScratchDir dir;
    TriList ground;
    testing::add_grid(ground, Vec3d(0, 0, 0), Vec3d(60, 0, 0), Vec3d(0, 40, 0), 60, 40);
    testing::TilingSpec tiling;
    tiling.border_jitter_m = 1e-5;
    ASSERT_EQ(testing::write_tiles(ground, dir.path() / "export", tiling).size(), 6U);
    testing::write_metadata(dir.path() / "export", "EPSG:7415", &testing::kDelftOrigin);
    CityInputSpec spec;
    spec.input = dir.path() / "export";
    spec.split = SplitStrategy::components;
    Result<std::shared_ptr<const City>> city = City::open(spec);
    ASSERT_TRUE(city) << city.status.detail;
    EXPECT_EQ(overlap_warnings(**city), "");
}

TEST(TileOverlap, BoxPairsOverlappingMoreThanTheWidthBothWays)
{
    using detail::Box3;
    const std::vector<Box3> boxes{
        Box3{0, 0, 0, 10, 10, 1},    // 0
        Box3{10, 0, 0, 20, 10, 1},   // 1: touches 0
        Box3{7, 2, 0, 12, 20, 1},    // 2: 3 m into 0, 2 m into 1
        Box3{0, 9.5, 0, 10, 20, 1},  // 3: 0.5 m into 0 (below the width), 5 m x 8 m into 2
        detail::empty_box(),         // 4: an empty tile
    };
    const std::vector<detail::BoxOverlap> found = detail::box_overlaps(boxes, 1.0);
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (const auto& o : found)
    {
        pairs.emplace_back(o.a, o.b);
    }
    const std::vector<std::pair<std::size_t, std::size_t>> expected{{0, 2}, {1, 2}, {2, 3}};
    EXPECT_EQ(pairs, expected);
    ASSERT_EQ(found.size(), 3U);
    EXPECT_EQ(found[0].rect, (detail::Rect2{7, 2, 10, 10}));
}

}  // namespace
}  // namespace citylod::tiler
