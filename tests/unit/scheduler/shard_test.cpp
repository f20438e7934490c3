// Cluster shards over an in-test City: `--shard` parsing and the index variables of Slurm,
// Kubernetes and AWS Batch, refusal of a wrong N or a foreign plan, and the shards' records
// merging into the manifest of a local run, with resume after a lost shard.

#include "citylod/scheduler/shard.h"

#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/scheduler/manifest.h"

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

EnvLookup environment(std::map<std::string, std::string> variables)
{
    auto shared = std::make_shared<std::map<std::string, std::string>>(std::move(variables));
    return [shared](const char* name) -> const char*
    {
        const auto found = shared->find(name);
        return found == shared->end() ? nullptr : found->second.c_str();
    };
}

Plan plan_of(int shards)
{
    Plan plan;
    plan.shards = shards;
    return plan;
}

TEST(Shard, ParsesIndexOverCountAndAuto)
{
    const auto explicit_shard = parse_shard_request("3/8");
    ASSERT_TRUE(explicit_shard.ok());
    EXPECT_FALSE(explicit_shard->automatic);
    EXPECT_EQ(explicit_shard->index, 3);
    EXPECT_EQ(explicit_shard->count, 8);
    EXPECT_TRUE(parse_shard_request("auto")->automatic);
    for (const char* bad :
         {"8/8", "3", "x/8", "-1/8", "3/0", "3/1001", "3/8/1", " 3/8", "", "Auto"})
    {
        const auto parsed = parse_shard_request(bad);
        EXPECT_EQ(parsed.status.code, Errc::bad_params) << bad;
        EXPECT_EQ(parsed.status.detail.rfind("--shard '", 0), 0U) << parsed.status.detail;
        EXPECT_EQ(testing::line_count(parsed.status.detail), 1U);
    }
}

TEST(Shard, AutoTakesTheIndexFromEachJobArrayVariable)
{
    for (const char* variable : kShardIndexVariables)
    {
        const auto index = resolve_shard(*parse_shard_request("auto"), plan_of(8), "plan.json",
                                         environment({{variable, "5"}}));
        ASSERT_TRUE(index.ok()) << variable << ": " << index.status.detail;
        EXPECT_EQ(*index, 5) << variable;
    }
    // Slurm's first: a Slurm job that also carries another engine's variable is a Slurm task.
    EXPECT_EQ(*shard_index_from_environment(
                  environment({{"AWS_BATCH_JOB_ARRAY_INDEX", "1"}, {"SLURM_ARRAY_TASK_ID", "2"}})),
              2);
    EXPECT_EQ(*shard_index_from_environment(
                  environment({{"AWS_BATCH_JOB_ARRAY_INDEX", "1"}, {"JOB_COMPLETION_INDEX", "4"}})),
              4);
}

TEST(Shard, TheCountNeverComesFromTheScheduler)
{
    // A re-run of shards 2 and 7 only: Slurm says COUNT=2, the plan says 8.
    const auto index = resolve_shard(*parse_shard_request("auto"), plan_of(8), "plan.json",
                                     environment({{"SLURM_ARRAY_TASK_ID", "7"},
                                                  {"SLURM_ARRAY_TASK_COUNT", "2"},
                                                  {"SLURM_ARRAY_TASK_MAX", "7"},
                                                  {"AWS_BATCH_JOB_ARRAY_SIZE", "2"}}));
    ASSERT_TRUE(index.ok()) << index.status.detail;
    EXPECT_EQ(*index, 7);
}

TEST(Shard, AutoWithoutOrWithABadIndexIsRefused)
{
    const auto none = shard_index_from_environment(environment({}));
    EXPECT_EQ(none.status.code, Errc::bad_params);
    for (const char* variable : kShardIndexVariables)
    {
        EXPECT_NE(none.status.detail.find(variable), std::string::npos) << none.status.detail;
    }
    const auto garbage =
        shard_index_from_environment(environment({{"JOB_COMPLETION_INDEX", "1\n2"}}));
    EXPECT_EQ(garbage.status.code, Errc::bad_params);
    EXPECT_NE(garbage.status.detail.find("JOB_COMPLETION_INDEX"), std::string::npos);
    EXPECT_EQ(testing::line_count(garbage.status.detail), 1U);
    const auto beyond = resolve_shard(*parse_shard_request("auto"), plan_of(4), "out/plan.json",
                                      environment({{"SLURM_ARRAY_TASK_ID", "4"}}));
    EXPECT_EQ(beyond.status.code, Errc::bad_params);
    EXPECT_NE(beyond.status.detail.find("out/plan.json"), std::string::npos);
    EXPECT_NE(beyond.status.detail.find("0-3"), std::string::npos) << beyond.status.detail;
}

TEST(Shard, AWrongShardCountIsRefused)
{
    const auto refused =
        resolve_shard(*parse_shard_request("3/8"), plan_of(4), "out/plan.json", environment({}));
    EXPECT_EQ(refused.status.code, Errc::bad_params);
    EXPECT_NE(refused.status.detail.find("out/plan.json has 4 shards"), std::string::npos)
        << refused.status.detail;
    EXPECT_EQ(testing::line_count(refused.status.detail), 1U);
    EXPECT_EQ(*resolve_shard(*parse_shard_request("3/4"), plan_of(4), "p", environment({})), 3);
}

TEST(Shard, ArraySyntaxJoinsRunsIntoRanges)
{
    EXPECT_EQ(array_syntax(std::vector<int>{}), "");
    EXPECT_EQ(array_syntax(std::vector<int>{5}), "5");
    EXPECT_EQ(array_syntax(std::vector<int>{2, 7, 40, 41, 42, 43}), "2,7,40-43");
    EXPECT_EQ(array_syntax(std::vector<int>{0, 1, 3, 4, 9}), "0-1,3-4,9");
}

// --- shards over a real (in-test) city ---

std::vector<TestBuilding> five_buildings()
{
    return {{"b1", "T0", synth::Shape::gable},
            {"b2", "T0", synth::Shape::flat},
            {"b3", "T1", synth::Shape::hip},
            {"b4", "T1", synth::Shape::l_shape},
            {"b5", "T1", synth::Shape::gable}};
}

std::string stripped(const std::filesystem::path& manifest)
{
    auto text = without_timing(testing::read_text(manifest));
    EXPECT_TRUE(text.ok()) << manifest;
    return text.ok() ? *text : std::string();
}

// Building, tile and report files (relative path -> bytes): not the plan, journals, records,
// manifest or the report's timings.
std::map<std::string, std::string> result_files(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const std::string relative = std::filesystem::relative(item.path(), folder).string();
        if (item.is_regular_file() &&
            (relative.rfind("buildings/", 0) == 0 || relative.rfind("tiles/", 0) == 0 ||
             relative.rfind("failed/", 0) == 0 || relative == "report.html" ||
             (relative.rfind("report_files/", 0) == 0 && relative != "report_files/timing.js")))
        {
            files[relative] = testing::read_text(item.path());
        }
    }
    return files;
}

std::set<std::string> ids_in(const std::filesystem::path& record)
{
    std::set<std::string> ids;
    const json document = json::parse(testing::read_text(record));
    for (const auto& building : document["buildings"])
    {
        ids.insert(building["id"].get<std::string>());
    }
    return ids;
}

TEST(Shard, ShardsAreDisjointCoverTheCityAndMergeIntoTheLocalManifest)
{
    TempDir dir;
    const TestCity city(dir.path(), five_buildings(), TestCity::local_georeference(), true);
    ASSERT_TRUE(run_city(small_config(dir / "local"), city, quiet_context()).ok());

    const auto config = small_config(dir / "cluster");
    const auto plan = make_plan(config, city, "test", 3);
    ASSERT_TRUE(plan.ok()) << plan.status.detail;
    ASSERT_TRUE(write_plan(*plan, plan_file(config)).ok());
    const std::string source = plan_file(config).string();
    const auto out = config.resolve(config.output.folder);
    EXPECT_EQ(incomplete_shards(shard_status(*plan, out)), (std::vector<int>{0, 1, 2}));

    std::set<std::string> seen;
    std::size_t listed = 0;
    for (int index : {2, 0, 1})
    {
        const auto summary = run_shard(config, city, *plan, index, source, quiet_context());
        ASSERT_TRUE(summary.ok()) << summary.status.detail;
        const auto record = out / shard_record_name(index, 3);
        ASSERT_TRUE(std::filesystem::exists(record));
        EXPECT_TRUE(std::filesystem::exists(out / shard_journal_name(index, 3)));
        const auto ids = ids_in(record);
        for (const auto& building : plan->buildings)
        {
            EXPECT_EQ(ids.count(building.id), building.shard == index ? 1U : 0U) << building.id;
        }
        listed += ids.size();
        seen.insert(ids.begin(), ids.end());
        if (index == 2)
        {
            // Merging before every shard is done writes nothing and names the rest.
            const auto early = merge_shards(config, city, *plan, source, "test");
            ASSERT_TRUE(early.ok()) << early.status.detail;
            EXPECT_EQ(early->incomplete, (std::vector<int>{0, 1}));
            EXPECT_FALSE(std::filesystem::exists(out / "manifest.json"));
        }
    }
    EXPECT_EQ(listed, city.buildings().size()) << "disjoint";
    EXPECT_EQ(seen.size(), city.buildings().size()) << "covering";
    EXPECT_TRUE(incomplete_shards(shard_status(*plan, out)).empty());

    const auto merged = merge_shards(config, city, *plan, source, "test");
    ASSERT_TRUE(merged.ok()) << merged.status.detail;
    EXPECT_TRUE(merged->incomplete.empty());
    EXPECT_EQ(merged->buildings, 5U);
    EXPECT_EQ(merged->tiles, 2U);
    EXPECT_EQ(stripped(out / "manifest.json"), stripped(dir / "local" / "manifest.json"));
    const auto merged_files = result_files(out);
    EXPECT_EQ(merged_files, result_files(dir / "local"));
    // The report's 3D view of every building, input included, is part of what the merge makes.
    for (const auto& building : plan->buildings)
    {
        const std::string script = "report_files/buildings/" + building.id + ".js";
        ASSERT_EQ(merged_files.count(script), 1U) << script;
        EXPECT_NE(merged_files.at(script).find("\"input\":{"), std::string::npos) << script;
        EXPECT_EQ(merged_files.count("buildings/" + building.id + "/input_view.json"), 1U);
    }
}

TEST(Shard, ARecordDependsOnlyOnThePlanAndTheIndex)
{
    TempDir dir;
    const TestCity city(dir.path(), five_buildings());
    const auto one = small_config(dir / "one", 1);
    const auto two = small_config(dir / "two", 2);
    const auto plan = make_plan(one, city, "test", 2);
    ASSERT_TRUE(plan.ok());
    ASSERT_TRUE(run_shard(one, city, *plan, 1, "p", quiet_context()).ok());
    ASSERT_TRUE(run_shard(two, city, *plan, 1, "p", quiet_context()).ok());
    EXPECT_EQ(stripped(dir / "one" / shard_record_name(1, 2)),
              stripped(dir / "two" / shard_record_name(1, 2)));
    EXPECT_EQ(result_files(dir / "one"), result_files(dir / "two"));
}

TEST(Shard, ARerunAfterALostShardRecomputesOnlyWhatIsGone)
{
    TempDir dir;
    const TestCity city(dir.path(), five_buildings());
    const auto config = small_config(dir / "out");
    const auto plan = make_plan(config, city, "test", 2);
    ASSERT_TRUE(plan.ok());
    for (int index = 0; index < 2; ++index)
    {
        ASSERT_TRUE(run_shard(config, city, *plan, index, "p", quiet_context()).ok());
    }
    const auto out = dir / "out";
    const auto before = stripped(out / shard_record_name(0, 2));
    std::vector<std::string> shard0;
    for (const auto& building : plan->buildings)
    {
        if (building.shard == 0)
        {
            shard0.push_back(building.id);
        }
    }
    ASSERT_GE(shard0.size(), 2U);
    // Lose shard 0's record and one of its buildings.
    std::filesystem::remove(out / shard_record_name(0, 2));
    std::filesystem::remove_all(out / "buildings" / shard0[0]);
    EXPECT_EQ(incomplete_shards(shard_status(*plan, out)), (std::vector<int>{0}));

    std::map<std::string, int> loads;
    for (const auto& building : city.buildings())
    {
        loads[building.id] = city.loads_of(building.id);
    }
    const auto summary = run_shard(config, city, *plan, 0, "p", quiet_context());
    ASSERT_TRUE(summary.ok()) << summary.status.detail;
    EXPECT_EQ(summary->resumed, shard0.size() - 1);
    for (const auto& building : city.buildings())
    {
        const int expected = loads[building.id] + (building.id == shard0[0] ? 1 : 0);
        EXPECT_EQ(city.loads_of(building.id), expected) << building.id;
    }
    EXPECT_EQ(stripped(out / shard_record_name(0, 2)), before);
    EXPECT_TRUE(incomplete_shards(shard_status(*plan, out)).empty());
}

TEST(Shard, AForeignPlanIsRefusedBeforeAnythingIsWritten)
{
    TempDir dir;
    const TestCity city(dir.path(), five_buildings());
    const auto config = small_config(dir / "out");
    const auto plan = make_plan(config, city, "test", 2);
    ASSERT_TRUE(plan.ok());
    const auto nothing_written = [&]
    {
        EXPECT_FALSE(std::filesystem::exists(dir / "out" / "shards"));
        EXPECT_FALSE(std::filesystem::exists(dir / "out" / shard_journal_name(0, 2)));
        EXPECT_FALSE(std::filesystem::exists(dir / "out" / "buildings"));
    };

    // Other parameters than the plan's (here: another LOD chain).
    auto other = config;
    other.lods = {{LodTarget::Kind::automatic, 0.0}};
    const auto hash = run_shard(other, city, *plan, 0, "out/plan.json", quiet_context());
    EXPECT_EQ(hash.status.code, Errc::bad_params);
    EXPECT_NE(hash.status.detail.find("out/plan.json: plan hash"), std::string::npos)
        << hash.status.detail;
    EXPECT_EQ(testing::line_count(hash.status.detail), 1U);
    nothing_written();

    // A plan edited by hand.
    auto edited = *plan;
    edited.hash[0] = edited.hash[0] == '0' ? '1' : '0';
    EXPECT_EQ(run_shard(config, city, edited, 0, "p", quiet_context()).status.code,
              Errc::bad_params);
    nothing_written();

    // Another tool version.
    RunContext newer = quiet_context();
    newer.tool_version = "test2";
    const auto version = run_shard(config, city, *plan, 0, "p", newer);
    EXPECT_EQ(version.status.code, Errc::bad_params);
    EXPECT_NE(version.status.detail.find("test2"), std::string::npos);
    nothing_written();

    // A plan of another city.
    TempDir other_dir;
    const TestCity smaller(other_dir.path(), {{"b1"}, {"b2"}});
    EXPECT_EQ(run_shard(config, smaller, *plan, 0, "p", quiet_context()).status.code,
              Errc::bad_params);
    nothing_written();
}

TEST(Shard, StatusMarksStaleAndFailedRecords)
{
    TempDir dir;
    const TestCity city(dir.path(),
                        {{"b1"},
                         {"b2", "T0", synth::Shape::flat, testing::Sabotage::load_error},
                         {"b3", "T1", synth::Shape::hip}});
    const auto config = small_config(dir / "out");
    const auto plan = make_plan(config, city, "test", 3);
    ASSERT_TRUE(plan.ok());
    for (int index = 0; index < 3; ++index)
    {
        ASSERT_TRUE(run_shard(config, city, *plan, index, "p", quiet_context()).ok());
    }
    const auto out = dir / "out";
    int broken_shard = -1;
    for (const auto& building : plan->buildings)
    {
        broken_shard = building.id == "b2" ? building.shard : broken_shard;
    }
    const int swapped = (broken_shard + 1) % 3;
    const int other = (broken_shard + 2) % 3;
    // A record under another shard's name does not count for it.
    std::filesystem::copy_file(out / shard_record_name(other, 3),
                               out / shard_record_name(swapped, 3),
                               std::filesystem::copy_options::overwrite_existing);
    const auto reports = shard_status(*plan, out);
    EXPECT_EQ(reports[static_cast<std::size_t>(broken_shard)].state, ShardState::failed);
    EXPECT_EQ(reports[static_cast<std::size_t>(broken_shard)].failed_buildings, 1U);
    EXPECT_EQ(reports[static_cast<std::size_t>(swapped)].state, ShardState::stale);
    EXPECT_EQ(reports[static_cast<std::size_t>(other)].state, ShardState::done);
    std::vector<int> expected{broken_shard, swapped};
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(incomplete_shards(reports), expected);
    // The merge takes a failed shard (its buildings are listed as failed, as in a local run) but
    // not a stale one.
    const auto merged = merge_shards(config, city, *plan, "p", "test");
    ASSERT_TRUE(merged.ok());
    EXPECT_EQ(merged->incomplete, (std::vector<int>{swapped}));
}

}  // namespace
}  // namespace citylod::scheduler
