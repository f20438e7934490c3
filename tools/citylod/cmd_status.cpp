// citylod status [CONFIG] [flags]: the shards of the plan that are not done, in Slurm --array
// syntax on stdout ("2,7,40-43"), so `sbatch --array=$(citylod status city.json)` resubmits
// exactly those. Exit 0 when every shard is done, 3 otherwise.

#include <cstdio>

#include <spdlog/spdlog.h>

#include "citylod/scheduler/shard.h"

#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct StatusOptions
{
    RunFlags flags;
};

int run_status(StatusOptions& options)
{
    // Only the output folder is needed: status reads the plan and the records, never the inputs.
    int exit_code = kExitOk;
    const auto inputs = open_cluster_inputs(options.flags, {.plan = true}, &exit_code);
    if (!inputs)
    {
        return exit_code;
    }
    const scheduler::Plan& plan = inputs->plan;
    const auto reports =
        scheduler::shard_status(plan, inputs->config.resolve(inputs->config.output.folder));
    std::size_t counts[4] = {0, 0, 0, 0};
    for (const scheduler::ShardReport& report : reports)
    {
        ++counts[static_cast<std::size_t>(report.state)];
        if (report.state == scheduler::ShardState::failed)
        {
            spdlog::warn("shard {}: {} failed buildings (a re-run retries only those)",
                         report.index, report.failed_buildings);
        }
        else if (report.state == scheduler::ShardState::stale)
        {
            spdlog::warn("shard {}: {}", report.index, report.detail);
        }
    }
    const std::vector<int> incomplete = scheduler::incomplete_shards(reports);
    spdlog::info("{} shards: {} done, {} failed, {} missing, {} stale", plan.shards, counts[0],
                 counts[1], counts[2], counts[3]);
    if (incomplete.empty())
    {
        return kExitOk;
    }
    std::printf("%s\n", scheduler::array_syntax(incomplete).c_str());
    return kExitIncomplete;
}

}  // namespace

void add_status_command(CLI::App& app)
{
    auto options = std::make_shared<StatusOptions>();
    CLI::App* command = app.add_subcommand(
        "status",
        "Print the shards of the plan that are missing or failed, in Slurm --array syntax; exit "
        "0 when all are done, 3 otherwise (same config file and/or flags as run)");
    options->flags.add_to(*command);
    set_action(*command, options, run_status);
}

}  // namespace citylod::cli
