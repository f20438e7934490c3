// `citylod run` and `citylod config` end to end: a small city in one mesh file, cut into
// buildings by connected components.

#include <csignal>
#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_cities.h"
#include "cli_runner.h"
#include "json_schema.h"
#include "output_tree.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::kQuickRunFlags;
using testing::quoted;
using testing::read_json;
using testing::run_command;
using testing::TempDir;

// Houses 40 m apart in one OBJ, one building per connected component (three unless asked).
void write_run_city(const std::filesystem::path& path, int houses = 3)
{
    testing::write_mixed_houses(path, houses, /*first_seed=*/3);
}

std::map<std::string, std::string> mesh_files(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const auto extension = item.path().extension();
        if (item.is_regular_file() && (extension == ".obj" || extension == ".ply"))
        {
            files[std::filesystem::relative(item.path(), folder).string()] =
                testing::read_text(item.path());
        }
    }
    return files;
}

TEST(RunCli, FromFlagsAloneWritesEveryBuildingAndTheManifest)
{
    TempDir dir;
    write_run_city(dir / "city.obj");
    const auto result = run_command("run --input " + quoted(dir / "city.obj") + " --out " +
                                        quoted(dir / "out") + " --threads 2" + kQuickRunFlags,
                                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_NE(result.err.find("manifest"), std::string::npos) << result.err;
    const json manifest = read_json(dir / "out/manifest.json");
    ASSERT_EQ(manifest["buildings"].size(), 3U) << manifest.dump(1);
    for (const auto& building : manifest["buildings"])
    {
        EXPECT_EQ(building["status"], "ok") << building.dump();
        ASSERT_EQ(building["lods"].size(), 2U);
        for (const auto& lod : building["lods"])
        {
            EXPECT_TRUE(std::filesystem::exists(dir / "out" / lod["file"].get<std::string>()));
        }
    }
    EXPECT_EQ(manifest["tiles"].size(), 1U);
    // No absolute path anywhere in the manifest.
    EXPECT_EQ(manifest.dump().find(dir.path().string()), std::string::npos);
}

TEST(RunCli, ConfigFileAndFlagsGiveTheSameRunForAnyThreadCount)
{
    TempDir dir;
    write_run_city(dir / "city.obj");
    ASSERT_EQ(run_command("run --input " + quoted(dir / "city.obj") + " --out " +
                              quoted(dir / "flags") + " --threads 2" + kQuickRunFlags,
                          dir)
                  .exit_code,
              0);
    testing::write_text(dir / "city.json", R"({
        "//": "the same run as a file",
        "input": {"path": "city.obj"},
        "georeference": {"allow_local": true},
        "lods": [{"ratio": 0.3}, {"auto": true}],
        "output": {"folder": "from-file"},
        "threads": 2
    })");
    const auto result =
        run_command("run " + quoted(dir / "city.json") + " --threads 1 --progress none", dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_EQ(mesh_files(dir / "flags"), mesh_files(dir / "from-file"));
    EXPECT_EQ(testing::without_timing(read_json(dir / "flags/manifest.json")).dump(),
              testing::without_timing(read_json(dir / "from-file/manifest.json")).dump());
}

TEST(RunCli, BadConfigIsOneLineNamingTheJsonPath)
{
    TempDir dir;
    testing::write_text(dir / "city.json",
                        R"({"input": {"path": "x.obj"}, "lods": [{"ratio": 2}]})");
    const auto result = run_command("run " + quoted(dir / "city.json"), dir);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find("city.json: /lods/0/ratio: must be in (0,1]"), std::string::npos)
        << result.err;
    const auto flag =
        run_command("run " + quoted(dir / "city.json") + " --lods auto --threads 0", dir);
    EXPECT_EQ(flag.exit_code, 2);
    EXPECT_NE(flag.err.find("--threads: /threads: must be >= 1"), std::string::npos) << flag.err;
    const auto no_input = run_command("run --out " + quoted(dir / "o"), dir);
    EXPECT_EQ(no_input.exit_code, 2);
    EXPECT_NE(no_input.err.find("--input"), std::string::npos) << no_input.err;
}

TEST(RunCli, FailedBuildingsExitNonZeroWithTheirInputsKept)
{
    TempDir dir;
    write_run_city(dir / "city.obj", 2);
    const auto result = run_command("run --input " + quoted(dir / "city.obj") + " --out " +
                                        quoted(dir / "out") + " --time-limit 1e-9" + kQuickRunFlags,
                                    dir);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_NE(result.err.find("2 of 2 buildings failed"), std::string::npos) << result.err;
    const json manifest = read_json(dir / "out/manifest.json");
    ASSERT_EQ(manifest["buildings"].size(), 2U);
    for (const auto& building : manifest["buildings"])
    {
        EXPECT_EQ(building["status"], "failed");
        ASSERT_TRUE(building["failed_input"].is_string());
        EXPECT_TRUE(
            std::filesystem::exists(dir / "out" / building["failed_input"].get<std::string>()));
    }
}

TEST(RunCli, PrintDefaultsIsACompleteConfigThatParses)
{
    TempDir dir;
    const auto printed = run_command("config --print-defaults", dir);
    ASSERT_EQ(printed.exit_code, 0) << printed.err;
    const json defaults = json::parse(printed.out);
    EXPECT_TRUE(defaults.contains("//simplify"));
    testing::write_text(dir / "defaults.json", printed.out);
    EXPECT_EQ(defaults["tile_cache_mb"], 64.0);
    const auto checked = run_command(
        "config " + quoted(dir / "defaults.json") + " --threads 3 --tile-cache 16", dir);
    ASSERT_EQ(checked.exit_code, 0) << checked.err;
    const json effective = json::parse(checked.out);
    EXPECT_EQ(effective["threads"], 3);
    EXPECT_EQ(effective["tile_cache_mb"], 16.0);
    EXPECT_EQ(effective["simplify"]["filter"]["iterations"], 15);
}

// The bundled sample city: a georeferenced tiled export cut by its footprints.
TEST(RunCli, SampleCityByFootprintsIsGeoreferencedAndMatchesTheSchema)
{
    const std::filesystem::path& city = testing::kSampleCity;
    if (!std::filesystem::exists(city / "footprints.gpkg"))
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    const auto result = run_command("run --input " + quoted(city) + " --footprints " +
                                        quoted(city / "footprints.gpkg") + " --out " +
                                        quoted(dir / "out") + " --threads 2 --progress none",
                                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const json manifest = read_json(dir / "out/manifest.json");
    EXPECT_GT(manifest["crs"]["epsg"].get<int>(), 0);
    EXPECT_FALSE(manifest["crs"]["wkt"].get<std::string>().empty());
    ASSERT_GT(manifest["buildings"].size(), 1U);
    std::set<std::string> tiles;
    for (const auto& tile : manifest["inputs"]["tiles"])
    {
        tiles.insert(tile["name"].get<std::string>());
    }
    for (const auto& building : manifest["buildings"])
    {
        EXPECT_EQ(building["status"], "ok") << building.dump();
        EXPECT_EQ(tiles.count(building["owner_tile"].get<std::string>()), 1U);
        const auto box = building["bbox_wgs84"].get<std::vector<double>>();
        ASSERT_EQ(box.size(), 6U);
        EXPECT_LT(box[0], box[3]);
        EXPECT_LT(box[1], box[4]);
        EXPECT_TRUE(box[0] > -180.0 && box[3] < 180.0 && box[1] > -90.0 && box[4] < 90.0);
    }
    EXPECT_EQ(manifest["tiles"].size(), tiles.size());
    const auto check = testing::validate_with_json_schema(
        testing::kSourceDir / "docs/manifest.schema.json", {dir / "out/manifest.json"});
    if (check.available)
    {
        EXPECT_TRUE(check.valid) << check.output;
    }
}

// A run killed with SIGKILL part-way resumes from its journal into the same final outputs.
TEST(RunCli, KilledRunResumesToIdenticalOutputs)
{
    TempDir dir;
    write_run_city(dir / "city.obj", 6);
    const std::string common =
        " --threads 1" + std::string(kQuickRunFlags) + " --input " + quoted(dir / "city.obj");
    ASSERT_EQ(run_command("run --out " + quoted(dir / "clean") + common, dir).exit_code, 0);

    const auto out = dir / "killed";
    const std::string command = std::string(CITYLOD_EXE) + " run --out " + quoted(out) + common +
                                " >/dev/null 2>&1 & echo $! >" + quoted(dir / "pid");
    ASSERT_EQ(std::system(command.c_str()), 0);
    const pid_t pid = std::stoi(testing::read_text(dir / "pid"));
    // Kill as soon as the first building is journaled (or when the run is over).
    for (int i = 0; i < 600; ++i)
    {
        if (!testing::read_text(out / "journal.jsonl").empty() || kill(pid, 0) != 0)
        {
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid, SIGKILL);
    for (int i = 0; i < 100 && kill(pid, 0) == 0; ++i)
    {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // Killed part-way: the manifest, written last, is not there yet.
    EXPECT_FALSE(std::filesystem::exists(out / "manifest.json"));
    const auto resumed = run_command("run --out " + quoted(out) + common, dir);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(mesh_files(dir / "clean"), mesh_files(out));
    EXPECT_EQ(testing::without_timing(read_json(dir / "clean/manifest.json")).dump(),
              testing::without_timing(read_json(out / "manifest.json")).dump());
}

}  // namespace
}  // namespace citylod
