// citylod plan [CONFIG] [flags] [--shards N]: the deterministic plan of a cluster run,
// OUT/plan.json (docs/cluster.md); prints N on stdout for `sbatch --array=0-$((N-1))`.

#include <algorithm>
#include <cstdio>
#include <numeric>

#include <spdlog/spdlog.h>

#include "citylod/config/load.h"
#include "citylod/scheduler/plan.h"

#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct PlanOptions
{
    RunFlags flags;
    int shards = 0;
};

int run_plan(PlanOptions& options)
{
    int exit_code = kExitOk;
    const auto inputs = open_cluster_inputs(options.flags, {.city = true}, &exit_code);
    if (!inputs)
    {
        return exit_code;
    }
    auto plan = scheduler::make_plan(inputs->config, *inputs->city, tool_version(), options.shards);
    if (!plan)
    {
        return report_failure(plan.status);
    }
    const auto file = scheduler::plan_file(inputs->config);
    if (Status written = scheduler::write_plan(*plan, file); !written)
    {
        return report_failure(written);
    }
    const std::vector<std::uint64_t> costs = plan->shard_costs();
    const std::uint64_t total = std::accumulate(costs.begin(), costs.end(), std::uint64_t{0});
    const std::uint64_t largest = costs.empty() ? 0 : *std::max_element(costs.begin(), costs.end());
    spdlog::info("{}: {} buildings in {} shards, {} input faces, largest shard {:.2f}x the mean",
                 file.string(), plan->buildings.size(), plan->shards, total,
                 total == 0
                     ? 1.0
                     : static_cast<double>(largest) * plan->shards / static_cast<double>(total));
    std::printf("%d\n", plan->shards);
    return kExitOk;
}

}  // namespace

void add_plan_command(CLI::App& app)
{
    auto options = std::make_shared<PlanOptions>();
    CLI::App* command = app.add_subcommand(
        "plan",
        "Plan a cluster run: every building with its cost and its shard, balanced, in "
        "OUT/plan.json; prints the number of shards (same config file and/or flags as run)");
    options->flags.add_to(*command);
    command
        ->add_option("--shards", options->shards,
                     "Number of shards (default: config \"shards\", else sized from the city)")
        ->check(CLI::Range(1, scheduler::kMaxShards));
    set_action(*command, options, run_plan);
}

}  // namespace citylod::cli
