// citylod run [CONFIG] [flags] [--shard I/N|auto]: the whole city, building by building, into LOD
// files and manifest.json (docs/config.md, docs/manifest.md); or one shard of a cluster run's plan
// (docs/cluster.md).

#include <cstdlib>

#include <spdlog/spdlog.h>

#include "citylod/scheduler/run.h"
#include "citylod/scheduler/shard.h"

#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct RunOptions
{
    RunFlags flags;
    std::string progress = "auto";
    std::string shard;
};

// One shard of the plan in the output folder; the index is resolved before the city is opened,
// so a wrong --shard fails at once.
Result<scheduler::RunSummary> run_one_shard(const config::RunConfig& config,
                                            const std::string& shard,
                                            const scheduler::RunContext& context, int* exit_code)
{
    *exit_code = kExitUsage;
    auto request = scheduler::parse_shard_request(shard);
    if (!request)
    {
        return request.status;
    }
    std::string source;
    auto plan = load_plan(config, &source);
    if (!plan)
    {
        *exit_code = kExitFailure;
        return plan.status;
    }
    auto index = scheduler::resolve_shard(*request, *plan, source,
                                          [](const char* name) { return std::getenv(name); });
    if (!index)
    {
        return index.status;
    }
    *exit_code = kExitFailure;
    spdlog::info("shard {} of {} ({})", *index, plan->shards, source);
    auto city = scheduler::open_city(config);
    if (!city)
    {
        return city.status;
    }
    return scheduler::run_shard(config, **city, *plan, *index, source, context);
}

constexpr std::size_t kFailuresListed = 20;

int run_run(RunOptions& options)
{
    const auto config = options.flags.load_or_log(/*for_run=*/true);
    if (!config)
    {
        return kExitUsage;
    }
    scheduler::RunContext context;
    context.tool_version = tool_version();
    context.progress = options.progress == "bar"    ? scheduler::ProgressMode::bar
                       : options.progress == "log"  ? scheduler::ProgressMode::log
                       : options.progress == "none" ? scheduler::ProgressMode::none
                                                    : scheduler::ProgressMode::automatic;
    int shard_exit = kExitFailure;
    auto summary = options.shard.empty()
                       ? scheduler::run(*config, context)
                       : run_one_shard(*config, options.shard, context, &shard_exit);
    if (!summary)
    {
        report_failure(summary.status);
        return options.shard.empty() ? kExitFailure : shard_exit;
    }
    spdlog::info(
        "{} buildings: {} ok, {} failed ({} with the Garland-Heckbert fallback, {} resumed), "
        "{} tiles reassembled, {:.1f} s",
        summary->buildings, summary->ok, summary->failed, summary->fallbacks, summary->resumed,
        summary->tiles, summary->seconds);
    spdlog::info("{}: {}", options.shard.empty() ? "manifest" : "shard record",
                 summary->manifest.string());
    if (summary->failed == 0)
    {
        return kExitOk;
    }
    for (std::size_t i = 0; i < summary->failures.size() && i < kFailuresListed; ++i)
    {
        spdlog::error("building {}: {}", summary->failures[i].id, summary->failures[i].error);
    }
    if (summary->failures.size() > kFailuresListed)
    {
        spdlog::error("... and {} more failed buildings (see the manifest)",
                      summary->failures.size() - kFailuresListed);
    }
    spdlog::error("{} of {} buildings failed; their inputs are in {}", summary->failed,
                  summary->buildings, (summary->manifest.parent_path() / "failed").string());
    return kExitFailure;
}

}  // namespace

void add_run_command(CLI::App& app)
{
    auto options = std::make_shared<RunOptions>();
    CLI::App* command = app.add_subcommand(
        "run",
        "Simplify a whole city: every building into its LOD chain, in parallel, resumable, with "
        "manifest.json (config file and/or flags; each flag overrides one config field)");
    options->flags.add_to(*command);
    command
        ->add_option("--progress", options->progress,
                     "auto (a bar on a terminal, log lines otherwise), bar, log or none")
        ->check(CLI::IsMember({"auto", "bar", "log", "none"}));
    command->add_option("--shard", options->shard,
                        "Run only shard I of the plan's N (I/N), or auto: I from "
                        "SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX or AWS_BATCH_JOB_ARRAY_INDEX; "
                        "needs OUT/plan.json (citylod plan)");
    set_action(*command, options, run_run);
}

}  // namespace citylod::cli
