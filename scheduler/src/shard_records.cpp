// Reading the shard records back: which shards are done (`citylod status`), and the manifest of
// the whole city from them (`citylod merge`).

#include <chrono>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/scheduler/manifest.h"
#include "citylod/scheduler/shard.h"

#include "detail/identity_arena.h"
#include "detail/merge_output.h"
#include "detail/plan_check.h"

namespace citylod::scheduler
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

struct Record
{
    ShardReport report;
    std::string text;  //!< the record's bytes when it belongs to the plan
};

// The record of shard \p index, judged against the plan: its run id, tool version and exactly the
// buildings the plan gives the shard, in order.
Record read_record(const Plan& plan, const std::filesystem::path& out_dir, int index)
{
    Record record;
    record.report.index = index;
    const std::filesystem::path file = out_dir / shard_record_name(index, plan.shards);
    std::error_code error;
    if (!std::filesystem::is_regular_file(file, error))
    {
        record.report.state = ShardState::missing;
        return record;
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const auto stale = [&](const std::string& why)
    {
        record.report.state = ShardState::stale;
        record.report.detail = file.filename().string() + ": " + why;
        return record;
    };
    const OrderedJson document = OrderedJson::parse(bytes.str(), nullptr, false);
    if (document.is_discarded() || !document.is_object() ||
        document.value("format", "") != std::string(kManifestFormat) ||
        !document.contains("buildings") || !document["buildings"].is_array())
    {
        return stale("not a shard record");
    }
    if (document.value("run_id", "") != plan.run_id)
    {
        return stale("run id differs from the plan's");
    }
    if (document.value("tool_version", "") != plan.tool_version)
    {
        return stale("made by citylod " + document.value("tool_version", "?") + ", the plan by " +
                     plan.tool_version);
    }
    const auto& entries = document["buildings"];
    std::size_t at = 0;
    for (const PlanBuilding& building : plan.buildings)
    {
        if (building.shard != index)
        {
            continue;
        }
        if (at >= entries.size() || !entries[at].is_object() ||
            entries[at].value("id", "") != building.id)
        {
            return stale("buildings differ from the plan's for this shard");
        }
        record.report.failed_buildings += entries[at].value("status", "") == "ok" ? 0U : 1U;
        ++at;
    }
    if (at != entries.size())
    {
        return stale("buildings differ from the plan's for this shard");
    }
    record.report.state =
        record.report.failed_buildings > 0 ? ShardState::failed : ShardState::done;
    record.text = bytes.str();
    return record;
}

}  // namespace

const char* to_string(ShardState state)
{
    switch (state)
    {
        case ShardState::done:
            return "done";
        case ShardState::failed:
            return "failed";
        case ShardState::missing:
            return "missing";
        case ShardState::stale:
            return "stale";
    }
    return "unknown";
}

std::vector<ShardReport> shard_status(const Plan& plan, const std::filesystem::path& out_dir)
{
    std::vector<ShardReport> reports;
    for (int index = 0; index < plan.shards; ++index)
    {
        reports.push_back(read_record(plan, out_dir, index).report);
    }
    return reports;
}

std::vector<int> incomplete_shards(std::span<const ShardReport> reports)
{
    std::vector<int> indices;
    for (const ShardReport& report : reports)
    {
        if (report.state != ShardState::done)
        {
            indices.push_back(report.index);
        }
    }
    return indices;
}

Result<MergeSummary> merge_shards(const config::RunConfig& config, const tiler::City& city,
                                  const Plan& plan, const std::string& plan_source,
                                  const std::string& tool_version)
{
    const auto start = std::chrono::steady_clock::now();
    if (Status status = detail::check_plan_city(plan, plan_source, city, tool_version); !status)
    {
        return status;
    }
    tbb::task_arena arena;
    auto identity =
        detail::compute_identity_in_arena(arena, config, city, config.metrics, tool_version);
    if (!identity)
    {
        return identity.status;
    }
    if (Status status = detail::check_plan_hash(plan, plan_source, identity->run_id, config);
        !status)
    {
        return status;
    }

    const std::filesystem::path out_dir = config.resolve(config.output.folder);
    MergeSummary summary;
    std::vector<std::string> records;
    std::vector<std::string> names;
    for (int index = 0; index < plan.shards; ++index)
    {
        Record record = read_record(plan, out_dir, index);
        if (record.report.state == ShardState::missing || record.report.state == ShardState::stale)
        {
            summary.incomplete.push_back(index);
        }
        else
        {
            records.push_back(std::move(record.text));
            names.push_back((out_dir / shard_record_name(index, plan.shards)).string());
        }
    }
    if (!summary.incomplete.empty())
    {
        return summary;
    }
    auto merged = merge_manifests(records, names);
    if (!merged)
    {
        return merged.status;
    }
    return detail::write_merged_outputs(config, city, arena, out_dir, OrderedJson::parse(*merged),
                                        start);
}

}  // namespace citylod::scheduler
