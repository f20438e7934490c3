// The plain Garland-Heckbert fallback taking over from a building whose segmentation fails
// (CITYLOD_FAULT_FAIL=segment:<id>, see docs/reliability.md): the building ends up ok, its
// fallback recorded, its LOD files written and simplified; the other buildings are untouched.

#include <cmath>
#include <fstream>
#include <map>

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
using testing::quoted;
using testing::read_json;
using testing::run_command;
using testing::TempDir;

std::map<std::string, json> by_id(const json& manifest)
{
    std::map<std::string, json> buildings;
    for (const auto& building : manifest["buildings"])
    {
        buildings[building["id"].get<std::string>()] = building;
    }
    return buildings;
}

TEST(RunCli, GhFallbackSucceedsWhenSegmentationFails)
{
    TempDir dir;
    testing::write_mixed_houses(dir / "city.obj", 3, /*first_seed=*/5);
    const std::string common = " --threads 1" + std::string(testing::kQuickRunFlags) + " --input " +
                               quoted(dir / "city.obj");
    const auto clean = run_command("run --out " + quoted(dir / "clean") + common, dir);
    ASSERT_EQ(clean.exit_code, 0) << clean.err;
    const auto reference = by_id(read_json(dir / "clean/manifest.json"));
    ASSERT_EQ(reference.size(), 3U);
    const std::string victim = reference.begin()->first;
    ASSERT_TRUE(reference.at(victim)["fallback"].is_null());
    ASSERT_GT(reference.at(victim)["planes"].get<int>(), 0);

    const std::string command = "env CITYLOD_FAULT_FAIL=segment:" + victim + " " +
                                std::string(CITYLOD_EXE) + " run --out " + quoted(dir / "gh") +
                                common + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
    const json manifest = read_json(dir / "gh/manifest.json");
    EXPECT_EQ(manifest["summary"]["ok"], 3);
    EXPECT_EQ(manifest["summary"]["fallbacks"], 1);
    const auto buildings = by_id(manifest);
    const json& building = buildings.at(victim);
    EXPECT_EQ(building["status"], "ok") << building.dump();
    EXPECT_TRUE(building["error"].is_null());
    ASSERT_TRUE(building["fallback"].is_string());
    EXPECT_NE(building["fallback"].get<std::string>().find("segment: failed on purpose"),
              std::string::npos);
    EXPECT_EQ(building["metric"], "gh");
    EXPECT_EQ(building["planes"], 0);  // no segmentation, no planes
    const std::size_t faces_in = building["input"]["faces"];
    ASSERT_EQ(building["lods"].size(), 2U);
    for (const auto& lod : building["lods"])
    {
        for (const auto& file : lod["files"])
        {
            ReadOptions options;
            options.recentre = false;
            const auto mesh = read_mesh(dir / "gh" / file.get<std::string>(), options);
            ASSERT_TRUE(mesh.ok()) << mesh.status.detail;
            EXPECT_EQ(mesh->mesh.n_faces(), lod["faces"].get<std::size_t>());
        }
        EXPECT_GT(lod["faces"].get<std::size_t>(), 0U);
        EXPECT_LT(lod["faces"].get<std::size_t>(), faces_in);
        // A simplified surface is off its input somewhere, and by a finite amount.
        const double hausdorff = lod["error"]["hausdorff"].get<double>();
        EXPECT_GT(hausdorff, 0.0);
        EXPECT_TRUE(std::isfinite(hausdorff));
    }
    // The GH result is not the hierarchical one it replaces, and the others are unchanged.
    EXPECT_NE(building["lods"], reference.at(victim)["lods"]);
    for (const auto& [id, other] : buildings)
    {
        if (id != victim)
        {
            EXPECT_TRUE(other["fallback"].is_null()) << id;
            EXPECT_EQ(other["lods"], reference.at(id)["lods"]) << id;
        }
    }
}

TEST(RunCli, MalformedSegmentFaultIsWarnedAndIgnored)
{
    TempDir dir;
    testing::write_mixed_houses(dir / "city.obj", 1, /*first_seed=*/5);
    const std::string command = "env CITYLOD_FAULT_FAIL=filter:c0 " + std::string(CITYLOD_EXE) +
                                " run --out " + quoted(dir / "out") + " --threads 1" +
                                testing::kQuickRunFlags + " --input " + quoted(dir / "city.obj") +
                                " >" + quoted(dir / "log.txt") + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
    EXPECT_NE(testing::read_text(dir / "log.txt").find("CITYLOD_FAULT_FAIL ignored"),
              std::string::npos);
    EXPECT_EQ(read_json(dir / "out/manifest.json")["summary"]["fallbacks"], 0);
}

}  // namespace
}  // namespace citylod
