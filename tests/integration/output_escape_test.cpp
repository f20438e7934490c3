// Nothing in the input or in the output folder can make `citylod run` write outside the output
// folder: building ids with "..", "/" or absolute paths become safe names, and a symbolic link
// inside the output folder (placed before the run or between a crash and its resume) is refused.

#include <array>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "cli_cities.h"
#include "cli_runner.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::kSmallBuildingRunFlags;
using testing::quoted;
using testing::run_command;
using testing::TempDir;

std::size_t file_count(const std::filesystem::path& folder)
{
    std::size_t count = 0;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        count += item.is_regular_file() ? 1U : 0U;
    }
    return count;
}

TEST(OutputEscape, SymlinkedSubfolderInTheOutputIsRefusedBeforeAnyWrite)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    std::filesystem::create_directories(dir / "elsewhere");
    std::filesystem::create_directories(dir / "out");
    std::filesystem::create_directory_symlink(dir / "elsewhere", dir / "out/buildings");
    const auto result = run_command("-q run --input " + quoted(dir / "city.obj") + " --out " +
                                        quoted(dir / "out") + kSmallBuildingRunFlags,
                                    dir);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find((dir / "out/buildings").string() + ": a symbolic link (to " +
                              (dir / "elsewhere").string() + ") inside the output folder"),
              std::string::npos)
        << result.err;
    EXPECT_EQ(file_count(dir / "elsewhere"), 0U);
    EXPECT_FALSE(std::filesystem::exists(dir / "out/manifest.json"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out/journal.jsonl"));
}

// A link can appear in a finished or crashed output folder; the resume must not write through it
// nor delete what it points to.
TEST(OutputEscape, SymlinkPlacedBeforeAResumeIsRefused)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    const std::string command = "run --input " + quoted(dir / "city.obj") + " --out " +
                                quoted(dir / "out") + kSmallBuildingRunFlags;
    ASSERT_EQ(run_command(command, dir).exit_code, 0);
    const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    ASSERT_EQ(manifest["buildings"].size(), 2U);
    const std::filesystem::path lod =
        manifest["buildings"][0]["lods"][0]["file"].get<std::string>();

    // A building folder replaced by a link to a folder holding precious files of the same names.
    std::filesystem::create_directories(dir / "elsewhere");
    const auto folder = dir / "out" / lod.parent_path();
    for (const auto& item : std::filesystem::directory_iterator(folder))
    {
        testing::write_text(dir / "elsewhere" / item.path().filename(), "precious");
    }
    std::filesystem::remove_all(folder);
    std::filesystem::create_directory_symlink(dir / "elsewhere", folder);
    std::filesystem::remove(dir / "out/manifest.json");
    const auto linked_folder = run_command(command, dir);
    EXPECT_EQ(linked_folder.exit_code, 1) << linked_folder.err;
    EXPECT_NE(linked_folder.err.find(folder.string() + ": a symbolic link"), std::string::npos)
        << linked_folder.err;
    for (const auto& item : std::filesystem::directory_iterator(dir / "elsewhere"))
    {
        EXPECT_EQ(testing::read_text(item.path()), "precious") << item.path();
    }

    // A link in place of one file (the manifest, written last).
    std::filesystem::remove(folder);
    testing::write_text(dir / "target.json", "precious");
    std::filesystem::create_symlink(dir / "target.json", dir / "out/manifest.json");
    const auto linked_file = run_command(command, dir);
    EXPECT_EQ(linked_file.exit_code, 1) << linked_file.err;
    EXPECT_NE(linked_file.err.find((dir / "out/manifest.json").string() + ": a symbolic link"),
              std::string::npos)
        << linked_file.err;
    EXPECT_EQ(testing::read_text(dir / "target.json"), "precious");

    // Once the links are gone the same folder resumes normally.
    std::filesystem::remove(dir / "out/manifest.json");
    const auto cleaned = run_command(command, dir);
    EXPECT_EQ(cleaned.exit_code, 0) << cleaned.err;
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" / lod));
}

// A journal is read back from disk: an entry naming files outside the output folder (edited,
// corrupted or planted) is not trusted, and its building is built again.
TEST(OutputEscape, JournalEntryNamingOutsideFilesIsNotReused)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    const std::string command = "run --input " + quoted(dir / "city.obj") + " --out " +
                                quoted(dir / "out") + kSmallBuildingRunFlags;
    ASSERT_EQ(run_command(command, dir).exit_code, 0);
    std::vector<json> records;
    {
        std::ifstream in(dir / "out/journal.jsonl");
        for (std::string line; std::getline(in, line);)
        {
            records.push_back(json::parse(line));
        }
    }
    ASSERT_EQ(records.size(), 2U);
    // Real files outside, so only the path itself can make the entry unusable.
    json& lod = records[0]["entry"]["lods"][0];
    const std::string inside = lod["files"][0].get<std::string>();
    std::filesystem::copy_file(dir / "out" / inside, dir / "outside.ply");
    const std::vector<std::string> outside = {(dir / "outside.ply").string(), "../outside.ply",
                                              "buildings/../../outside.ply"};
    for (const std::string& planted : outside)
    {
        lod["files"][0] = planted;
        lod["file"] = planted;
        std::string text;
        for (const json& record : records)
        {
            text += record.dump() + "\n";
        }
        testing::write_text(dir / "out/journal.jsonl", text);
        const auto resumed = run_command(command, dir);
        ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
        EXPECT_NE(resumed.err.find("resuming: 1 of 2"), std::string::npos)
            << planted << ": " << resumed.err;
        const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
        EXPECT_EQ(manifest.dump().find("outside.ply"), std::string::npos) << planted;
    }
}

// Building ids come from the footprints' attribute: hostile ones must give names inside
// buildings/, distinct per id, and no file anywhere else.
TEST(OutputEscape, HostileBuildingIdsGiveSafeNamesInsideTheOutput)
{
    const std::filesystem::path& sample = testing::kSampleCity;
    if (!std::filesystem::exists(sample / "footprints.geojson"))
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    std::filesystem::copy(sample, dir / "city", std::filesystem::copy_options::recursive);
    std::filesystem::remove(dir / "city/footprints.gpkg");
    json footprints = json::parse(testing::read_text(dir / "city/footprints.geojson"));
    const std::string absolute = (dir / "absolute").string();
    const std::vector<std::string> hostile = {"../../escape", absolute + "/x",
                                              "..",           ".hidden",
                                              "a/../../b",    "buildings/../../manifest.json"};
    ASSERT_GE(footprints["features"].size(), hostile.size());
    for (std::size_t i = 0; i < hostile.size(); ++i)
    {
        footprints["features"][i]["properties"]["id"] = hostile[i];
    }
    testing::write_text(dir / "city/footprints.geojson", footprints.dump());
    const auto result =
        run_command("run --input " + quoted(dir / "city") + " --footprints " +
                        quoted(dir / "city/footprints.geojson") + " --id-field id --out " +
                        quoted(dir / "work/out") + " --lods auto --threads 2 --progress none",
                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;

    // Nothing but the output folder appeared next to it or above it.
    std::set<std::string> top;
    for (const auto& item : std::filesystem::directory_iterator(dir.path()))
    {
        top.insert(item.path().filename().string());
    }
    EXPECT_EQ(top, (std::set<std::string>{"city", "work"}));
    EXPECT_EQ(file_count(dir / "work"), file_count(dir / "work/out"));
    EXPECT_FALSE(std::filesystem::exists(dir / "absolute"));

    const json manifest = json::parse(testing::read_text(dir / "work/out/manifest.json"));
    std::set<std::string> ids;
    std::set<std::string> folders;
    for (const auto& building : manifest["buildings"])
    {
        ids.insert(building["id"].get<std::string>());
        ASSERT_EQ(building["status"], "ok") << building.dump();
        for (const auto& lod : building["lods"])
        {
            const std::filesystem::path file = lod["file"].get<std::string>();
            EXPECT_TRUE(file.is_relative()) << file;
            EXPECT_EQ(file.lexically_normal().string(), file.string()) << file;
            EXPECT_EQ(file.begin()->string(), "buildings") << file;
            EXPECT_EQ(std::distance(file.begin(), file.end()), 3) << file;
            EXPECT_TRUE(std::filesystem::is_regular_file(dir / "work/out" / file)) << file;
            folders.insert(file.parent_path().string());
        }
    }
    for (const std::string& id : hostile)
    {
        EXPECT_EQ(ids.count(id), 1U) << id;
    }
    EXPECT_EQ(folders.size(), manifest["buildings"].size());
}

}  // namespace
}  // namespace citylod
