// `citylod split`: a tiled export in, every building's mesh and the tile remainders out, with an
// index; bad inputs give one line naming the file and no output.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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
using testing::run_command;
using testing::TempDir;

// A coarse generated tiled export of the given COLUMNSxROWS tiles in dir/city; empty on failure.
std::filesystem::path small_city(const TempDir& dir, const std::string& tiles)
{
    const auto city = dir.path() / "city";
    const auto gen = run_command(
        "gen --city " + quoted(city) + " --tiles " + tiles + " --tile-size 30 --edge 2", dir);
    return gen.exit_code == 0 ? city : std::filesystem::path();
}

TEST(CliSplit, WritesEveryBuildingOfATiledExport)
{
    TempDir dir;
    const auto city = dir.path() / "city";
    const auto gen = run_command(
        "gen --city " + quoted(city) + " --tiles 2x2 --tile-size 30 --edge 1.5 --lot-size 20", dir);
    ASSERT_EQ(gen.exit_code, 0) << gen.err;
    for (const char* split : {"footprints", "components"})
    {
        const auto out = dir.path() / (std::string("out_") + split);
        const std::string footprints =
            std::string(split) == "footprints"
                ? " --footprints " + quoted(city / "footprints.geojson") + " --id-field id"
                : " --set /split/split_ground=true";
        const auto result = run_command(
            "split --input " + quoted(city) + " --out " + quoted(out) + footprints, dir);
        ASSERT_EQ(result.exit_code, 0) << result.err;
        std::ifstream in(out / "split.json");
        const nlohmann::json index = nlohmann::json::parse(in);
        EXPECT_EQ(index["epsg"], 7415);
        std::ifstream truth_in(city / "truth.json");
        const nlohmann::json truth = nlohmann::json::parse(truth_in);
        ASSERT_EQ(index["buildings"].size(), truth["buildings"].size()) << split;
        for (const auto& building : index["buildings"])
        {
            ASSERT_EQ(building["status"], "ok");
            auto mesh = read_mesh(out / building["file"].get<std::string>());
            ASSERT_TRUE(mesh) << mesh.status.detail;
            EXPECT_EQ(mesh->mesh.n_faces(), building["faces"].get<std::size_t>());
        }
        EXPECT_FALSE(index["tiles"].empty());
    }
}

TEST(CliSplit, MissingGeoreferenceIsOneLineNamingTheInputAndWritesNothing)
{
    TempDir dir;
    const auto tile = dir.path() / "city" / "Tile_+000_+000";
    std::filesystem::create_directories(tile);
    std::ofstream(tile / "Tile_+000_+000.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const auto out = dir.path() / "out";
    const auto result =
        run_command("split --input " + quoted(dir.path() / "city") + " --out " + quoted(out), dir);
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find("no georeference"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("city"), std::string::npos) << result.err;
    EXPECT_FALSE(std::filesystem::exists(out));

    const auto local = run_command(
        "split --allow-local --input " + quoted(dir.path() / "city") + " --out " + quoted(out),
        dir);
    EXPECT_EQ(local.exit_code, 0) << local.err;
    EXPECT_TRUE(std::filesystem::exists(out / "split.json"));
}

TEST(CliSplit, MissingFootprintFileNamesIt)
{
    TempDir dir;
    const auto city = small_city(dir, "1x1");
    ASSERT_FALSE(city.empty());
    const auto result =
        run_command("split --input " + quoted(city) + " --out " + quoted(dir.path() / "out") +
                        " --footprints " + quoted(dir.path() / "nothere.gpkg"),
                    dir);
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_NE(result.err.find("nothere.gpkg"), std::string::npos) << result.err;
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
}

TEST(CliSplit, AFailedSplitLeavesNoFilesAndNoEmptyFoldersBehind)
{
    TempDir dir;
    const auto city = small_city(dir, "1x2");
    ASSERT_FALSE(city.empty());
    const auto out = dir.path() / "out";
    // The index cannot be put in place, so nothing of the split may be.
    std::filesystem::create_directories(out / "split.json");
    const auto result = run_command("-q split --input " + quoted(city) + " --out " + quoted(out) +
                                        " --footprints " + quoted(city / "footprints.geojson"),
                                    dir);
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find("split.json"), std::string::npos) << result.err;
    std::vector<std::string> left;
    for (const auto& entry : std::filesystem::directory_iterator(out))
    {
        left.push_back(entry.path().filename().string());
    }
    EXPECT_EQ(left, std::vector<std::string>{"split.json"}) << "no buildings/ or remainders/";
    EXPECT_TRUE(std::filesystem::is_empty(out / "split.json"));
}

}  // namespace
}  // namespace citylod
