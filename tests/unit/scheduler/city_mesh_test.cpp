// The whole-run mesh (output.city_mesh) over an in-test City: the merge of cluster shards makes
// the same files and manifest entry as a local run, and ASCII PLY streams like binary PLY.

#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/scheduler/manifest.h"
#include "citylod/scheduler/shard.h"

#include "cli_runner.h"
#include "test_city.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::quiet_context;
using testing::small_config;
using testing::TempDir;
using testing::TestBuilding;
using testing::TestCity;

std::vector<TestBuilding> buildings()
{
    return {{"b1", "T0", synth::Shape::gable},
            {"b2", "T0", synth::Shape::flat},
            {"b3", "T1", synth::Shape::hip},
            {"b4", "T1", synth::Shape::l_shape}};
}

config::RunConfig city_mesh_config(const std::filesystem::path& out)
{
    auto config = small_config(out);
    config.output.city_mesh = true;
    return config;
}

std::map<std::string, std::string> city_files(const std::filesystem::path& out)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::directory_iterator(out / "city"))
    {
        files[item.path().filename().string()] = testing::read_text(item.path());
    }
    return files;
}

json manifest_of(const std::filesystem::path& out)
{
    return json::parse(testing::read_text(out / "manifest.json"));
}

TEST(CityMesh, ShardsMergeIntoTheSameWholeRunMeshAsALocalRun)
{
    TempDir dir;
    const TestCity city(dir.path(), buildings(), TestCity::local_georeference(), true);
    ASSERT_TRUE(run_city(city_mesh_config(dir / "local"), city, quiet_context()).ok());

    const auto config = city_mesh_config(dir / "cluster");
    const auto plan = make_plan(config, city, "test", 2);
    ASSERT_TRUE(plan.ok()) << plan.status.detail;
    ASSERT_TRUE(write_plan(*plan, plan_file(config)).ok());
    const std::string source = plan_file(config).string();
    const auto out = config.resolve(config.output.folder);
    for (int index : {1, 0})
    {
        ASSERT_TRUE(run_shard(config, city, *plan, index, source, quiet_context()).ok());
        // A shard builds part of the city: the whole-run mesh waits for the merge.
        EXPECT_FALSE(std::filesystem::exists(out / "city"));
    }
    const auto merged = merge_shards(config, city, *plan, source, "test");
    ASSERT_TRUE(merged.ok()) << merged.status.detail;

    const auto local = city_files(dir / "local");
    EXPECT_EQ(local.size(), 2U);  // obj, two LODs
    EXPECT_EQ(city_files(out), local);
    const json whole = manifest_of(dir / "local");
    EXPECT_EQ(manifest_of(out)["city"], whole["city"]);
    EXPECT_EQ(whole["city"]["tiles"], json({"T0", "T1"}));
    EXPECT_EQ(*without_timing(testing::read_text(out / "manifest.json")),
              *without_timing(testing::read_text(dir / "local/manifest.json")));
}

// A PLY's header says which origin its coordinates are relative to: a reader adding the wrong
// one would put the mesh kilometres off.
TEST(CityMesh, EveryPlyHeaderNamesItsFrame)
{
    TempDir dir;
    const TestCity city(dir.path(), buildings(), TestCity::local_georeference(), true);
    auto config = city_mesh_config(dir / "out");
    config.output.formats = {config::OutputFormat::ply};
    config.output.ply_binary = true;
    ASSERT_TRUE(run_city(config, city, quiet_context()).ok());
    const json manifest = manifest_of(config.output.folder);
    const auto header_of = [&](const json& file)
    {
        const std::string text = testing::read_text(config.output.folder / file.get<std::string>());
        return text.substr(0, text.find("end_header"));
    };
    std::size_t checked = 0;
    for (const auto& building : manifest["buildings"])
    {
        for (const auto& lod : building["lods"])
        {
            EXPECT_NE(header_of(lod["file"]).find("comment citylod mesh, building frame"),
                      std::string::npos)
                << lod["file"];
            ++checked;
        }
    }
    for (const auto& tile : manifest["tiles"])
    {
        for (const auto& lod : tile["lods"])
        {
            if (!lod["file"].is_null())
            {
                EXPECT_NE(header_of(lod["file"]).find("comment citylod mesh, tile frame"),
                          std::string::npos)
                    << lod["file"];
                ++checked;
            }
        }
    }
    for (const auto& lod : manifest["city"]["lods"])
    {
        EXPECT_NE(header_of(lod["file"]).find("frame of the first ok tile"), std::string::npos);
        ++checked;
    }
    EXPECT_GT(checked, 3U);
}

TEST(CityMesh, AsciiAndBinaryPlyHoldTheSameMesh)
{
    TempDir dir;
    const TestCity city(dir.path(), buildings(), TestCity::local_georeference(), true);
    std::vector<std::vector<LoadedSoup>> meshes;
    for (bool binary : {true, false})
    {
        auto config = city_mesh_config(dir / (binary ? "binary" : "ascii"));
        config.output.formats = {config::OutputFormat::ply};
        config.output.ply_binary = binary;
        ASSERT_TRUE(run_city(config, city, quiet_context()).ok());
        const json manifest = manifest_of(config.output.folder);
        meshes.emplace_back();
        for (const auto& lod : manifest["city"]["lods"])
        {
            ReadOptions options;
            options.recentre = false;
            auto soup = read_soup(config.output.folder / lod["file"].get<std::string>(), options);
            ASSERT_TRUE(soup.ok()) << soup.status.detail;
            EXPECT_EQ(soup->report.input_faces, lod["faces"].get<std::size_t>());
            EXPECT_EQ(soup->report.input_vertices, lod["vertices"].get<std::size_t>());
            meshes.back().push_back(std::move(*soup));
        }
    }
    ASSERT_EQ(meshes[0].size(), meshes[1].size());
    ASSERT_FALSE(meshes[0].empty());
    for (std::size_t k = 0; k < meshes[0].size(); ++k)
    {
        EXPECT_EQ(meshes[0][k].points, meshes[1][k].points);
        EXPECT_EQ(meshes[0][k].triangles, meshes[1][k].triangles);
    }
}

}  // namespace
}  // namespace citylod::scheduler
