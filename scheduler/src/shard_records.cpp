// Reading the shard records back: which shards are done (`citylod status`), and the manifest of
// the whole city from them (`citylod merge`).

#include <chrono>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/manifest.h"
#include "citylod/scheduler/shard.h"
#include "citylod/scheduler/threads.h"

#include "detail/city_outputs.h"
#include "detail/identity.h"
#include "detail/manifest_document.h"
#include "detail/plan_check.h"
#include "detail/tile_assembly.h"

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
    std::string thread_error;
    const std::optional<int> threads = resolve_thread_count(config.threads, &thread_error);
    if (!threads)
    {
        return Status::error(Errc::bad_params, thread_error);
    }
    tbb::task_arena arena(*threads);
    auto identity = arena.execute(
        [&] { return detail::compute_identity(config, city, config.metrics, tool_version); });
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
        }
    }
    if (!summary.incomplete.empty())
    {
        return summary;
    }
    auto merged = merge_manifests(records);
    if (!merged)
    {
        return merged.status;
    }
    OrderedJson document = OrderedJson::parse(*merged);
    std::map<std::string, OrderedJson> by_id;
    for (auto& entry : document["buildings"])
    {
        // The id first: json's assignment takes its operand by value, moved before the key.
        std::string id = entry["id"].get<std::string>();
        by_id[id] = std::move(entry);
    }
    // In the city's order, as a local run hands them to the tile assembly.
    std::vector<OrderedJson> entries;
    for (const tiler::BuildingRef& building : city.buildings())
    {
        entries.push_back(std::move(by_id[building.id]));
    }
    std::vector<OrderedJson> tiles;
    const auto tiles_start = std::chrono::steady_clock::now();
    if (config.output.tiles && !config.select.bbox)
    {
        auto assembled =
            arena.execute([&] { return detail::assemble_tiles(config, city, out_dir, entries); });
        if (!assembled)
        {
            return assembled.status;
        }
        tiles = std::move(*assembled);
    }
    const auto seconds = [](auto from)
    { return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count(); };
    OrderedJson timing = document["timing"];
    timing["tiles_s"] = seconds(tiles_start);
    timing["merge_s"] = seconds(start);
    OrderedJson manifest =
        detail::assemble_manifest(document, std::move(entries), std::move(tiles), timing);
    // The whole-city outputs a local run writes after its buildings, from the same manifest
    // (a local run over a selection writes none).
    if (!config.select.bbox && config.select.tiles.empty())
    {
        const auto outputs_start = std::chrono::steady_clock::now();
        if (Status written = detail::write_city_outputs(manifest, out_dir, config); !written)
        {
            return written;
        }
        manifest["timing"]["outputs_s"] = seconds(outputs_start);
    }
    summary.buildings = manifest["summary"]["buildings"].get<std::size_t>();
    summary.ok = manifest["summary"]["ok"].get<std::size_t>();
    summary.failed = manifest["summary"]["failed"].get<std::size_t>();
    summary.tiles = manifest["summary"]["tiles"].get<std::size_t>();
    summary.manifest = out_dir / "manifest.json";
    if (Status written = write_file_atomic(summary.manifest, detail::dump_manifest(manifest));
        !written)
    {
        return written;
    }
    return summary;
}

}  // namespace citylod::scheduler
