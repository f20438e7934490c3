// The cluster plan: cost-balanced, deterministic assignment of buildings to shards, N sized from
// the city, the plan document read back strictly, and a hash that follows the config and inputs.

#include "citylod/scheduler/plan.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "test_city.h"

namespace citylod::scheduler
{
namespace
{

using testing::TempDir;
using testing::TestCity;

std::vector<std::uint64_t> random_costs(std::size_t count, std::uint32_t seed)
{
    // Skewed like a city: many small buildings, a few large ones.
    std::mt19937 random(seed);
    std::lognormal_distribution<double> size(8.0, 1.5);
    std::vector<std::uint64_t> costs;
    for (std::size_t i = 0; i < count; ++i)
    {
        costs.push_back(1 + static_cast<std::uint64_t>(size(random)));
    }
    return costs;
}

std::vector<std::uint64_t> loads_of(std::span<const std::uint64_t> costs,
                                    std::span<const int> assignment, int shards)
{
    std::vector<std::uint64_t> loads(static_cast<std::size_t>(shards), 0);
    for (std::size_t i = 0; i < costs.size(); ++i)
    {
        loads[static_cast<std::size_t>(assignment[i])] += costs[i];
    }
    return loads;
}

TEST(Plan, AssignmentIsDeterministicAndInRange)
{
    const auto costs = random_costs(500, 3);
    for (int shards : {1, 2, 7, 64, 1000})
    {
        const auto first = assign_shards(costs, shards);
        const auto second = assign_shards(costs, shards);
        EXPECT_EQ(first, second);
        ASSERT_EQ(first.size(), costs.size());
        for (int shard : first)
        {
            EXPECT_GE(shard, 0);
            EXPECT_LT(shard, shards);
        }
    }
}

TEST(Plan, AssignmentIsBalancedByCost)
{
    for (std::uint32_t seed : {1U, 2U, 3U})
    {
        const auto costs = random_costs(400, seed);
        const std::uint64_t total = std::accumulate(costs.begin(), costs.end(), std::uint64_t{0});
        const std::uint64_t largest_item = *std::max_element(costs.begin(), costs.end());
        for (int shards : {2, 3, 8, 32})
        {
            const auto assignment = assign_shards(costs, shards);
            const auto loads = loads_of(costs, assignment, shards);
            const double mean = static_cast<double>(total) / shards;
            const double heaviest =
                static_cast<double>(*std::max_element(loads.begin(), loads.end()));
            // Greedy on the lightest shard: the heaviest exceeds the mean by less than one item,
            // and LPT stays within 4/3 of the optimum (which is at least the mean and the item).
            EXPECT_LE(heaviest, mean + static_cast<double>(largest_item)) << shards;
            EXPECT_LE(heaviest, 4.0 / 3.0 * std::max(mean, static_cast<double>(largest_item)))
                << shards;
            // Better than dealing the buildings out by index, which ignores cost.
            std::vector<int> dealt(costs.size());
            for (std::size_t i = 0; i < costs.size(); ++i)
            {
                dealt[i] = static_cast<int>(i % static_cast<std::size_t>(shards));
            }
            const auto dealt_loads = loads_of(costs, dealt, shards);
            EXPECT_LE(heaviest, static_cast<double>(
                                    *std::max_element(dealt_loads.begin(), dealt_loads.end())));
        }
    }
}

TEST(Plan, EqualCostsAreDealtInIdOrder)
{
    // Ties go by index (the city's id order) onto the lowest of the equally loaded shards.
    const std::vector<std::uint64_t> costs(7, 5);
    const auto assignment = assign_shards(costs, 3);
    for (std::size_t i = 0; i < costs.size(); ++i)
    {
        EXPECT_EQ(assignment[i], static_cast<int>(i % 3)) << i;
    }
}

TEST(Plan, MoreShardsThanBuildingsLeavesTheRestEmpty)
{
    const std::vector<std::uint64_t> costs{9, 4, 7};
    const auto assignment = assign_shards(costs, 5);
    std::vector<int> sorted = assignment;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
        << "each building alone on a shard";
}

TEST(Plan, DefaultShardCountFollowsTheCityAndStaysUnderTheCap)
{
    EXPECT_EQ(default_shard_count(std::vector<std::uint64_t>{}), 1);
    EXPECT_EQ(default_shard_count(std::vector<std::uint64_t>(3, 10)), 1);
    const std::vector<std::uint64_t> ten_targets(10, kFacesPerShard);
    EXPECT_EQ(default_shard_count(ten_targets), 10);
    const std::vector<std::uint64_t> half_targets(10, kFacesPerShard / 2);
    EXPECT_EQ(default_shard_count(half_targets), 5);
    // Never more shards than buildings, never more than the cap.
    EXPECT_EQ(default_shard_count(std::vector<std::uint64_t>{100 * kFacesPerShard}), 1);
    EXPECT_EQ(default_shard_count(std::vector<std::uint64_t>(5000, kFacesPerShard)), kMaxShards);
}

config::RunConfig plan_config(const std::filesystem::path& out)
{
    config::RunConfig config;
    config.input.path = "unused";  // the City is given directly
    config.output.folder = out;
    config.threads = 2;
    return config;
}

std::vector<testing::TestBuilding> planned_buildings()
{
    return {{"a", "T0", synth::Shape::gable},
            {"b", "T0", synth::Shape::flat},
            {"c", "T1", synth::Shape::l_shape}};
}

TEST(Plan, CoversEveryBuildingOnceWithItsCost)
{
    TempDir dir;
    const TestCity city(dir.path(), planned_buildings());
    const auto plan = make_plan(plan_config(dir / "out"), city, "test", 2);
    ASSERT_TRUE(plan.ok()) << plan.status.detail;
    EXPECT_EQ(plan->shards, 2);
    ASSERT_EQ(plan->buildings.size(), city.buildings().size());
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < plan->buildings.size(); ++i)
    {
        EXPECT_EQ(plan->buildings[i].id, city.buildings()[i].id);
        EXPECT_EQ(plan->buildings[i].owner_tile, city.buildings()[i].owner_tile);
        EXPECT_EQ(plan->buildings[i].cost, city.buildings()[i].face_estimate);
        total += plan->buildings[i].cost;
    }
    const auto costs = plan->shard_costs();
    EXPECT_EQ(std::accumulate(costs.begin(), costs.end(), std::uint64_t{0}), total);
    EXPECT_EQ(plan->tool_version, "test");
    EXPECT_EQ(plan->hash, plan_hash(plan->run_id, plan_config(dir / "out")));
}

TEST(Plan, ShardCountComesFromTheArgumentThenTheConfigThenTheCity)
{
    TempDir dir;
    const TestCity city(dir.path(), planned_buildings());
    auto config = plan_config(dir / "out");
    EXPECT_EQ(make_plan(config, city, "test")->shards, 1);  // a tiny city: one shard
    config.shards = 3;
    EXPECT_EQ(make_plan(config, city, "test")->shards, 3);
    EXPECT_EQ(make_plan(config, city, "test", 2)->shards, 2);
    EXPECT_EQ(make_plan(config, city, "test", kMaxShards + 1).status.code, Errc::bad_params);
}

TEST(Plan, HashFollowsParametersInputsAndSelectionOnly)
{
    TempDir dir;
    const TestCity city(dir.path(), planned_buildings());
    const auto base = make_plan(plan_config(dir / "out"), city, "test", 2);
    ASSERT_TRUE(base.ok());

    // Where and how fast it runs do not change the plan.
    auto elsewhere = plan_config(dir / "other-out");
    elsewhere.threads = 1;
    elsewhere.memory_budget_mb = 100.0;
    elsewhere.tile_cache_mb = 8.0;
    EXPECT_EQ(make_plan(elsewhere, city, "test", 2)->hash, base->hash);
    EXPECT_EQ(plan_to_json(*make_plan(elsewhere, city, "test", 2)), plan_to_json(*base));

    auto other_lods = plan_config(dir / "out");
    other_lods.lods = {{LodTarget::Kind::automatic, 0.0}};
    EXPECT_NE(make_plan(other_lods, city, "test", 2)->hash, base->hash);

    auto selected = plan_config(dir / "out");
    selected.select.tiles = {"T0"};
    EXPECT_NE(make_plan(selected, city, "test", 2)->hash, base->hash);

    TempDir other_dir;
    auto changed = planned_buildings();
    changed[1].shape = synth::Shape::hip;  // same ids, other bytes in tile T0
    const TestCity other_city(other_dir.path(), changed);
    EXPECT_NE(make_plan(plan_config(dir / "out"), other_city, "test", 2)->hash, base->hash);
}

TEST(Plan, DocumentRoundTripsAndIsWrittenAtomically)
{
    TempDir dir;
    const TestCity city(dir.path(), planned_buildings());
    const auto plan = make_plan(plan_config(dir / "out"), city, "test", 2);
    ASSERT_TRUE(plan.ok());
    const auto file = plan_file(plan_config(dir / "out"));
    EXPECT_EQ(file, dir / "out" / "plan.json");
    ASSERT_TRUE(write_plan(*plan, file).ok());
    const auto read = read_plan(file);
    ASSERT_TRUE(read.ok()) << read.status.detail;
    EXPECT_EQ(plan_to_json(*read), plan_to_json(*plan));
    EXPECT_EQ(testing::read_text(file), plan_to_json(*plan));
    for (const auto& item : std::filesystem::directory_iterator(dir / "out"))
    {
        EXPECT_EQ(item.path().filename(), "plan.json") << "no temporary file left";
    }
    const auto missing = read_plan(dir / "nowhere" / "plan.json");
    EXPECT_EQ(missing.status.code, Errc::io_error);
    EXPECT_NE(missing.status.detail.find("citylod plan"), std::string::npos);
}

TEST(Plan, MalformedDocumentsAreRefusedNamingTheJsonPath)
{
    TempDir dir;
    const TestCity city(dir.path(), planned_buildings());
    const auto plan = make_plan(plan_config(dir / "out"), city, "test", 2);
    ASSERT_TRUE(plan.ok());
    const auto good = nlohmann::json::parse(plan_to_json(*plan));
    const auto refused = [](const nlohmann::json& document, const std::string& pointer)
    {
        const auto parsed = parse_plan(document.dump(), "p.json");
        EXPECT_EQ(parsed.status.code, Errc::parse_error) << document.dump();
        EXPECT_EQ(parsed.status.detail.rfind("p.json: " + pointer, 0), 0U) << parsed.status.detail;
        EXPECT_EQ(testing::line_count(parsed.status.detail), 1U);
    };
    auto doc = good;
    doc["format"] = "citylod-manifest";
    refused(doc, "/format");
    doc = good;
    doc["shards"] = 0;
    refused(doc, "/shards");
    doc = good;
    doc["shards"] = kMaxShards + 1;
    refused(doc, "/shards");
    doc = good;
    doc["buildings"][1]["shard"] = 2;
    refused(doc, "/buildings/1/shard");
    doc = good;
    doc["buildings"][0]["cost"] = -1;
    refused(doc, "/buildings/0/cost");
    doc = good;
    std::swap(doc["buildings"][0], doc["buildings"][1]);
    refused(doc, "/buildings/1/id");
    doc = good;
    doc["hash"] = "abc";
    refused(doc, "/hash");
    EXPECT_EQ(parse_plan("{", "p.json").status.code, Errc::parse_error);
}

}  // namespace
}  // namespace citylod::scheduler
