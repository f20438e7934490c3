// citylod run [CONFIG] [flags]: the whole city, building by building, into LOD files and
// manifest.json (docs/config.md, docs/manifest.md).

#include <spdlog/spdlog.h>

#include "citylod/scheduler/run.h"

#include "cli.h"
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
};

constexpr std::size_t kFailuresListed = 20;

int run_run(RunOptions& options)
{
    auto config = options.flags.load();
    if (!config)
    {
        spdlog::error("{}", config.status.detail);
        return kExitUsage;
    }
    if (Status status = config::validate_for_run(*config); !status)
    {
        spdlog::error("{}", status.detail);
        return kExitUsage;
    }
    scheduler::RunContext context;
    context.tool_version = std::string(CITYLOD_VERSION) + " (" + CITYLOD_GIT_HASH + ")";
    context.progress = options.progress == "bar"    ? scheduler::ProgressMode::bar
                       : options.progress == "log"  ? scheduler::ProgressMode::log
                       : options.progress == "none" ? scheduler::ProgressMode::none
                                                    : scheduler::ProgressMode::automatic;
    auto summary = scheduler::run(*config, context);
    if (!summary)
    {
        return report_failure(summary.status);
    }
    spdlog::info(
        "{} buildings: {} ok, {} failed ({} with the Garland-Heckbert fallback, {} resumed), "
        "{} tiles reassembled, {:.1f} s",
        summary->buildings, summary->ok, summary->failed, summary->fallbacks, summary->resumed,
        summary->tiles, summary->seconds);
    spdlog::info("manifest: {}", summary->manifest.string());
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
    set_action(*command, options, run_run);
}

}  // namespace citylod::cli
