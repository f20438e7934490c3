// The city outputs of a run are made from the manifest and the output folder alone: what the
// merge of a cluster run relies on (write_city_outputs called on the merged manifest).

#include "citylod/scheduler/city_outputs.h"

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/scheduler/manifest.h"
#include "citylod/scheduler/run.h"

#include "cli_runner.h"
#include "test_city.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::TempDir;
using testing::TestBuilding;
using testing::TestCity;

config::RunConfig city_config(const std::filesystem::path& out)
{
    config::RunConfig config;
    config.input.path = "unused";  // the City is given directly
    config.output.folder = out;
    config.threads = 2;
    config.lods = {{LodTarget::Kind::ratio, 0.3}, {LodTarget::Kind::automatic, 0.0}};
    config.simplify.filter.iterations = 3;
    config.output.formats = {config::OutputFormat::ply, config::OutputFormat::cityjson,
                             config::OutputFormat::cityjsonseq, config::OutputFormat::tiles3d};
    return config;
}

RunContext quiet()
{
    RunContext context;
    context.tool_version = "test";
    context.progress = ProgressMode::none;
    return context;
}

std::vector<TestBuilding> three_buildings()
{
    return {{"b2", "T0", synth::Shape::hip},
            {"b1", "T0", synth::Shape::gable},
            {"b3", "T1", synth::Shape::l_shape}};
}

TEST(CityOutputs, WrittenAgainFromTheManifestAloneGiveTheSameBytes)
{
    TempDir dir;
    const TestCity city(dir.path(), three_buildings());
    const config::RunConfig config = city_config(dir / "out");
    auto summary = run_city(config, city, quiet());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    const std::string manifest = testing::read_text(dir / "out/manifest.json");
    const json document = json::parse(manifest);
    const json& outputs = document["outputs"];
    ASSERT_EQ(outputs["cityjson"], "city.city.json");
    ASSERT_EQ(outputs["cityjsonseq"], "city.city.jsonl");
    ASSERT_EQ(outputs["tileset"], "tiles/tileset.json");
    std::vector<std::string> files{"city.city.json", "city.city.jsonl", "report.html"};
    for (const auto& file : outputs["tiles"])
    {
        files.push_back(file.get<std::string>());
    }
    for (const auto& file : outputs["report_files"])
    {
        if (file != "report_files/timing.js")
        {
            files.push_back(file.get<std::string>());
        }
    }
    std::map<std::string, std::string> before;
    for (const std::string& file : files)
    {
        before[file] = testing::read_text(dir / "out" / file);
        ASSERT_FALSE(before[file].empty()) << file;
        std::filesystem::remove(dir / "out" / file);
    }

    auto again = write_city_outputs(manifest, dir / "out", config);
    ASSERT_TRUE(again.ok()) << again.status.detail;
    EXPECT_EQ(*without_timing(*again), *without_timing(manifest));
    for (const std::string& file : files)
    {
        EXPECT_EQ(testing::read_text(dir / "out" / file), before[file]) << file;
    }
    const json city_json = json::parse(before["city.city.json"]);
    std::set<std::string> ids;
    for (const auto& [id, object] : city_json["CityObjects"].items())
    {
        ids.insert(id);
    }
    EXPECT_EQ(ids, (std::set<std::string>{"b1", "b2", "b3"}));
}

// A journal of an older build has ok entries without a surfaces file: those buildings are built
// again rather than resumed into a run whose city outputs cannot be made.
TEST(CityOutputs, JournalEntriesWithoutSurfacesAreRebuilt)
{
    TempDir dir;
    const TestCity city(dir.path(), three_buildings());
    const config::RunConfig config = city_config(dir / "out");
    ASSERT_TRUE(run_city(config, city, quiet()).ok());
    std::istringstream lines(testing::read_text(dir / "out/journal.jsonl"));
    std::string old_journal;
    for (std::string line; std::getline(lines, line);)
    {
        json record = json::parse(line);
        std::filesystem::remove(dir / "out" / record["entry"]["surfaces"].get<std::string>());
        record["entry"].erase("surfaces");
        old_journal += record.dump() + "\n";
    }
    testing::write_text(dir / "out/journal.jsonl", old_journal);
    auto summary = run_city(config, city, quiet());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->resumed, 0U);
    EXPECT_EQ(summary->ok, 3U);
    const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    for (const auto& building : manifest["buildings"])
    {
        EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" /
                                                     building["surfaces"].get<std::string>()));
    }
}

TEST(CityOutputs, PartialJobsLeaveThemToTheMerge)
{
    TempDir dir;
    const TestCity city(dir.path(), three_buildings());
    const config::RunConfig config = city_config(dir / "out");
    RunContext context = quiet();
    context.only = [](std::size_t index) { return index != 1; };
    auto summary = run_city(config, city, context);
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    EXPECT_FALSE(manifest.contains("outputs"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out/city.city.json"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out/report.html"));
}

TEST(CityOutputs, BadManifestOrMissingSurfacesIsANamedErrorWithNoOutput)
{
    TempDir dir;
    const config::RunConfig config = city_config(dir / "out");
    auto bad = write_city_outputs("{\"buildings\": 3}", dir / "out", config);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.status.code, Errc::parse_error);
    EXPECT_NE(bad.status.detail.find("/buildings"), std::string::npos) << bad.status.detail;

    const TestCity city(dir.path(), three_buildings());
    ASSERT_TRUE(run_city(config, city, quiet()).ok());
    json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    const std::string surfaces = manifest["buildings"][0]["surfaces"].get<std::string>();
    std::filesystem::remove(dir / "out" / surfaces);
    std::filesystem::remove(dir / "out/city.city.json");
    auto missing = write_city_outputs(manifest.dump(), dir / "out", config);
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.status.code, Errc::io_error);
    EXPECT_NE(missing.status.detail.find(surfaces), std::string::npos) << missing.status.detail;
    EXPECT_FALSE(std::filesystem::exists(dir / "out/city.city.json"));
}

}  // namespace
}  // namespace citylod::scheduler
