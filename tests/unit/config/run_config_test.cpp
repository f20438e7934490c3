#include <gtest/gtest.h>

#include "citylod/config/load.h"

#include "cli_runner.h"

namespace citylod::config
{
namespace
{

using nlohmann::json;

Result<RunConfig> parse(const std::string& text)
{
    return parse_run_config(json::parse(text), "city.json", "/base");
}

std::string error_of(const std::string& text)
{
    const auto config = parse(text);
    EXPECT_FALSE(config.ok()) << text;
    EXPECT_EQ(config.status.code, Errc::bad_params) << text;
    return config.status.detail;
}

TEST(RunConfig, DefaultsRoundTrip)
{
    const json defaults = to_json(RunConfig{});
    const auto parsed = parse_run_config(defaults, "defaults", "/base");
    ASSERT_TRUE(parsed.ok()) << parsed.status.detail;
    EXPECT_EQ(to_json(*parsed), to_json(RunConfig{}));
    // The paper's values come through unchanged.
    EXPECT_EQ(parsed->simplify.filter.iterations, 15);
    EXPECT_EQ(parsed->simplify.filter.theta_deg, 20.0);
    EXPECT_EQ(parsed->simplify.segment.angle_tolerance_deg, 15.0);
    EXPECT_EQ(parsed->simplify.collapse.metric, QuadricMetric::hierarchical);
}

TEST(RunConfig, CommentedDefaultsParseBackToTheDefaults)
{
    const json commented = json::parse(commented_defaults());
    ASSERT_TRUE(commented.contains("//"));
    ASSERT_TRUE(commented["simplify"]["filter"].contains("//iterations"));
    const auto parsed = parse_run_config(commented, "defaults", "/base");
    ASSERT_TRUE(parsed.ok()) << parsed.status.detail;
    EXPECT_EQ(to_json(*parsed), to_json(RunConfig{}));
    // Every field of the complete document carries a comment.
    const std::function<void(const json&, const std::string&)> check =
        [&check](const json& object, const std::string& path)
    {
        for (const auto& [key, value] : object.items())
        {
            if (key.rfind("//", 0) == 0)
            {
                continue;
            }
            EXPECT_TRUE(object.contains("//" + key)) << path << "/" << key;
            if (value.is_object())
            {
                check(value, path + "/" + key);
            }
        }
    };
    check(commented, "");
}

TEST(RunConfig, NonDefaultValuesRoundTrip)
{
    RunConfig config;
    config.input.path = "tiles";
    config.georeference.crs = "EPSG:7415";
    config.georeference.origin = std::array<double, 3>{92000.0, 437000.0, -3.5};
    config.split.strategy = SplitStrategy::footprints;
    config.split.footprints = "bag.gpkg";
    config.simplify.run_filter = false;
    config.simplify.filter.neighbourhood = Neighbourhood::geometric;
    config.simplify.segment.seed_order = SeedOrder::face_index;
    config.simplify.collapse.metric = QuadricMetric::garland_heckbert;
    config.simplify.collapse.target_faces = 1234;
    config.lods = {{LodTarget::Kind::vertices, 2000.0}, {LodTarget::Kind::ratio, 0.5}};
    config.output.formats = {OutputFormat::ply, OutputFormat::obj};
    config.output.glb_compression = GlbCompression::meshopt;
    config.threads = 3;
    config.limits.building_seconds = 60.0;
    config.shards = 12;
    config.select.bbox = std::array<double, 4>{0.0, 1.0, 2.0, 3.0};
    config.select.tiles = {"Tile_+000_+001"};
    const auto parsed = parse_run_config(json::parse(to_json(config).dump()), "x", "/base");
    ASSERT_TRUE(parsed.ok()) << parsed.status.detail;
    EXPECT_EQ(to_json(*parsed), to_json(config));
    EXPECT_NE(to_json(*parsed), to_json(RunConfig{}));
}

struct BadDocument
{
    const char* document;
    const char* expected;  // the whole error line
};

class RunConfigErrors : public ::testing::TestWithParam<BadDocument>
{
};

TEST_P(RunConfigErrors, NameTheJsonPath)
{
    EXPECT_EQ(error_of(GetParam().document), GetParam().expected);
}

INSTANTIATE_TEST_SUITE_P(
    UnknownKeys, RunConfigErrors,
    ::testing::Values(
        BadDocument{R"({"treads": 4})", "city.json: /treads: unknown key; did you mean 'threads'?"},
        BadDocument{R"({"simplify": {"filter": {"iteratons": 3}}})",
                    "city.json: /simplify/filter/iteratons: unknown key; did you mean "
                    "'iterations'?"},
        BadDocument{R"({"output": {"zzz": 1}})", "city.json: /output/zzz: unknown key"},
        BadDocument{R"({"lods": [{"ratio": 0.5}, {"vertex": 10}]})",
                    "city.json: /lods/1/vertex: unknown key; did you mean 'vertices'?"},
        BadDocument{R"({"a/b": 1})", "city.json: /a~1b: unknown key"},
        // A log line per error: a line break in a key is written as an escape.
        BadDocument{"{\"\\nzzz\": 1}", "city.json: /\\nzzz: unknown key"}));

INSTANTIATE_TEST_SUITE_P(
    WrongTypes, RunConfigErrors,
    ::testing::Values(
        BadDocument{R"([1, 2])", "city.json: /: expected an object, got an array"},
        BadDocument{R"({"threads": "four"})",
                    "city.json: /threads: expected an integer, got a string"},
        BadDocument{R"({"threads": 2.5})",
                    "city.json: /threads: expected an integer, got a fractional number"},
        BadDocument{R"({"input": "city/"})", "city.json: /input: expected an object, got a string"},
        BadDocument{R"({"output": {"formats": "obj"}})",
                    "city.json: /output/formats: expected an array, got a string"},
        BadDocument{R"({"simplify": {"run_filter": 1}})",
                    "city.json: /simplify/run_filter: expected true or false, got a number"},
        BadDocument{R"({"output": {"glb_compression": true}})",
                    "city.json: /output/glb_compression: expected one of none, quantize, meshopt, "
                    "got a boolean"},
        BadDocument{R"({"georeference": {"origin": [1, 2]}})",
                    "city.json: /georeference/origin: expected an array of 3 numbers, got 2 "
                    "values"},
        BadDocument{R"({"georeference": {"origin": [1, "2", 3]}})",
                    "city.json: /georeference/origin/1: expected a number, got a string"},
        BadDocument{R"({"lods": 5})",
                    "city.json: /lods: expected an array of LODs or a string like "
                    "\"0.5,0.1,auto\", got a number"},
        BadDocument{R"({"lods": [0.5]})",
                    "city.json: /lods/0: expected an object with one of ratio, vertices, auto, "
                    "got a number"}));

INSTANTIATE_TEST_SUITE_P(
    BadValues, RunConfigErrors,
    ::testing::Values(
        BadDocument{R"({"lods": [{"ratio": 0.5}, {"ratio": 1.5}]})",
                    "city.json: /lods/1/ratio: must be in (0,1]"},
        BadDocument{R"({"lods": [{"ratio": 0}]})", "city.json: /lods/0/ratio: must be in (0,1]"},
        BadDocument{R"({"lods": [{"vertices": 0}]})", "city.json: /lods/0/vertices: must be >= 1"},
        BadDocument{R"({"lods": [{"auto": false}]})",
                    "city.json: /lods/0/auto: must be true (leave the LOD out instead)"},
        BadDocument{R"({"lods": [{"ratio": 0.5, "auto": true}]})",
                    "city.json: /lods/0: give exactly one of ratio, vertices, auto"},
        BadDocument{R"({"lods": [{}]})",
                    "city.json: /lods/0: expected one of ratio, vertices, auto"},
        BadDocument{R"({"lods": []})", "city.json: /lods: must list at least one LOD"},
        BadDocument{R"({"lods": "0.5,x"})",
                    "city.json: /lods: LOD 'x' is neither a ratio in (0,1), a vertex count nor "
                    "'auto'"},
        BadDocument{R"({"threads": 0})", "city.json: /threads: must be >= 1"},
        BadDocument{R"({"shards": 1001})", "city.json: /shards: must be in [0, 1000]"},
        BadDocument{R"({"memory_budget_mb": -1})", "city.json: /memory_budget_mb: must be >= 0"},
        BadDocument{R"({"tile_cache_mb": -1})", "city.json: /tile_cache_mb: must be in [0, 1e9]"},
        BadDocument{R"({"tile_cache_mb": 1e300})",
                    "city.json: /tile_cache_mb: must be in [0, 1e9]"},
        BadDocument{R"({"split": {"strategy": "voronoi"}})",
                    "city.json: /split/strategy: must be one of components, footprints, got "
                    "'voronoi'"},
        BadDocument{R"({"output": {"formats": []}})",
                    "city.json: /output/formats: must list at least one format"},
        BadDocument{R"({"output": {"formats": ["obj", "obj"]}})",
                    "city.json: /output/formats: lists 'obj' twice"},
        BadDocument{R"({"output": {"formats": ["gltf"]}})",
                    "city.json: /output/formats/0: must be one of obj, ply, glb, cityjson, "
                    "cityjsonseq, 3dtiles, got 'gltf'"},
        BadDocument{R"({"output": {"glb_compression": "draco"}})",
                    "city.json: /output/glb_compression: must be one of none, quantize, meshopt, "
                    "got 'draco'"},
        BadDocument{R"({"select": {"bbox": [0, 0, -1, 5]}})",
                    "city.json: /select/bbox: must be [minx, miny, maxx, maxy] with min < max"},
        BadDocument{R"({"$schema": 3})", "city.json: /$schema: expected a string, got a number"}));

// Ranges of the core's parameter structs come from the core's validate() functions.
INSTANTIATE_TEST_SUITE_P(
    CoreValidation, RunConfigErrors,
    ::testing::Values(
        BadDocument{R"({"simplify": {"filter": {"theta_deg": 100}}})",
                    "city.json: /simplify/filter/theta_deg: must be in (0, 90]"},
        BadDocument{R"({"simplify": {"filter": {"iterations": -1}}})",
                    "city.json: /simplify/filter/iterations: must be in [0, 10000]"},
        BadDocument{R"({"simplify": {"segment": {"angle_tolerance_deg": 90}}})",
                    "city.json: /simplify/segment/angle_tolerance_deg: must be in (0, 90)"},
        BadDocument{R"({"simplify": {"collapse": {"max_error_m": -0.5}}})",
                    "city.json: /simplify/collapse/max_error_m: must be >= 0"},
        BadDocument{R"({"simplify": {"collapse": {"metric": "qem"}}})",
                    "city.json: /simplify/collapse/metric: must be one of hierarchical, gh, got "
                    "'qem'"},
        BadDocument{R"({"simplify": {"collapse": {"target_vertices": -5}}})",
                    "city.json: /simplify/collapse/target_vertices: must be an integer >= 0"}));

TEST(RunConfig, CommentKeysAreIgnoredAtEveryLevel)
{
    const auto config = parse(R"({
        "//": "top",
        "//threads": "why four",
        "threads": 4,
        "simplify": {"//": "x", "filter": {"//iterations": "fewer", "iterations": 3}},
        "lods": [{"//": "half", "ratio": 0.5}, {"auto": true, "//why": "paper"}]
    })");
    ASSERT_TRUE(config.ok()) << config.status.detail;
    EXPECT_EQ(config->threads, 4);
    EXPECT_EQ(config->simplify.filter.iterations, 3);
    ASSERT_EQ(config->lods.size(), 2U);
    EXPECT_EQ(config->lods[0].kind, LodTarget::Kind::ratio);
    EXPECT_EQ(config->lods[1].kind, LodTarget::Kind::automatic);
    // Only "//" starts a comment.
    EXPECT_EQ(error_of(R"({"/x": 1})"), "city.json: /~1x: unknown key");
    EXPECT_EQ(error_of(R"({"_comment": 1})"), "city.json: /_comment: unknown key");
}

TEST(RunConfig, LodChainForms)
{
    const auto shorthand = parse(R"({"lods": "0.5,2000,auto"})");
    ASSERT_TRUE(shorthand.ok()) << shorthand.status.detail;
    const auto objects = parse(R"({"lods": [{"ratio": 0.5}, {"vertices": 2000}, {"auto": true}]})");
    ASSERT_TRUE(objects.ok()) << objects.status.detail;
    EXPECT_EQ(to_json(*shorthand), to_json(*objects));
    ASSERT_EQ(objects->lods.size(), 3U);
    EXPECT_EQ(objects->lods[1].kind, LodTarget::Kind::vertices);
    EXPECT_EQ(objects->lods[1].value, 2000.0);
    // A ratio of 1 keeps every vertex; allowed in the object form.
    EXPECT_TRUE(parse(R"({"lods": [{"ratio": 1}]})").ok());
}

TEST(RunConfig, RelativePathsStartAtTheConfigFolder)
{
    testing::TempDir dir;
    std::filesystem::create_directories(dir / "jobs");
    testing::write_text(dir / "jobs/city.json",
                        R"({"input": {"path": "../tiles"}, "output": {"folder": "/abs/out"}})");
    const auto config = load_run_config(dir / "jobs/city.json");
    ASSERT_TRUE(config.ok()) << config.status.detail;
    EXPECT_EQ(config->resolve(config->input.path),
              (std::filesystem::absolute(dir.path()) / "tiles").lexically_normal());
    EXPECT_EQ(config->resolve(config->output.folder), std::filesystem::path("/abs/out"));
    // The document keeps the paths as written.
    EXPECT_EQ(to_json(*config)["input"]["path"], "../tiles");
}

TEST(RunConfig, FileErrorsNameTheFile)
{
    testing::TempDir dir;
    testing::write_text(dir / "bad.json", R"({"lods": [{"ratio": 2}]})");
    const auto config = load_run_config(dir / "bad.json");
    ASSERT_FALSE(config.ok());
    EXPECT_EQ(config.status.detail,
              (dir / "bad.json").string() + ": /lods/0/ratio: must be in (0,1]");
    EXPECT_EQ(load_run_config(dir / "missing.json").status.code, Errc::io_error);
}

TEST(RunConfigOverrides, FlagsOverrideFileValuesAndAreBlamedForTheirErrors)
{
    testing::TempDir dir;
    testing::write_text(dir / "city.json", R"({"threads": 2, "lods": "auto"})");
    const std::vector<Override> good = {{"/threads", 8, "--threads"},
                                        {"/simplify/filter/iterations", 4, "--set"}};
    const auto config = load_run_config(dir / "city.json", good);
    ASSERT_TRUE(config.ok()) << config.status.detail;
    EXPECT_EQ(config->threads, 8);
    EXPECT_EQ(config->simplify.filter.iterations, 4);

    const std::vector<Override> bad = {{"/threads", 0, "--threads"}};
    const auto refused = load_run_config(dir / "city.json", bad);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.status.detail, "--threads: /threads: must be >= 1");
    const std::vector<Override> compression = {
        {"/output/glb_compression", "zip", "--glb-compression"}};
    EXPECT_EQ(load_run_config(dir / "city.json", compression).status.detail,
              "--glb-compression: /output/glb_compression: must be one of none, quantize, "
              "meshopt, got 'zip'");

    // An error in a value the flags did not touch still names the file.
    testing::write_text(dir / "city.json", R"({"threads": 0, "lods": "auto"})");
    const std::vector<Override> other = {{"/lods", "0.5", "--lods"}};
    EXPECT_EQ(load_run_config(dir / "city.json", other).status.detail,
              (dir / "city.json").string() + ": /threads: must be >= 1");
}

TEST(RunConfigOverrides, SetOptionParsesJsonOrText)
{
    const auto number = parse_set_option("/simplify/filter/iterations=10");
    ASSERT_TRUE(number.ok());
    EXPECT_EQ(number->pointer, "/simplify/filter/iterations");
    EXPECT_EQ(number->value, json(10));
    const auto word = parse_set_option("/split/strategy=footprints");
    ASSERT_TRUE(word.ok());
    EXPECT_EQ(word->value, json("footprints"));
    const auto array = parse_set_option("/lods=[{\"auto\": true}]");
    ASSERT_TRUE(array.ok());
    EXPECT_TRUE(array->value.is_array());
    EXPECT_FALSE(parse_set_option("threads=4").ok());
    EXPECT_FALSE(parse_set_option("/threads").ok());

    const auto config = config_from_overrides(std::vector<Override>{*number, *word});
    ASSERT_TRUE(config.ok()) << config.status.detail;
    EXPECT_EQ(config->simplify.filter.iterations, 10);
    EXPECT_EQ(config->split.strategy, SplitStrategy::footprints);

    json document = {{"lods", "auto"}};
    const std::vector<Override> through_string = {{"/lods/0/ratio", 0.5, "--set /lods/0/ratio"}};
    const Status status = apply_overrides(document, through_string);
    EXPECT_FALSE(status.ok());
    EXPECT_NE(status.detail.find("--set /lods/0/ratio"), std::string::npos) << status.detail;
}

// nlohmann::json pads an array with nulls up to the index it is asked to set: found by fuzzing,
// `--set /555555555=1` on an empty document asked for 9 GB.
TEST(RunConfigOverrides, AnIndexPastTheEndOfAnArrayIsRefused)
{
    const auto set = [](json document, const std::string& pointer)
    {
        const std::vector<Override> overrides = {{pointer, 1, "--set " + pointer}};
        const Status status = apply_overrides(document, overrides);
        return std::make_pair(status, document);
    };
    const json lods = {{"lods", json::array({json::object(), json::object()})}};
    const std::pair<json, std::string> refused[] = {{json(), "/555555555"},
                                                    {lods, "/lods/3"},
                                                    {lods, "/lods/99999999999999/ratio"},
                                                    {lods, "/new/7/x"}};
    for (const auto& [document, pointer] : refused)
    {
        const auto [status, after] = set(document, pointer);
        EXPECT_EQ(status.code, Errc::bad_params) << pointer;
        EXPECT_NE(status.detail.find("past the end"), std::string::npos) << status.detail;
        EXPECT_EQ(after, document) << pointer << ": left unchanged";
    }
    // An element that exists, the one after the last, and new keys (numbers too) still work.
    for (const std::string pointer : {"/lods/1/ratio", "/lods/2", "/new/0/x", "/555555555"})
    {
        EXPECT_TRUE(set(lods, pointer).first.ok()) << pointer;
    }
}

TEST(RunConfig, ValidateForRunNamesWhatIsMissing)
{
    RunConfig config;
    EXPECT_NE(validate_for_run(config).detail.find("--input"), std::string::npos);
    config.input.path = "city";
    EXPECT_TRUE(validate_for_run(config).ok());
    config.output.folder.clear();
    EXPECT_NE(validate_for_run(config).detail.find("--out"), std::string::npos);
    config.output.folder = "out";
    config.split.strategy = SplitStrategy::footprints;
    EXPECT_NE(validate_for_run(config).detail.find("--footprints"), std::string::npos);
}

}  // namespace
}  // namespace citylod::config
