// citylod merge [CONFIG] [flags]: OUT/manifest.json from the shard records (tiles reassembled when
// the config asks), the same as a local run's apart from timing. Exit 3 naming the shards when
// some are missing (nothing written), 1 when buildings failed (manifest written, as run does).
// With --jobs it merges per-tile and bbox job folders instead (merge_jobs.cpp).

#include <spdlog/spdlog.h>

#include "citylod/config/load.h"
#include "citylod/scheduler/shard.h"

#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "merge_jobs.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct MergeOptions
{
    RunFlags flags;
    std::vector<std::string> jobs;
};

int run_merge(MergeOptions& options)
{
    int exit_code = kExitOk;
    const auto inputs =
        open_cluster_inputs(options.flags, {.plan = true, .city = true}, &exit_code);
    if (!inputs)
    {
        return exit_code;
    }
    const scheduler::Plan& plan = inputs->plan;
    auto merged = scheduler::merge_shards(inputs->config, *inputs->city, plan, inputs->plan_source,
                                          tool_version());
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
                 plan.shards, merged->buildings, merged->ok, merged->failed, merged->tiles);
    spdlog::info("manifest: {}", merged->manifest.string());
    return merged->failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace

void add_merge_command(CLI::App& app)
{
    auto options = std::make_shared<MergeOptions>();
    CLI::App* command = app.add_subcommand(
        "merge",
        "Write OUT/manifest.json from the shard records of a cluster run, or from the folders of "
        "per-tile/bbox jobs (--jobs), tiles reassembled (same config file and/or flags as run)");
    options->flags.add_to(*command);
    command->add_option("--jobs", options->jobs,
                        "Folders of `citylod run --tiles`/`--bbox` jobs of this config that "
                        "together cover the city: merged into OUT instead of a plan's shards "
                        "(citylod merge city.json --jobs DIR... [--out DIR])");
    set_action(
        *command, options,
        [](MergeOptions& given)
        { return given.jobs.empty() ? run_merge(given) : run_job_merge(given.flags, given.jobs); });
}

}  // namespace citylod::cli
