// docs/config.schema.json against the parser: the same keys at every level with the same defaults,
// and a real validator accepting the examples and refusing what the parser refuses.

#include <fstream>

#include <gtest/gtest.h>

#include "citylod/config/load.h"

#include "cli_runner.h"
#include "json_schema.h"

namespace citylod::config
{
namespace
{

using nlohmann::json;

const std::filesystem::path kDocs = std::filesystem::path(CITYLOD_SOURCE_DIR) / "docs";

json read_json(const std::filesystem::path& path)
{
    std::ifstream in(path);
    return json::parse(in);
}

// Walks the schema's object properties beside the complete default document.
void compare(const json& schema, const json& defaults, const std::string& path)
{
    if (!defaults.is_object())
    {
        if (schema.contains("default"))
        {
            EXPECT_EQ(schema["default"], defaults) << path;
        }
        else
        {
            ADD_FAILURE() << path << ": no default in the schema";
        }
        return;
    }
    ASSERT_TRUE(schema.contains("properties")) << path;
    EXPECT_EQ(schema.value("additionalProperties", true), false) << path;
    ASSERT_TRUE(schema.contains("patternProperties")) << path << ": comments not allowed";
    EXPECT_TRUE(schema["patternProperties"].contains("^//")) << path;
    std::vector<std::string> schema_keys;
    for (const auto& [key, value] : schema["properties"].items())
    {
        if (key != "$schema")
        {
            schema_keys.push_back(key);
        }
    }
    std::vector<std::string> config_keys;
    for (const auto& [key, value] : defaults.items())
    {
        config_keys.push_back(key);
    }
    std::sort(schema_keys.begin(), schema_keys.end());
    EXPECT_EQ(schema_keys, config_keys) << path;
    for (const auto& [key, value] : defaults.items())
    {
        if (schema["properties"].contains(key))
        {
            compare(schema["properties"][key], value, path + "/" + key);
        }
    }
}

TEST(ConfigSchema, HasTheParsersKeysAndDefaultsAtEveryLevel)
{
    const json schema = read_json(kDocs / "config.schema.json");
    json defaults = json::parse(to_json(RunConfig{}).dump());
    // The LOD chain lives in $defs; compare it there.
    ASSERT_TRUE(schema["properties"]["lods"].contains("$ref"));
    EXPECT_EQ(schema["$defs"]["lods"]["default"], defaults["lods"]);
    defaults.erase("lods");
    json properties_without_lods = schema;
    properties_without_lods["properties"].erase("lods");
    compare(properties_without_lods, defaults, "");
}

TEST(ConfigSchema, ExamplesAndDefaultsAreValid)
{
    testing::TempDir dir;
    testing::write_text(dir / "defaults.json", commented_defaults());
    std::vector<std::filesystem::path> files = {dir / "defaults.json"};
    for (const auto& entry : std::filesystem::directory_iterator(kDocs / "examples"))
    {
        if (entry.path().extension() == ".json")
        {
            files.push_back(entry.path());
            // Every example also parses.
            const auto config = load_run_config(entry.path());
            EXPECT_TRUE(config.ok()) << config.status.detail;
        }
    }
    ASSERT_GE(files.size(), 3U);
    const auto check = testing::validate_with_json_schema(kDocs / "config.schema.json", files);
    if (!check.available)
    {
        GTEST_SKIP() << "python3-jsonschema is missing (scripts/bootstrap.sh installs it)";
    }
    EXPECT_TRUE(check.valid) << check.output;
}

TEST(ConfigSchema, RefusesWhatTheParserRefuses)
{
    const std::vector<std::string> bad = {
        R"({"treads": 4})",
        R"({"threads": 0})",
        R"({"lods": [{"ratio": 1.5}]})",
        R"({"lods": [{"ratio": 0.5, "auto": true}]})",
        R"({"lods": []})",
        R"({"simplify": {"filter": {"theta_deg": 100}}})",
        R"({"simplify": {"collapse": {"metric": "qem"}}})",
        R"({"output": {"formats": ["obj", "obj"]}})",
        R"({"output": {"formats": ["cityjson", "3dtiles"]}})",
        R"({"output": {"formats": ["gltf"]}})",
        R"({"output": {"glb_compression": "draco"}})",
        R"({"output": {"glb_compression": true}})",
        R"({"split": {"strategy": "voronoi"}})",
        R"({"georeference": {"origin": [1, 2]}})",
    };
    testing::TempDir dir;
    std::vector<std::filesystem::path> files;
    for (std::size_t i = 0; i < bad.size(); ++i)
    {
        EXPECT_FALSE(parse_run_config(json::parse(bad[i]), "x", "/").ok()) << bad[i];
        files.push_back(dir / ("bad" + std::to_string(i) + ".json"));
        testing::write_text(files.back(), bad[i]);
    }
    // One validator run for all files (the interpreter takes seconds to start); each must fail.
    const auto check = testing::validate_with_json_schema(kDocs / "config.schema.json", files);
    if (!check.available)
    {
        GTEST_SKIP() << "python3-jsonschema is missing (scripts/bootstrap.sh installs it)";
    }
    EXPECT_FALSE(check.valid);
    for (std::size_t i = 0; i < files.size(); ++i)
    {
        EXPECT_NE(check.output.find(files[i].string() + " "), std::string::npos)
            << bad[i] << " accepted by the schema";
    }
}

}  // namespace
}  // namespace citylod::config
