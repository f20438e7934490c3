// citylod gen end to end: outputs, determinism, planes file shape, one-line errors.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "cli_cities.h"
#include "cli_runner.h"

namespace citylod
{
namespace
{

using testing::quoted;
using testing::read_text;
using testing::run_command;
using testing::TempDir;

TEST(GenCli, ShapeWritesNoisyTruthAndPlanesLikeSegment)
{
    TempDir dir;
    const auto result =
        run_command("gen hip " + quoted(dir / "hip") + " --edge 0.6 --noise 0.2", dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    auto noisy = read_mesh(dir / "hip_noisy.obj");
    auto truth = read_mesh(dir / "hip_truth.obj");
    ASSERT_TRUE(noisy.ok() && truth.ok());
    EXPECT_EQ(noisy->mesh.n_vertices(), truth->mesh.n_vertices());
    const auto planes = nlohmann::json::parse(read_text(dir / "hip_planes.json"));
    ASSERT_EQ(planes.at("planes").size(), 9U);  // floor, four walls, four roof faces
    EXPECT_EQ(planes.at("ungrouped_faces").get<int>(), 0);
    EXPECT_EQ(planes.at("shape").get<std::string>(), "hip");
    std::size_t faces = 0;
    for (const auto& plane : planes.at("planes"))
    {
        EXPECT_EQ(plane.at("normal").size(), 3U);
        EXPECT_TRUE(plane.at("d").is_number());
        EXPECT_GT(plane.at("area").get<double>(), 0.0);
        faces += plane.at("faces").get<std::size_t>();
    }
    EXPECT_EQ(faces, truth->mesh.n_faces());
}

TEST(GenCli, SameSeedSameBytes)
{
    TempDir dir;
    for (const char* name : {"a", "b"})
    {
        ASSERT_EQ(run_command("gen dormers " + quoted(dir / name) + " --seed 5", dir).exit_code, 0);
    }
    for (const char* suffix : {"_noisy.obj", "_truth.obj", "_planes.json"})
    {
        EXPECT_EQ(read_text(dir / (std::string("a") + suffix)),
                  read_text(dir / (std::string("b") + suffix)))
            << suffix;
    }
    ASSERT_EQ(run_command("gen dormers " + quoted(dir / "c") + " --seed 6", dir).exit_code, 0);
    EXPECT_NE(read_text(dir / "a_noisy.obj"), read_text(dir / "c_noisy.obj"));
}

TEST(GenCli, PaperTorusHas2686Vertices)
{
    TempDir dir;
    const auto result =
        run_command("gen paper_torus " + quoted(dir / "torus") + " --format ply", dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    auto noisy = read_mesh(dir / "torus_noisy.ply");
    ASSERT_TRUE(noisy.ok());
    EXPECT_EQ(noisy->mesh.n_vertices(), 2686U);
}

TEST(GenCli, CityJsonBuildingAndTiledCity)
{
    TempDir dir;
    const auto bag =
        std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / "b_lod_models/3dbag/multi_lod.json";
    if (std::filesystem::exists(bag))
    {
        const auto one = run_command("gen --from-cityjson " + quoted(bag) + " --building 2128302 " +
                                         quoted(dir / "bag") + " --edge 0.8",
                                     dir);
        ASSERT_EQ(one.exit_code, 0) << one.err;
        auto mesh = read_mesh(dir / "bag_noisy.obj");
        ASSERT_TRUE(mesh.ok());
        // World coordinates: RD New, 's-Hertogenbosch.
        const Vec3d centre = bounding_box(mesh->mesh).centre() + mesh_origin(mesh->mesh);
        EXPECT_NEAR(centre[0], 153736.0, 10.0);
        EXPECT_NEAR(centre[1], 414276.0, 10.0);
        const auto planes = nlohmann::json::parse(read_text(dir / "bag_planes.json"));
        EXPECT_EQ(planes.at("source").get<std::string>(), "cityjson");
        EXPECT_GT(planes.at("planes").size(), 5U);
    }
    const auto city = run_command("gen --city " + quoted(dir / "city") +
                                      " --tiles 2x2 --tile-size 40 --edge 2 --ground-edge 5 "
                                      "--buildings 6 --footprint-crs EPSG:4326 --coarse-lod",
                                  dir);
    ASSERT_EQ(city.exit_code, 0) << city.err;
    for (const char* file :
         {"metadata.xml", "footprints.geojson", "footprints.gpkg", "truth.json",
          "Tile_+000_+000/Tile_+000_+000.obj", "Tile_+001_+001/Tile_+001_+001_L16.obj"})
    {
        EXPECT_TRUE(std::filesystem::exists(dir / "city" / file)) << file;
    }
    const auto truth = nlohmann::json::parse(read_text(dir / "city/truth.json"));
    EXPECT_EQ(truth.at("buildings").size(), 6U);
    EXPECT_EQ(truth.at("footprint_crs").get<std::string>(), "EPSG:4326");
}

TEST(GenCli, BadArgumentsGiveOneLineAndNoOutput)
{
    TempDir dir;
    const auto shape = run_command("gen pyramid " + quoted(dir / "p"), dir);
    EXPECT_EQ(shape.exit_code, 2);
    EXPECT_NE(shape.err.find("pyramid"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir / "p_noisy.obj"));
    const auto tiles = run_command("gen --city " + quoted(dir / "c") + " --tiles 3by2", dir);
    EXPECT_EQ(tiles.exit_code, 2);
    EXPECT_NE(tiles.err.find("--tiles"), std::string::npos);
    const auto missing = run_command(
        "gen --from-cityjson " + quoted(dir / "none.json") + " " + quoted(dir / "x"), dir);
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("none.json"), std::string::npos);
    EXPECT_EQ(testing::line_count(missing.err), 1U);
    EXPECT_FALSE(std::filesystem::exists(dir / "x_noisy.obj"));
}

}  // namespace
}  // namespace citylod
