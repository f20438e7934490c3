// Finding the tiles of a city input and the finest of their LOD levels.

#include "../../../tiler/src/detail/discover.h"

#include <gtest/gtest.h>

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;
using detail::discover_input;

TEST(Discover, SingleFileIsOneTileNamedAfterIt)
{
    testing::ScratchDir dir;
    testing::write_text(dir.path() / "odm_texturing" / "model_geo.obj", testing::kTriangleObj);
    auto found = discover_input(dir.path() / "odm_texturing" / "model_geo.obj");
    ASSERT_TRUE(found) << found.status.detail;
    EXPECT_TRUE(found->single_file);
    ASSERT_EQ(found->tiles.size(), 1U);
    EXPECT_EQ(found->tiles[0].name, "model_geo");
    // Its folder and two parents may hold the sidecars (an ODM project root, a CC export).
    ASSERT_GE(found->sidecar_folders.size(), 2U);
    EXPECT_EQ(found->sidecar_folders[1], fs::absolute(dir.path()).lexically_normal());
}

TEST(Discover, ContextCaptureLayoutWithLevelsUsesTheFinest)
{
    testing::ScratchDir dir;
    const fs::path data = dir.path() / "Data";
    testing::write_text(data / "Tile_+000_+000" / "Tile_+000_+000.obj", testing::kTriangleObj);
    testing::write_text(data / "Tile_+000_+000" / "Tile_+000_+000_L16.obj", testing::kTriangleObj);
    testing::write_text(data / "Tile_+000_+000" / "Tile_+000_+000_L18.obj", testing::kTriangleObj);
    testing::write_text(data / "Tile_+001_+000" / "Tile_+001_+000_L16.obj", testing::kTriangleObj);
    testing::write_text(data / "Tile_+001_+000" / "Tile_+001_+000_L20.obj", testing::kTriangleObj);
    testing::write_text(data / "Tile_+001_+000" / "texture_1.jpg", "not a mesh");
    testing::write_text(dir.path() / "truth" / "b1_clean.obj",
                        testing::kTriangleObj);  // not a tile folder
    auto found = discover_input(dir.path());
    ASSERT_TRUE(found) << found.status.detail;
    ASSERT_EQ(found->tiles.size(), 2U);
    EXPECT_EQ(found->tiles[0].name, "Tile_+000_+000");
    EXPECT_EQ(found->tiles[0].mesh_path.filename(), "Tile_+000_+000.obj");
    EXPECT_EQ(found->tiles[0].levels.size(), 3U);
    EXPECT_EQ(found->tiles[1].mesh_path.filename(), "Tile_+001_+000_L20.obj");
    EXPECT_EQ(found->sidecar_folders.front(), fs::absolute(data).lexically_normal());
}

TEST(Discover, PlainTilesInAFolder)
{
    testing::ScratchDir dir;
    testing::write_text(dir.path() / "north.obj", testing::kTriangleObj);
    testing::write_text(dir.path() / "south.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
                        "y\nproperty float z\nelement face 1\nproperty list uchar int "
                        "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    testing::write_text(dir.path() / "footprints.geojson", "{}");
    auto found = discover_input(dir.path());
    ASSERT_TRUE(found) << found.status.detail;
    ASSERT_EQ(found->tiles.size(), 2U);
    EXPECT_EQ(found->tiles[0].name, "north");
    EXPECT_EQ(found->tiles[1].name, "south");
}

TEST(Discover, BadInputsNameThePath)
{
    testing::ScratchDir dir;
    auto missing = discover_input(dir.path() / "nowhere");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.status.detail.find("nowhere"), std::string::npos);

    auto empty = discover_input(dir.path());
    ASSERT_FALSE(empty);
    EXPECT_NE(empty.status.detail.find("no mesh tiles"), std::string::npos);

    testing::write_text(dir.path() / "notes.txt", "hello");
    auto not_mesh = discover_input(dir.path() / "notes.txt");
    ASSERT_FALSE(not_mesh);
    EXPECT_EQ(not_mesh.status.code, Errc::unknown_format);
    EXPECT_NE(not_mesh.status.detail.find("notes.txt"), std::string::npos);
}

TEST(Discover, LevelSuffix)
{
    std::string name;
    int level = 0;
    EXPECT_TRUE(detail::split_level_suffix("Tile_+000_+001_L21", name, level));
    EXPECT_EQ(name, "Tile_+000_+001");
    EXPECT_EQ(level, 21);
    EXPECT_FALSE(detail::split_level_suffix("Tile_+000_+001", name, level));
    EXPECT_EQ(name, "Tile_+000_+001");
    EXPECT_FALSE(detail::split_level_suffix("Tile_L", name, level));
    EXPECT_FALSE(detail::split_level_suffix("Tile_L2x", name, level));
}

}  // namespace
}  // namespace citylod::tiler
