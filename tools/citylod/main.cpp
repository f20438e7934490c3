// citylod: feature-preserving simplification of city meshes into georeferenced building LODs.

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <string_view>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "allocator.h"
#include "cli.h"
#include "cluster.h"
#include "commands.h"
#include "huge_pages.h"

namespace
{

void setup_logging(int verbosity, bool quiet)
{
    // Everything goes to stderr so stdout stays clean for --json output.
    auto logger = spdlog::stderr_color_mt("citylod");
    logger->set_pattern("citylod: %^%l%$: %v");
    if (quiet)
    {
        logger->set_level(spdlog::level::err);
    }
    else if (verbosity >= 2)
    {
        logger->set_level(spdlog::level::trace);
    }
    else if (verbosity == 1)
    {
        logger->set_level(spdlog::level::debug);
    }
    else
    {
        logger->set_level(spdlog::level::info);
    }
    spdlog::set_default_logger(logger);
}

// The subcommands that read or make meshes of any size. The others are quick, and the restart for
// huge pages (about 70 ms, restart_with_huge_pages) would be much of their time.
bool handles_large_meshes(int argc, char** argv)
{
    constexpr std::array<std::string_view, 8> kLarge{"convert", "eval",    "filter",   "gen",
                                                     "run",     "segment", "simplify", "split"};
    for (int i = 1; i < argc; ++i)
    {
        const std::string_view argument(argv[i]);
        if (!argument.starts_with('-'))  // the global options take no value: this is the command
        {
            return std::find(kLarge.begin(), kLarge.end(), argument) != kLarge.end();
        }
    }
    return false;
}

}  // namespace

int main(int argc, char** argv)
{
    if (handles_large_meshes(argc, argv))
    {
        citylod::cli::restart_with_huge_pages(argv);
    }
    // Over a file-size limit (ulimit -f, batch schedulers) a write fails with EFBIG instead of the
    // process dying mid-write: the atomic writers then remove their temporary file and report.
    std::signal(SIGXFSZ, SIG_IGN);
    citylod::cli::tune_allocator();
    CLI::App app{
        "citylod: turns dense, noisy city meshes into compact building models that keep their "
        "planar facades, roofs and sharp creases (Li & Nan 2021)."};
    app.set_version_flag("--version", "citylod " + citylod::cli::tool_version());
    app.require_subcommand(1);
    int verbosity = 0;
    bool quiet = false;
    app.add_flag("-v,--verbose", verbosity, "More log output (repeat for trace)");
    app.add_flag("-q,--quiet", quiet, "Only errors");
    app.parse_complete_callback([&] { setup_logging(verbosity, quiet); });

    citylod::cli::add_info_command(app);
    citylod::cli::add_convert_command(app);
    citylod::cli::add_filter_command(app);
    citylod::cli::add_segment_command(app);
    citylod::cli::add_simplify_command(app);
    citylod::cli::add_config_command(app);
    citylod::cli::add_run_command(app);
    citylod::cli::add_plan_command(app);
    citylod::cli::add_status_command(app);
    citylod::cli::add_merge_command(app);
    citylod::cli::add_eval_command(app);
    citylod::cli::add_gen_command(app);
    citylod::cli::add_split_command(app);
    citylod::cli::add_render_command(app);

    try
    {
        app.parse(argc, argv);
    }
    catch (const CLI::Success& success)
    {
        return app.exit(success);
    }
    catch (const CLI::ParseError& error)
    {
        app.exit(error);
        return citylod::cli::kExitUsage;
    }
    catch (const citylod::cli::ExitRequest& request)
    {
        return request.code;
    }
    catch (const std::exception& error)
    {
        spdlog::error("{}", error.what());
        return citylod::cli::kExitFailure;
    }
    return citylod::cli::kExitOk;
}
