#pragma once
// One function per subcommand; each lives in cmd_<name>.cpp.

#include <CLI/CLI.hpp>

namespace citylod::cli
{

void add_info_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_filter_command(CLI::App& app);
void add_segment_command(CLI::App& app);
void add_simplify_command(CLI::App& app);
void add_config_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_plan_command(CLI::App& app);
void add_status_command(CLI::App& app);
void add_merge_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_gen_command(CLI::App& app);
void add_split_command(CLI::App& app);
void add_render_command(CLI::App& app);

}  // namespace citylod::cli
