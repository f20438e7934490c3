// The city outputs of a run are made from the manifest and the output folder alone: what the
// merge of a cluster run relies on (write_city_outputs called on the merged manifest).

#include "citylod/scheduler/city_outputs.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/scheduler/input_view.h"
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

// A finished run of three buildings, whose outputs a test then reads, breaks or writes again.
class CityOutputsOfARun : public ::testing::Test
{
protected:
    void SetUp() override { ASSERT_TRUE(run_city(config, city, quiet()).ok()); }

    TempDir dir;
    const TestCity city{dir.path(), three_buildings()};
    const config::RunConfig config = city_config(dir / "out");
};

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

// A journal of an older build has ok entries without a surfaces file (or without the input kept
// for the report): those buildings are built again rather than resumed into a run whose city
// outputs cannot be made.
TEST(CityOutputs, JournalEntriesWithoutSurfacesOrInputViewAreRebuilt)
{
    for (const char* key : {"surfaces", "input_view"})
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
            std::filesystem::remove(dir / "out" / record["entry"][key].get<std::string>());
            record["entry"].erase(key);
            old_journal += record.dump() + "\n";
        }
        testing::write_text(dir / "out/journal.jsonl", old_journal);
        auto summary = run_city(config, city, quiet());
        ASSERT_TRUE(summary.ok()) << summary.status.detail;
        EXPECT_EQ(summary->resumed, 0U) << key;
        EXPECT_EQ(summary->ok, 3U) << key;
        const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
        for (const auto& building : manifest["buildings"])
        {
            EXPECT_TRUE(
                std::filesystem::is_regular_file(dir / "out" / building[key].get<std::string>()))
                << key;
        }
    }
}

// The 3D view's data script of a building, `citylodView.add(id, data)`: [id, data].
json view_data(const std::filesystem::path& out, const json& manifest, const std::string& id)
{
    for (const auto& file : manifest["outputs"]["report_files"])
    {
        const std::string name = file.get<std::string>();
        if (name == "report_files/buildings/" + id + ".js")
        {
            const std::string text = testing::read_text(out / name);
            const std::string head = "citylodView.add(";
            const std::string tail = ");\n";
            EXPECT_EQ(text.rfind(head, 0), 0U) << name;
            EXPECT_GE(text.size(), head.size() + tail.size()) << name;
            EXPECT_EQ(text.substr(text.size() - tail.size()), tail) << name;
            return json::parse(
                "[" + text.substr(head.size(), text.size() - head.size() - tail.size()) + "]");
        }
    }
    ADD_FAILURE() << "no view script listed for " << id;
    return json::array({id, json::object()});
}

// The view's "before" is the building's input (its face count is the manifest's, far above LOD
// 0's), in the same frame as the LODs: the LODs lie within the input's box, up to their error.
TEST_F(CityOutputsOfARun, ReportViewShowsTheInputOfEachBuildingBesideItsLods)
{
    const json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    ASSERT_EQ(manifest["buildings"].size(), 3U);
    for (const auto& building : manifest["buildings"])
    {
        const std::string id = building["id"].get<std::string>();
        ASSERT_EQ(building["status"], "ok") << id;
        EXPECT_EQ(building["input_view"], "buildings/" + id + "/" + kInputViewFile);
        const json data = view_data(dir / "out", manifest, id);
        ASSERT_EQ(data[0], id);
        const json& input = data[1]["input"];
        const std::size_t faces = building["input"]["faces"].get<std::size_t>();
        const std::size_t vertices = building["input"]["vertices"].get<std::size_t>();
        EXPECT_TRUE(input["omitted"].is_null()) << id;
        EXPECT_EQ(input["face_count"], faces) << id;
        EXPECT_EQ(input["faces"].size(), 3 * faces) << id;
        EXPECT_EQ(input["points"].size(), 3 * vertices) << id;
        const json& lods = data[1]["lods"];
        ASSERT_EQ(lods.size(), building["lods"].size()) << id;
        EXPECT_EQ(lods[0]["faces"].size(), 3 * building["lods"][0]["faces"].get<std::size_t>());
        EXPECT_LT(2 * building["lods"][0]["faces"].get<std::size_t>(), faces) << id;

        const double scale = input["scale"].get<double>();
        std::array<double, 6> box{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
        for (std::size_t i = 0; i < input["points"].size(); ++i)
        {
            const double value = scale * input["points"][i].get<double>();
            box[i % 3] = std::min(box[i % 3], value);
            box[i % 3 + 3] = std::max(box[i % 3 + 3], value);
        }
        // The input's box is the building's bbox in the frame of `origin`, to the millimetre.
        for (std::size_t a = 0; a < 6; ++a)
        {
            const double expected =
                building["bbox"][a].get<double>() - building["origin"][a % 3].get<double>();
            EXPECT_NEAR(box[a], expected, 0.0011) << id << " bbox " << a;
        }
        for (std::size_t k = 0; k < lods.size(); ++k)
        {
            const double slack = building["lods"][k]["error"]["hausdorff"].get<double>() + 0.002;
            const json& points = lods[k]["points"];
            for (std::size_t i = 0; i < points.size(); ++i)
            {
                const double value = points[i].get<double>();
                EXPECT_GE(value, box[i % 3] - slack) << id << " LOD " << k;
                EXPECT_LE(value, box[i % 3 + 3] + slack) << id << " LOD " << k;
            }
        }
    }
}

// Above the face cap the input file keeps its counts only and the view says why it draws none.
TEST_F(CityOutputsOfARun, InputAboveTheFaceCapKeepsItsCountsAndTheViewSaysWhy)
{
    const std::string manifest = testing::read_text(dir / "out/manifest.json");
    const json document = json::parse(manifest);
    const json& building = document["buildings"][0];
    const std::string id = building["id"].get<std::string>();
    auto loaded = city.load_building(0);
    ASSERT_TRUE(loaded.ok());
    ASSERT_EQ(city.buildings()[0].id, id);
    const Mesh& mesh = loaded->mesh;
    const Vec3d frame(building["origin"][0].get<double>(), building["origin"][1].get<double>(),
                      building["origin"][2].get<double>());
    const auto file = dir / "out" / building["input_view"].get<std::string>();
    const auto kept = read_input_view(file);
    ASSERT_TRUE(kept.ok()) << kept.status.detail;
    EXPECT_TRUE(kept->omitted.empty());
    EXPECT_EQ(kept->face_count, mesh.n_faces());

    const std::size_t cap = mesh.n_faces() - 1;
    ASSERT_TRUE(write_input_view(file, mesh, frame, cap).ok());
    const auto capped = read_input_view(file);
    ASSERT_TRUE(capped.ok()) << capped.status.detail;
    EXPECT_EQ(capped->face_count, mesh.n_faces());
    EXPECT_EQ(capped->vertex_count, mesh.n_vertices());
    EXPECT_EQ(capped->omitted, "more than " + std::to_string(cap) + " faces");
    EXPECT_TRUE(capped->points_mm.empty());
    EXPECT_TRUE(capped->faces.empty());
    EXPECT_LT(testing::read_text(file).size(), 300U);

    auto again = write_city_outputs(manifest, dir / "out", config);
    ASSERT_TRUE(again.ok()) << again.status.detail;
    const json data = view_data(dir / "out", document, id);
    const json& input = data[1]["input"];
    EXPECT_EQ(input["omitted"], capped->omitted);
    EXPECT_EQ(input["face_count"], mesh.n_faces());
    EXPECT_TRUE(input["faces"].empty());
    EXPECT_EQ(data[1]["lods"].size(), building["lods"].size());
}

// A manifest from before the input was kept (merged from older shards): the view says so, with
// the manifest's counts, rather than failing or showing LOD 0 as the input.
TEST_F(CityOutputsOfARun, AManifestWithoutInputViewsGetsAViewThatSaysSo)
{
    json manifest = json::parse(testing::read_text(dir / "out/manifest.json"));
    for (auto& building : manifest["buildings"])
    {
        std::filesystem::remove(dir / "out" / building["input_view"].get<std::string>());
        building.erase("input_view");
    }
    auto again = write_city_outputs(manifest.dump(), dir / "out", config);
    ASSERT_TRUE(again.ok()) << again.status.detail;
    for (const auto& building : manifest["buildings"])
    {
        const json data = view_data(dir / "out", manifest, building["id"].get<std::string>());
        const json& input = data[1]["input"];
        EXPECT_EQ(input["omitted"], "not kept by the citylod that built this building");
        EXPECT_EQ(input["face_count"], building["input"]["faces"]);
        EXPECT_TRUE(input["faces"].empty());
        EXPECT_EQ(data[1]["lods"].size(), building["lods"].size());
    }
}

TEST_F(CityOutputsOfARun, ABrokenInputViewIsANamedErrorAndNoReport)
{
    const std::string manifest = testing::read_text(dir / "out/manifest.json");
    const std::string file = json::parse(manifest)["buildings"][1]["input_view"].get<std::string>();
    const std::string text = testing::read_text(dir / "out" / file);
    // One vertex index past the end.
    const auto last = text.rfind(']');
    ASSERT_NE(last, std::string::npos);
    testing::write_text(dir / "out" / file, text.substr(0, last) + ",99999999]}\n");
    std::filesystem::remove(dir / "out/report.html");
    auto broken = write_city_outputs(manifest, dir / "out", config);
    ASSERT_FALSE(broken.ok());
    EXPECT_EQ(broken.status.code, Errc::parse_error);
    EXPECT_NE(broken.status.detail.find(file + ": /triangles"), std::string::npos)
        << broken.status.detail;
    EXPECT_FALSE(std::filesystem::exists(dir / "out/report.html"));
}

TEST_F(CityOutputsOfARun, OfTwoBrokenInputViewsTheFirstInManifestOrderIsReported)
{
    const std::string manifest = testing::read_text(dir / "out/manifest.json");
    const json buildings = json::parse(manifest)["buildings"];
    ASSERT_EQ(buildings.size(), 3U);
    for (std::size_t b : {1U, 2U})
    {
        testing::write_text(dir / "out" / buildings[b]["input_view"].get<std::string>(), "{");
    }
    const std::string first = buildings[1]["input_view"].get<std::string>();
    // The report's buildings are written in parallel: whichever thread fails first, the error
    // is the first broken building's.
    tbb::task_arena two_threads(2);
    for (int attempt = 0; attempt < 5; ++attempt)
    {
        auto broken =
            two_threads.execute([&] { return write_city_outputs(manifest, dir / "out", config); });
        ASSERT_FALSE(broken.ok());
        EXPECT_NE(broken.status.detail.find(first), std::string::npos) << broken.status.detail;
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
