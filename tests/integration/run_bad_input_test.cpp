// The bad-input catalogue for `citylod run` (bad_input_test.cpp has the mesh readers and the
// single-mesh commands): bad configs, footprints in another CRS or self-intersecting, output
// folders that cannot be written, a disk filling up during the run.

#include <array>
#include <cerrno>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <sys/mount.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

std::vector<std::string> files_under(const std::filesystem::path& folder)
{
    std::vector<std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        if (!item.is_directory())
        {
            files.push_back(std::filesystem::relative(item.path(), folder).string());
        }
    }
    return files;
}

// A tmpfs mounted on \p folder for the scope, or nothing where mounting is not allowed.
class Mount
{
public:
    Mount(const std::filesystem::path& folder, unsigned long flags, const std::string& options)
        : folder_(folder)
    {
        std::filesystem::create_directories(folder);
        mounted_ = mount("tmpfs", folder.c_str(), "tmpfs", flags, options.c_str()) == 0;
        error_ = mounted_ ? std::string() : std::strerror(errno);
    }
    ~Mount()
    {
        if (mounted_)
        {
            umount(folder_.c_str());
        }
    }
    Mount(const Mount&) = delete;
    Mount& operator=(const Mount&) = delete;
    [[nodiscard]] bool mounted() const { return mounted_; }
    [[nodiscard]] const std::string& error() const { return error_; }

private:
    std::filesystem::path folder_;
    bool mounted_ = false;
    std::string error_;
};

struct BadConfig
{
    const char* name;
    const char* document;
    const char* message;
};

class RunBadConfig : public ::testing::TestWithParam<BadConfig>
{
};

TEST_P(RunBadConfig, UsageExitAndOneLineNamingTheJsonPath)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    testing::write_text(dir / "city.json", GetParam().document);
    const auto result = run_command("run " + quoted(dir / "city.json") + " --progress none", dir);
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find(std::string("city.json: ") + GetParam().message), std::string::npos)
        << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, RunBadConfig,
    ::testing::Values(
        BadConfig{"unknown_key", R"({"input": {"path": "city.obj"}, "treads": 2})",
                  "/treads: unknown key; did you mean 'threads'?"},
        BadConfig{"unknown_nested_key",
                  R"({"input": {"path": "city.obj"}, "output": {"folder": "out", "zzz": 1}})",
                  "/output/zzz: unknown key"},
        BadConfig{"string_for_number", R"({"input": {"path": "city.obj"}, "threads": "two"})",
                  "/threads:"},
        BadConfig{"object_for_array", R"({"input": {"path": "city.obj"}, "lods": {"auto": true}})",
                  "/lods:"},
        BadConfig{"not_json", R"({"input": {"path": "city.obj"},)", ""}),
    [](const ::testing::TestParamInfo<BadConfig>& item) { return std::string(item.param.name); });

TEST(RunUnwritableOutput, FolderUnderARegularFileOrInProc)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    testing::write_text(dir / "file.txt", "x");
    for (const std::filesystem::path& out :
         {dir / "file.txt/out", std::filesystem::path("/proc/citylod-out")})
    {
        const auto result = run_command("-q run --input " + quoted(dir / "city.obj") + " --out " +
                                            quoted(out) + kSmallBuildingRunFlags,
                                        dir);
        EXPECT_EQ(result.exit_code, 1) << result.err;
        EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
        EXPECT_NE(result.err.find(out.string() + ": cannot create the output folder"),
                  std::string::npos)
            << result.err;
    }
    EXPECT_EQ(files_under(dir.path()), (std::vector<std::string>{"city.obj", "file.txt"}));
}

// Root ignores permission bits, not a read-only file system: a tmpfs mounted read-only stands for
// an unwritable output folder for every user.
TEST(RunUnwritableOutput, ReadOnlyFileSystem)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    const Mount readonly(dir / "ro", MS_RDONLY, "size=64k");
    if (!readonly.mounted())
    {
        GTEST_SKIP() << "cannot mount a tmpfs here (" << readonly.error() << ")";
    }
    const auto result = run_command("-q run --input " + quoted(dir / "city.obj") + " --out " +
                                        quoted(dir / "ro") + kSmallBuildingRunFlags,
                                    dir);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find((dir / "ro/journal.jsonl").string() +
                              ": cannot open the journal: Read-only file system"),
              std::string::npos)
        << result.err;
    const auto convert = run_command(
        "-q convert " + quoted(dir / "city.obj") + " " + quoted(dir / "ro/out.ply"), dir);
    EXPECT_EQ(convert.exit_code, 1) << convert.err;
    EXPECT_NE(
        convert.err.find((dir / "ro/out.ply").string() + ": cannot write: Read-only file system"),
        std::string::npos)
        << convert.err;
    EXPECT_TRUE(files_under(dir / "ro").empty());
}

// The disk fills up in the middle of a run: the run fails with the cause, and no temporary or
// half-written file is left (every file there is complete: it parses or is a finished LOD).
TEST(RunFullDisk, DiskFillingDuringARunLeavesNoPartialFile)
{
    TempDir dir;
    testing::write_pyramids(dir / "city.obj");
    const Mount disk(dir / "disk", 0, "size=24k");
    if (!disk.mounted())
    {
        GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.error() << ")";
    }
    const auto result = run_command("run --input " + quoted(dir / "city.obj") + " --out " +
                                        quoted(dir / "disk/out") + kSmallBuildingRunFlags +
                                        " --formats obj,ply,glb",
                                    dir);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_NE(result.err.find(": cannot write: No space left on device"), std::string::npos)
        << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "disk/out/manifest.json"));
    for (const std::string& file : files_under(dir / "disk/out"))
    {
        EXPECT_EQ(file.find(".tmp"), std::string::npos) << file;
    }
}

// Footprints in WGS84 for a projected export are reprojected: the same buildings come out, with
// the same extent. (The cut is not face for face the same: see docs/reliability.md.)
TEST(RunFootprints, FootprintsInAnotherCrsCutTheSameBuildings)
{
    TempDir dir;
    const std::string city = " --tiles 2x1 --tile-size 40 --edge 2 --ground-edge 5 --buildings 3";
    ASSERT_EQ(run_command("gen --city " + quoted(dir / "same") + city, dir).exit_code, 0);
    ASSERT_EQ(run_command(
                  "gen --city " + quoted(dir / "wgs84") + city + " --footprint-crs EPSG:4326", dir)
                  .exit_code,
              0);
    std::map<std::string, std::vector<double>> boxes[2];
    const char* names[2] = {"same", "wgs84"};
    for (int k = 0; k < 2; ++k)
    {
        const auto folder = dir / names[k];
        const auto out = dir / (std::string(names[k]) + "-out");
        const auto result =
            run_command("run --input " + quoted(folder) + " --footprints " +
                            quoted(folder / "footprints.geojson") + " --out " + quoted(out) +
                            " --lods auto --threads 2 --progress none",
                        dir);
        ASSERT_EQ(result.exit_code, 0) << names[k] << ": " << result.err;
        const json manifest = json::parse(testing::read_text(out / "manifest.json"));
        for (const auto& building : manifest["buildings"])
        {
            EXPECT_EQ(building["status"], "ok") << building.dump();
            boxes[k][building["id"].get<std::string>()] =
                building["bbox"].get<std::vector<double>>();
        }
    }
    ASSERT_EQ(boxes[0].size(), 3U);
    ASSERT_EQ(boxes[1].size(), boxes[0].size());
    for (const auto& [id, box] : boxes[0])
    {
        ASSERT_EQ(boxes[1].count(id), 1U) << id;
        ASSERT_EQ(box.size(), 6U);
        for (std::size_t a = 0; a < box.size(); ++a)
        {
            EXPECT_NEAR(boxes[1][id][a], box[a], 0.05) << id << " bbox " << a;
        }
    }
}

// A bow-tie footprint is made valid with a one-line warning naming the file; the run goes on.
TEST(RunFootprints, SelfIntersectingFootprintIsMadeValidWithAWarning)
{
    TempDir dir;
    ASSERT_EQ(run_command("gen --city " + quoted(dir / "city") +
                              " --tiles 2x1 --tile-size 40 --edge 2 --ground-edge 5 --buildings 3",
                          dir)
                  .exit_code,
              0);
    const auto file = dir / "city/footprints.geojson";
    json footprints = json::parse(testing::read_text(file));
    json& geometry = footprints["features"][0]["geometry"];
    json* ring = &geometry["coordinates"][0];
    if (geometry["type"] == "MultiPolygon")
    {
        ring = &(*ring)[0];
    }
    double box[4] = {1e300, 1e300, -1e300, -1e300};
    for (const auto& point : *ring)
    {
        box[0] = std::min(box[0], point[0].get<double>());
        box[1] = std::min(box[1], point[1].get<double>());
        box[2] = std::max(box[2], point[0].get<double>());
        box[3] = std::max(box[3], point[1].get<double>());
    }
    *ring = json::array(
        {{box[0], box[1]}, {box[2], box[3]}, {box[2], box[1]}, {box[0], box[3]}, {box[0], box[1]}});
    testing::write_text(file, footprints.dump());
    const auto result = run_command("run --input " + quoted(dir / "city") + " --footprints " +
                                        quoted(file) + " --out " + quoted(dir / "out") +
                                        " --lods auto --threads 2 --progress none",
                                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_NE(result.err.find(file.string() + ": "), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("self-intersecting or badly nested rings) made valid"),
              std::string::npos)
        << result.err;
    const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    EXPECT_EQ(manifest["buildings"].size(), 3U);
}

}  // namespace
}  // namespace citylod
