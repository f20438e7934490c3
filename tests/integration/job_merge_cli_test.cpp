// `citylod merge --jobs`: per-tile and bbox jobs of the bundled sample city, each run into its own
// folder, merge into the output of one whole-city run (manifest apart from timing, building files,
// tiles and city outputs byte for byte); jobs that overlap, come from another config or are missing
// are refused with one line and nothing written.

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_cities.h"
#include "cli_runner.h"
#include "output_tree.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::quoted;
using testing::read_json;
using testing::read_text;
using testing::run_command;
using testing::TempDir;

using testing::kSampleCity;

// The config every job and the merge share, as flags.
std::string city_flags(const std::string& lods = "0.3,auto")
{
    return " --input " + quoted(kSampleCity) + " --footprints " +
           quoted(kSampleCity / "footprints.gpkg") + " --lods " + lods + " --threads 2";
}

std::string run_job(const std::filesystem::path& out, const std::string& extra,
                    const TempDir& scratch, const std::string& lods = "0.3,auto")
{
    const auto result = run_command(
        "run" + city_flags(lods) + " --progress none --out " + quoted(out) + extra, scratch);
    return result.exit_code == 0 ? std::string()
                                 : result.err + " (exit " + std::to_string(result.exit_code) + ")";
}

testing::CommandResult merge(const std::filesystem::path& out,
                             const std::vector<std::filesystem::path>& jobs, const TempDir& scratch,
                             const std::string& extra = "")
{
    std::string folders;
    for (const auto& job : jobs)
    {
        folders += " " + quoted(job);
    }
    return run_command(
        "-q merge" + city_flags() + extra + " --out " + quoted(out) + " --jobs" + folders, scratch);
}

// The manifest as written, in its key order, without its "timing" members.
std::string ordered_without_timing(const std::filesystem::path& manifest)
{
    struct Strip
    {
        static void apply(nlohmann::ordered_json& value)
        {
            if (value.is_object())
            {
                value.erase("timing");
            }
            for (auto& child : value)
            {
                if (child.is_structured())
                {
                    apply(child);
                }
            }
        }
    };
    auto document = nlohmann::ordered_json::parse(read_text(manifest));
    Strip::apply(document);
    return document.dump(2);
}

std::vector<std::string> building_ids(const json& manifest)
{
    std::vector<std::string> ids;
    for (const auto& building : manifest["buildings"])
    {
        ids.push_back(building["id"].get<std::string>());
    }
    return ids;
}

std::vector<std::string> tile_names(const json& manifest)
{
    std::vector<std::string> names;
    for (const auto& tile : manifest["inputs"]["tiles"])
    {
        names.push_back(tile["name"].get<std::string>());
    }
    std::sort(names.begin(), names.end());
    return names;
}

std::string tiles_flag(const std::vector<std::string>& names, std::size_t from, std::size_t to)
{
    std::string text;
    for (std::size_t i = from; i < to; ++i)
    {
        text += (text.empty() ? "" : ",") + names[i];
    }
    return " --tiles " + text;
}

// Every building of \p whole is in exactly one of \p jobs, and the merged folder \p merged equals
// the whole run's folder: the manifest apart from timing (key order included) and every other
// output file byte for byte.
void expect_merge_equals_whole_run(const std::filesystem::path& whole,
                                   const std::vector<std::filesystem::path>& jobs,
                                   const std::filesystem::path& merged)
{
    const json manifest = read_json(whole / "manifest.json");
    std::map<std::string, int> listed;
    for (const auto& job : jobs)
    {
        const json part = read_json(job / "manifest.json");
        EXPECT_FALSE(part["buildings"].empty()) << job;
        for (const std::string& id : building_ids(part))
        {
            ++listed[id];
        }
    }
    const std::vector<std::string> ids = building_ids(manifest);
    ASSERT_GT(ids.size(), jobs.size());
    EXPECT_EQ(listed.size(), ids.size());
    for (const std::string& id : ids)
    {
        EXPECT_EQ(listed[id], 1) << id;
    }
    const json result = read_json(merged / "manifest.json");
    const std::vector<std::string> merged_ids = building_ids(result);
    EXPECT_EQ(std::set<std::string>(merged_ids.begin(), merged_ids.end()).size(),
              merged_ids.size());
    EXPECT_EQ(merged_ids, ids);
    EXPECT_EQ(result["tiles"].size(), tile_names(manifest).size());
    EXPECT_EQ(ordered_without_timing(merged / "manifest.json"),
              ordered_without_timing(whole / "manifest.json"));
    const auto expected = testing::output_files(whole);
    ASSERT_GT(expected.size(), ids.size());
    EXPECT_EQ(testing::differing_files(expected, testing::output_files(merged)), "");
}

bool have_sample()
{
    return std::filesystem::exists(kSampleCity / "footprints.gpkg");
}

TEST(JobMergeCli, TileJobsMergeIntoTheWholeCityRun)
{
    if (!have_sample())
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    // City outputs too: the merge writes them through the same function as the whole run.
    const std::string formats = " --formats obj,cityjson,3dtiles";
    ASSERT_EQ(run_job(dir / "whole", formats, dir), "");
    const std::vector<std::string> tiles = tile_names(read_json(dir / "whole/manifest.json"));
    ASSERT_GE(tiles.size(), 3U);
    const std::size_t half = tiles.size() / 2;
    ASSERT_EQ(run_job(dir / "a", formats + tiles_flag(tiles, 0, half), dir), "");
    ASSERT_EQ(run_job(dir / "b", formats + tiles_flag(tiles, half, tiles.size()), dir), "");
    EXPECT_FALSE(read_json(dir / "a/manifest.json").contains("outputs"));

    const auto merged = merge(dir / "merged", {dir / "a", dir / "b"}, dir, formats);
    ASSERT_EQ(merged.exit_code, 0) << merged.err;
    expect_merge_equals_whole_run(dir / "whole", {dir / "a", dir / "b"}, dir / "merged");
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "merged/city.city.json"));
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "merged/tiles/tileset.json"));

    // Merging again into the same folder, whose building files are links to the jobs' already,
    // changes nothing and leaves no temporary file behind.
    const auto again = merge(dir / "merged", {dir / "b", dir / "a"}, dir, formats);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    expect_merge_equals_whole_run(dir / "whole", {dir / "a", dir / "b"}, dir / "merged");
}

TEST(JobMergeCli, BboxJobsMergeIntoTheWholeCityRun)
{
    if (!have_sample())
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    ASSERT_EQ(run_job(dir / "whole", "", dir), "");
    const json manifest = read_json(dir / "whole/manifest.json");
    // Two boxes split at the median building centre in x; the boxes are half-open, so a building
    // whose reference point is on the split goes to the second one only.
    std::vector<double> centres;
    double box[4] = {1e300, 1e300, -1e300, -1e300};
    for (const auto& building : manifest["buildings"])
    {
        const auto b = building["bbox"].get<std::vector<double>>();
        centres.push_back(0.5 * (b[0] + b[3]));
        box[0] = std::min(box[0], b[0]);
        box[1] = std::min(box[1], b[1]);
        box[2] = std::max(box[2], b[3]);
        box[3] = std::max(box[3], b[4]);
    }
    ASSERT_GE(centres.size(), 2U);
    std::sort(centres.begin(), centres.end());
    const double split = centres[centres.size() / 2];
    const auto bbox = [](double minx, double miny, double maxx, double maxy)
    {
        std::ostringstream text;
        text.precision(17);
        text << " --bbox " << minx << "," << miny << "," << maxx << "," << maxy;
        return text.str();
    };
    ASSERT_EQ(run_job(dir / "west", bbox(box[0] - 1, box[1] - 1, split, box[3] + 1), dir), "");
    ASSERT_EQ(run_job(dir / "east", bbox(split, box[1] - 1, box[2] + 1, box[3] + 1), dir), "");
    // A bbox job reassembles no tile: the merge does, from the buildings' files.
    EXPECT_TRUE(read_json(dir / "west/manifest.json")["tiles"].empty());

    const auto merged = merge(dir / "merged", {dir / "west", dir / "east"}, dir);
    ASSERT_EQ(merged.exit_code, 0) << merged.err;
    expect_merge_equals_whole_run(dir / "whole", {dir / "west", dir / "east"}, dir / "merged");
}

TEST(JobMergeCli, OverlappingJobsAreRefusedNamingBothFolders)
{
    if (!have_sample())
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    ASSERT_EQ(run_job(dir / "a", " --tiles Tile_+000_+000,Tile_+001_+000", dir), "");
    ASSERT_EQ(run_job(dir / "b", " --tiles Tile_+001_+000,Tile_+001_+001", dir), "");
    const auto shared = building_ids(read_json(dir / "a/manifest.json"));
    const auto refused = merge(dir / "merged", {dir / "a", dir / "b"}, dir);
    EXPECT_EQ(refused.exit_code, 1) << refused.err;
    EXPECT_EQ(testing::line_count(refused.err), 1U) << refused.err;
    EXPECT_NE(
        refused.err.find("two jobs: " + (dir / "a").string() + " and " + (dir / "b").string()),
        std::string::npos)
        << refused.err;
    // The building named is one of Tile_+001_+000's, listed by both.
    const auto b_ids = building_ids(read_json(dir / "b/manifest.json"));
    bool names_a_shared_building = false;
    for (const std::string& id : shared)
    {
        names_a_shared_building =
            names_a_shared_building || (std::find(b_ids.begin(), b_ids.end(), id) != b_ids.end() &&
                                        refused.err.find("'" + id + "'") != std::string::npos);
    }
    EXPECT_TRUE(names_a_shared_building) << refused.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));
}

TEST(JobMergeCli, JobsOfAnotherConfigOrVersionAreRefused)
{
    if (!have_sample())
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    ASSERT_EQ(run_job(dir / "a", " --tiles Tile_+000_+000,Tile_+000_+001", dir), "");
    ASSERT_EQ(run_job(dir / "b", " --tiles Tile_+001_+000,Tile_+001_+001", dir, "auto"), "");
    const auto other = merge(dir / "merged", {dir / "a", dir / "b"}, dir);
    EXPECT_EQ(other.exit_code, 1) << other.err;
    EXPECT_EQ(testing::line_count(other.err), 1U) << other.err;
    EXPECT_NE(other.err.find((dir / "b/manifest.json").string() +
                             ": not a job of this run: " + "/parameters/lods"),
              std::string::npos)
        << other.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));

    // The same job made by another build of citylod.
    std::filesystem::copy(dir / "a", dir / "old", std::filesystem::copy_options::recursive);
    json manifest = read_json(dir / "old/manifest.json");
    manifest["tool_version"] = "0.0.1 (older)";
    testing::write_text(dir / "old/manifest.json", manifest.dump(2));
    ASSERT_EQ(run_job(dir / "c", " --tiles Tile_+001_+000,Tile_+001_+001", dir), "");
    const auto older = merge(dir / "merged", {dir / "old", dir / "c"}, dir);
    EXPECT_EQ(older.exit_code, 1) << older.err;
    EXPECT_EQ(testing::line_count(older.err), 1U) << older.err;
    EXPECT_NE(
        older.err.find((dir / "old/manifest.json").string() + ": made by citylod 0.0.1 (older)"),
        std::string::npos)
        << older.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));
    // And the two good halves do merge.
    EXPECT_EQ(merge(dir / "merged", {dir / "a", dir / "c"}, dir).exit_code, 0);
}

TEST(JobMergeCli, AMissingJobFolderOrTileIsRefusedAndNothingWritten)
{
    if (!have_sample())
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    ASSERT_EQ(run_job(dir / "a", " --tiles Tile_+000_+000,Tile_+000_+001,Tile_+001_+000", dir), "");
    const auto missing = merge(dir / "merged", {dir / "a", dir / "nope"}, dir);
    EXPECT_EQ(missing.exit_code, 1) << missing.err;
    EXPECT_EQ(testing::line_count(missing.err), 1U) << missing.err;
    EXPECT_NE(missing.err.find((dir / "nope").string() + ": no such job folder"), std::string::npos)
        << missing.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));

    // A folder without a manifest (a job that has not finished).
    std::filesystem::create_directories(dir / "unfinished");
    const auto unfinished = merge(dir / "merged", {dir / "a", dir / "unfinished"}, dir);
    EXPECT_EQ(unfinished.exit_code, 1) << unfinished.err;
    EXPECT_NE(unfinished.err.find((dir / "unfinished/manifest.json").string()), std::string::npos)
        << unfinished.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));

    // Jobs that leave a tile's buildings out: exit 3, the tile named.
    const auto partial = merge(dir / "merged", {dir / "a"}, dir);
    EXPECT_EQ(partial.exit_code, 3) << partial.err;
    EXPECT_EQ(testing::line_count(partial.err), 1U) << partial.err;
    EXPECT_NE(partial.err.find("Tile_+001_+001"), std::string::npos) << partial.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));

    // An output folder inside a job it reads, and a job inside the output folder.
    ASSERT_EQ(run_job(dir / "b", " --tiles Tile_+001_+001", dir), "");
    const auto inside = merge(dir / "a/merged", {dir / "a", dir / "b"}, dir);
    EXPECT_EQ(inside.exit_code, 1) << inside.err;
    EXPECT_EQ(testing::line_count(inside.err), 1U) << inside.err;
    EXPECT_NE(inside.err.find((dir / "a").string() +
                              ": is, holds or lies inside the merge's output folder"),
              std::string::npos)
        << inside.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "a/merged"));
    const auto around = merge(dir.path(), {dir / "a", dir / "b"}, dir);
    EXPECT_EQ(around.exit_code, 1) << around.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "manifest.json"));

    // A building file named outside its job folder: refused before anything is written.
    auto manifest = nlohmann::ordered_json::parse(read_text(dir / "b/manifest.json"));
    manifest["buildings"][0]["input_view"] = "../a/manifest.json";
    {
        std::ofstream out(dir / "b/manifest.json", std::ios::binary | std::ios::trunc);
        out << manifest.dump(2);
    }
    const auto escaping = merge(dir / "merged", {dir / "a", dir / "b"}, dir);
    EXPECT_EQ(escaping.exit_code, 1) << escaping.err;
    EXPECT_EQ(testing::line_count(escaping.err), 1U) << escaping.err;
    EXPECT_NE(escaping.err.find("names a file outside its folder"), std::string::npos)
        << escaping.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "merged"));
}

}  // namespace
}  // namespace citylod
