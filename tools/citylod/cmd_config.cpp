// citylod config: print the commented defaults, or check a config (with the same overrides as
// `citylod run`) and print the complete effective document.

#include <cstdio>

#include <spdlog/spdlog.h>

#include "citylod/config/load.h"

#include "cli.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

struct ConfigOptions
{
    bool print_defaults = false;
    RunFlags flags;
};

int run_config(ConfigOptions& options)
{
    if (options.print_defaults)
    {
        std::fputs(config::commented_defaults().c_str(), stdout);
        return kExitOk;
    }
    const auto config = options.flags.load_or_log(/*for_run=*/false);
    if (!config)
    {
        return kExitUsage;
    }
    std::fputs((config::to_json(*config).dump(2) + "\n").c_str(), stdout);
    return kExitOk;
}

}  // namespace

void add_config_command(CLI::App& app)
{
    auto options = std::make_shared<ConfigOptions>();
    CLI::App* command = app.add_subcommand(
        "config",
        "Print the commented default run configuration, or check a configuration (file and/or "
        "run flags) and print it complete");
    command->add_flag("--print-defaults", options->print_defaults,
                      "Write a complete, commented example configuration to stdout");
    options->flags.add_to(*command);
    set_action(*command, options, run_config);
}

}  // namespace citylod::cli
