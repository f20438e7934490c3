// The city run over an in-test City: every building once in the manifest, failures isolated,
// resume after a crash, byte-identical outputs for any thread count, merging of job manifests.

#include "citylod/scheduler/run.h"

#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/scheduler/manifest.h"

#include "cli_runner.h"
#include "json_schema.h"
#include "test_city.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::quiet_context;
using testing::Sabotage;
using testing::small_config;
using testing::TempDir;
using testing::TestBuilding;
using testing::TestCity;

const std::filesystem::path kDocs = std::filesystem::path(CITYLOD_SOURCE_DIR) / "docs";

json read_manifest(const std::filesystem::path& out)
{
    std::ifstream in(out / "manifest.json");
    return json::parse(in);
}

std::string stripped_manifest(const std::filesystem::path& out)
{
    auto text = without_timing(testing::read_text(out / "manifest.json"));
    EXPECT_TRUE(text.ok());
    return text.ok() ? *text : std::string();
}

// Every file below \p folder (relative path -> bytes), journals and the files holding timings
// (manifest, the report's timing.js) excluded.
std::map<std::string, std::string> output_files(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const std::string name = item.path().filename().string();
        if (!item.is_regular_file() || name == "manifest.json" || name == "timing.js" ||
            item.path().extension() == ".jsonl")
        {
            continue;
        }
        files[std::filesystem::relative(item.path(), folder).string()] =
            testing::read_text(item.path());
    }
    return files;
}

std::vector<TestBuilding> four_buildings()
{
    return {{"b3", "T1", synth::Shape::hip},
            {"b1", "T0", synth::Shape::gable},
            {"b2", "T0", synth::Shape::flat},
            {"b4", "T1", synth::Shape::l_shape}};
}

TEST(Run, ManifestListsEveryBuildingExactlyOnce)
{
    TempDir dir;
    const TestCity city(dir.path(), four_buildings());
    const auto out = dir / "out";
    const auto summary = run_city(small_config(out), city, quiet_context());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->buildings, 4U);
    EXPECT_EQ(summary->ok, 4U);
    EXPECT_EQ(summary->failed, 0U);

    const json manifest = read_manifest(out);
    EXPECT_EQ(manifest["format"], "citylod-manifest");
    EXPECT_EQ(manifest["run_id"].get<std::string>().size(), 64U);
    ASSERT_EQ(manifest["buildings"].size(), 4U);
    std::vector<std::string> ids;
    for (const auto& building : manifest["buildings"])
    {
        ids.push_back(building["id"]);
        EXPECT_EQ(building["status"], "ok");
        EXPECT_TRUE(building["error"].is_null());
        ASSERT_EQ(building["origin"].size(), 3U);
        EXPECT_TRUE(building["bbox_wgs84"].is_null());  // a local city has no place on Earth
        const std::size_t faces_in = building["input"]["faces"];
        ASSERT_EQ(building["lods"].size(), 2U);
        std::size_t previous = building["input"]["vertices"];
        for (const auto& lod : building["lods"])
        {
            const std::string file = lod["file"];
            EXPECT_FALSE(std::filesystem::path(file).is_absolute());
            // The file is in the building's local frame: its coordinates are small.
            ReadOptions options;
            options.recentre = false;
            const auto mesh = read_mesh(out / file, options);
            ASSERT_TRUE(mesh.ok()) << mesh.status.detail;
            EXPECT_EQ(mesh->mesh.n_faces(), lod["faces"].get<std::size_t>());
            EXPECT_LT(bounding_box(mesh->mesh).diagonal(), 100.0);
            const std::size_t vertices = lod["vertices"];
            EXPECT_LT(vertices, previous);
            EXPECT_LT(lod["faces"].get<std::size_t>(), faces_in);
            previous = vertices;
            for (const char* key : {"mean", "rms", "hausdorff"})
            {
                ASSERT_TRUE(lod["error"][key].is_number()) << key;
                EXPECT_GE(lod["error"][key].get<double>(), 0.0);
            }
            EXPECT_LE(lod["error"]["mean"].get<double>(), lod["error"]["rms"].get<double>());
            EXPECT_LE(lod["error"]["rms"].get<double>(), lod["error"]["hausdorff"].get<double>());
        }
    }
    EXPECT_EQ(ids, (std::vector<std::string>{"b1", "b2", "b3", "b4"}));
    EXPECT_EQ(manifest["summary"]["buildings"], 4);
}

TEST(Run, OneBadBuildingFailsAloneAndKeepsItsInput)
{
    TempDir dir;
    const TestCity city(dir.path(), {{"a-ok"},
                                     {"b-nan", "T0", synth::Shape::flat, Sabotage::nan_vertex},
                                     {"c-load", "T0", synth::Shape::flat, Sabotage::load_error},
                                     {"d-throws", "T0", synth::Shape::flat, Sabotage::throws},
                                     {"e-ok", "T0", synth::Shape::hip}});
    const auto out = dir / "out";
    const auto summary = run_city(small_config(out), city, quiet_context());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->ok, 2U);
    EXPECT_EQ(summary->failed, 3U);
    ASSERT_EQ(summary->failures.size(), 3U);
    EXPECT_EQ(summary->failures[0].id, "b-nan");

    const json manifest = read_manifest(out);
    ASSERT_EQ(manifest["buildings"].size(), 5U);
    std::map<std::string, json> by_id;
    for (const auto& building : manifest["buildings"])
    {
        by_id[building["id"]] = building;
    }
    EXPECT_EQ(by_id["a-ok"]["status"], "ok");
    EXPECT_EQ(by_id["e-ok"]["status"], "ok");
    for (const char* id : {"b-nan", "c-load", "d-throws"})
    {
        EXPECT_EQ(by_id[id]["status"], "failed") << id;
        EXPECT_TRUE(by_id[id]["error"].is_string()) << id;
        EXPECT_TRUE(by_id[id]["lods"].empty()) << id;
    }
    EXPECT_NE(by_id["c-load"]["error"].get<std::string>().find("broken on purpose"),
              std::string::npos);
    EXPECT_NE(by_id["d-throws"]["error"].get<std::string>().find("thrown on purpose"),
              std::string::npos);
    // The core refused the NaN building; the plain GH fallback was tried, then its input kept.
    EXPECT_TRUE(by_id["b-nan"]["fallback"].is_string());
    ASSERT_TRUE(by_id["b-nan"]["failed_input"].is_string());
    EXPECT_TRUE(std::filesystem::exists(out / by_id["b-nan"]["failed_input"].get<std::string>()));
    // A building that never loaded has no input to keep.
    EXPECT_TRUE(by_id["c-load"]["failed_input"].is_null());
    EXPECT_EQ(manifest["summary"]["failed"], 3);
}

TEST(Run, TimeAndMemoryGuardsFailBuildingsNotTheRun)
{
    TempDir dir;
    const TestCity city(dir.path(), {{"b1"}, {"b2", "T0", synth::Shape::flat}});
    auto config = small_config(dir / "memory");
    config.limits.building_memory_mb = 0.01;
    auto summary = run_city(config, city, quiet_context());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->failed, 2U);
    EXPECT_NE(summary->failures[0].error.find("memory limit"), std::string::npos);
    EXPECT_EQ(city.loads(), 0);  // refused from the estimate, before loading

    config = small_config(dir / "time");
    config.limits.building_seconds = 1e-9;
    summary = run_city(config, city, quiet_context());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->failed, 2U);
    EXPECT_NE(summary->failures[1].error.find("time limit"), std::string::npos);
}

TEST(Run, ResumeSkipsJournaledBuildingsAndGivesIdenticalOutputs)
{
    TempDir dir;
    const auto reference_out = dir / "reference";
    {
        const TestCity city(dir.path(), four_buildings());
        ASSERT_TRUE(run_city(small_config(reference_out), city, quiet_context()).ok());
    }
    const auto out = dir / "out";
    const TestCity city(dir.path(), four_buildings());
    ASSERT_TRUE(run_city(small_config(out), city, quiet_context()).ok());
    ASSERT_EQ(city.loads(), 4);

    // A crash: the manifest was never written, the journal ends after two records and a torn
    // third one, one unjournaled building's files are gone.
    std::filesystem::remove(out / "manifest.json");
    std::vector<std::string> lines;
    {
        std::ifstream in(out / "journal.jsonl");
        for (std::string line; std::getline(in, line);)
        {
            lines.push_back(line);
        }
    }
    ASSERT_EQ(lines.size(), 4U);
    std::set<std::string> journaled;
    {
        std::ofstream rewrite(out / "journal.jsonl", std::ios::trunc);
        rewrite << lines[0] << "\n" << lines[1] << "\n" << lines[2].substr(0, lines[2].size() / 2);
        journaled.insert(json::parse(lines[0])["entry"]["id"].get<std::string>());
        journaled.insert(json::parse(lines[1])["entry"]["id"].get<std::string>());
    }
    const std::string lost = json::parse(lines[3])["entry"]["id"];
    std::filesystem::remove_all(out / "buildings" / lost);

    const auto resumed = run_city(small_config(out), city, quiet_context());
    ASSERT_TRUE(resumed.ok()) << resumed.status.detail;
    EXPECT_EQ(resumed->resumed, 2U);
    for (const auto& id : {"b1", "b2", "b3", "b4"})
    {
        EXPECT_EQ(city.loads_of(id), journaled.count(id) ? 1 : 2) << id;
    }
    EXPECT_EQ(output_files(out), output_files(reference_out));
    EXPECT_EQ(stripped_manifest(out), stripped_manifest(reference_out));

    // A third run has nothing left to do.
    const auto again = run_city(small_config(out), city, quiet_context());
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->resumed, 4U);
    EXPECT_EQ(city.loads(), 6);
    EXPECT_EQ(stripped_manifest(out), stripped_manifest(reference_out));

    // Other parameters do not reuse the journal.
    auto changed = small_config(out);
    changed.lods = {{LodTarget::Kind::ratio, 0.5}};
    const auto recomputed = run_city(changed, city, quiet_context());
    ASSERT_TRUE(recomputed.ok());
    EXPECT_EQ(recomputed->resumed, 0U);
}

TEST(Run, TheTileCacheOfTheConfigIsTheCitys)
{
    config::RunConfig config;
    EXPECT_EQ(city_input_spec(config).tile_cache_bytes, tiler::CityInputSpec{}.tile_cache_bytes);
    config.tile_cache_mb = 8.5;
    EXPECT_EQ(city_input_spec(config).tile_cache_bytes, std::size_t{8704} << 10U);
    config.tile_cache_mb = 0.0;
    EXPECT_EQ(city_input_spec(config).tile_cache_bytes, 0U);
}

TEST(Run, OutputsAreByteIdenticalForOneAndTwoThreads)
{
    TempDir dir;
    const TestCity city(dir.path(), four_buildings(), TestCity::local_georeference(), true);
    const auto one = dir / "one";
    const auto two = dir / "two";
    ASSERT_TRUE(run_city(small_config(one, 1), city, quiet_context()).ok());
    ASSERT_TRUE(run_city(small_config(two, 2), city, quiet_context()).ok());
    const auto files = output_files(one);
    EXPECT_GT(files.size(), 8U);
    EXPECT_EQ(files, output_files(two));
    // Different folders and thread counts, same manifest apart from timings.
    EXPECT_EQ(stripped_manifest(one), stripped_manifest(two));
    EXPECT_NE(testing::read_text(one / "manifest.json").find("\"timing\""), std::string::npos);
}

TEST(Run, MemoryBudgetBoundsTheBuildingsInFlight)
{
    TempDir dir;
    TestCity city(dir.path(), four_buildings());
    city.load_delay_ms = 50;
    auto config = small_config(dir / "out");
    config.memory_budget_mb = 0.001;  // below any building: one at a time
    const auto summary = run_city(config, city, quiet_context());
    ASSERT_TRUE(summary.ok());
    EXPECT_EQ(summary->ok, 4U);
    EXPECT_EQ(city.max_concurrent_loads(), 1);
}

TEST(Run, TilesAreReassembledFromBuildingsAndSimplifiedRemainder)
{
    TempDir dir;
    const TestCity city(dir.path(), four_buildings(), TestCity::local_georeference(), true);
    const auto out = dir / "out";
    ASSERT_TRUE(run_city(small_config(out), city, quiet_context()).ok());
    const json manifest = read_manifest(out);
    ASSERT_EQ(manifest["tiles"].size(), 2U);
    std::map<std::string, json> buildings;
    for (const auto& building : manifest["buildings"])
    {
        buildings[building["id"]] = building;
    }
    for (const auto& tile : manifest["tiles"])
    {
        EXPECT_EQ(tile["status"], "ok") << tile.dump();
        ASSERT_EQ(tile["lods"].size(), 2U);
        const std::size_t ground_in = tile["remainder"]["vertices"];
        for (std::size_t k = 0; k < 2; ++k)
        {
            const auto& lod = tile["lods"][k];
            std::size_t expected = lod["remainder_vertices"];
            for (const auto& id : tile["buildings"])
            {
                expected += buildings[id]["lods"][k]["vertices"].get<std::size_t>();
            }
            EXPECT_EQ(lod["vertices"].get<std::size_t>(), expected);
            EXPECT_LT(lod["remainder_vertices"].get<std::size_t>(), ground_in);
            EXPECT_TRUE(std::filesystem::exists(out / lod["file"].get<std::string>()));
        }
    }
}

TEST(Run, JobsOverDisjointBuildingsMergeIntoTheWholeRunsManifest)
{
    TempDir dir;
    const TestCity city(dir.path(), four_buildings());
    auto whole_config = small_config(dir / "whole");
    whole_config.output.tiles = false;
    ASSERT_TRUE(run_city(whole_config, city, quiet_context()).ok());

    std::vector<std::string> parts;
    for (std::size_t job = 0; job < 2; ++job)
    {
        RunContext context = quiet_context();
        context.only = [job](std::size_t index) { return index % 2 == job; };
        auto config = small_config(dir / ("job" + std::to_string(job)));
        config.output.tiles = false;
        const auto summary = run_city(config, city, context);
        ASSERT_TRUE(summary.ok());
        EXPECT_EQ(summary->buildings, 2U);
        parts.push_back(testing::read_text(dir / ("job" + std::to_string(job)) / "manifest.json"));
    }
    const auto merged = merge_manifests(parts);
    ASSERT_TRUE(merged.ok()) << merged.status.detail;
    // The city outputs (the manifest's "outputs") are made after the merge, by
    // write_city_outputs on the merged manifest (city_outputs_test.cpp).
    auto whole = nlohmann::ordered_json::parse(stripped_manifest(dir / "whole"));
    EXPECT_TRUE(whole.contains("outputs"));
    whole.erase("outputs");
    EXPECT_EQ(*without_timing(*merged), whole.dump(2) + "\n");

    // A manifest of other parameters does not merge.
    auto other = small_config(dir / "other");
    other.lods = {{LodTarget::Kind::automatic, 0.0}};
    ASSERT_TRUE(run_city(other, city, quiet_context()).ok());
    parts.push_back(testing::read_text(dir / "other" / "manifest.json"));
    const auto refused = merge_manifests(parts);
    EXPECT_EQ(refused.status.code, Errc::bad_params);
    EXPECT_EQ(refused.status.detail.rfind("manifest 3: run id ", 0), 0U) << refused.status.detail;

    // Named manifests: a conflict names both, a malformed entry its JSON path.
    auto changed = nlohmann::ordered_json::parse(parts[0]);
    const std::string id = changed["buildings"][0]["id"].get<std::string>();
    changed["buildings"][0]["lods"][0]["vertices"] = 1;
    const std::vector<std::string> names{"a/manifest.json", "b/manifest.json"};
    const std::vector<std::string> conflicting{parts[0], changed.dump()};
    const auto conflict = merge_manifests(conflicting, names);
    EXPECT_EQ(conflict.status.code, Errc::bad_params);
    EXPECT_EQ(conflict.status.detail,
              "b/manifest.json: building '" + id + "' differs from the one in a/manifest.json");
    changed["buildings"][0].erase("id");
    const std::vector<std::string> malformed{parts[0], changed.dump()};
    const auto no_id = merge_manifests(malformed, names);
    EXPECT_EQ(no_id.status.code, Errc::parse_error);
    EXPECT_EQ(no_id.status.detail, "b/manifest.json: /buildings/0/id: missing or not a string");
}

TEST(Run, GeoreferencedBuildingsGetWgs84Boxes)
{
    TempDir dir;
    tiler::GeoReference rd;
    rd.crs = "EPSG:28992";
    rd.epsg = 28992;
    const TestCity city(dir.path(), {{"b1"}}, rd);
    const auto out = dir / "out";
    ASSERT_TRUE(run_city(small_config(out), city, quiet_context()).ok());
    const json building = read_manifest(out)["buildings"][0];
    ASSERT_EQ(building["bbox_wgs84"].size(), 6U) << building.dump();
    // RD 85000, 446000 lies near Leiden (about 4.5 E, 52.0 N).
    const auto box = building["bbox_wgs84"].get<std::vector<double>>();
    EXPECT_NEAR(box[0], 4.5, 0.2);
    EXPECT_NEAR(box[1], 52.0, 0.2);
    EXPECT_LT(box[0], box[3]);
    EXPECT_LT(box[1], box[4]);
    EXPECT_LE(box[2], box[5]);
    EXPECT_EQ(read_manifest(out)["crs"]["epsg"], 28992);
}

TEST(Run, UnsafeIdsGetSafeFileNames)
{
    TempDir dir;
    const TestCity city(dir.path(), {{"../x y"}, {"plain.id-1"}});
    const auto out = dir / "out";
    ASSERT_TRUE(run_city(small_config(out), city, quiet_context()).ok());
    // A named manifest: a range-for over a temporary's member would read freed memory.
    const auto manifest = read_manifest(out);
    for (const auto& building : manifest["buildings"])
    {
        const std::string file = building["lods"][0]["file"];
        EXPECT_EQ(file.find(".."), std::string::npos) << file;
        EXPECT_EQ(file.find(' '), std::string::npos) << file;
        EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
    }
    EXPECT_TRUE(std::filesystem::exists(out / "buildings/plain.id-1/lod0.obj"));
}

TEST(Run, RefusesAnOutputFolderInsideTheInputFolder)
{
    TempDir dir;
    const TestCity city(dir.path(), {{"b1"}});
    auto config = small_config(dir / "export/out");
    config.input.path = dir / "export";
    std::filesystem::create_directories(dir / "export");
    const auto summary = run_city(config, city, quiet_context());
    EXPECT_EQ(summary.status.code, Errc::bad_params);
    EXPECT_NE(summary.status.detail.find("inside the input folder"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir / "export/out"));
}

TEST(Run, ManifestMatchesItsSchema)
{
    TempDir dir;
    const TestCity city(dir.path(),
                        {{"ok"}, {"broken", "T0", synth::Shape::flat, Sabotage::load_error}},
                        TestCity::local_georeference(), true);
    const auto out = dir / "out";
    ASSERT_TRUE(run_city(small_config(out), city, quiet_context()).ok());
    const auto check =
        testing::validate_with_json_schema(kDocs / "manifest.schema.json", {out / "manifest.json"});
    if (!check.available)
    {
        GTEST_SKIP() << "python3-jsonschema is missing (scripts/bootstrap.sh installs it)";
    }
    EXPECT_TRUE(check.valid) << check.output;
}

}  // namespace
}  // namespace citylod::scheduler
