// citylod merge [CONFIG] [flags]: OUT/manifest.json from the shard records (tiles reassembled when
// the config asks), the same as a local run's apart from timing. Exit 3 naming the shards when
// some are missing (nothing written), 1 when buildings failed (manifest written, as run does).

#include <spdlog/spdlog.h>

#include "citylod/config/load.h"
#include "citylod/scheduler/shard.h"

#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct MergeOptions
{
    RunFlags flags;
};

int run_merge(MergeOptions& options)
{
    const auto config = options.flags.load_or_log(/*for_run=*/true);
    if (!config)
    {
        return kExitUsage;
    }
    std::string source;
    auto plan = load_plan(*config, &source);
    if (!plan)
    {
        return report_failure(plan.status);
    }
    auto city = open_city(*config);
    if (!city)
    {
        return report_failure(city.status);
    }
    auto merged = scheduler::merge_shards(*config, **city, *plan, source, tool_version());
    if (!merged)
    {
        return report_failure(merged.status);
    }
    if (!merged->incomplete.empty())
    {
        spdlog::error("shards not done: {} (resubmit them: --array={}); nothing written",
                      scheduler::array_syntax(merged->incomplete),
                      scheduler::array_syntax(merged->incomplete));
        return kExitIncomplete;
    }
    spdlog::info("{} shards merged: {} buildings, {} ok, {} failed, {} tiles reassembled",
                 plan->shards, merged->buildings, merged->ok, merged->failed, merged->tiles);
    spdlog::info("manifest: {}", merged->manifest.string());
    return merged->failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace

void add_merge_command(CLI::App& app)
{
    auto options = std::make_shared<MergeOptions>();
    CLI::App* command = app.add_subcommand(
        "merge",
        "Write OUT/manifest.json from the shard records of a cluster run, tiles reassembled "
        "(same config file and/or flags as run)");
    options->flags.add_to(*command);
    set_action(*command, options, run_merge);
}

}  // namespace citylod::cli
