#pragma once
// Shared plumbing of the citylod subcommands: exit codes, threads, logging of core statuses.

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include "citylod/core/status.h"

namespace citylod::cli
{

// Exit codes scripts can rely on.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // bad input, failed processing
inline constexpr int kExitUsage = 2;       // wrong command line
inline constexpr int kExitIncomplete = 3;  // a city run or shard set that is not finished

// Every subcommand takes --threads; the value is applied for the command's whole lifetime.
struct ThreadOption
{
    std::optional<int> requested;
    void add_to(CLI::App& command);
    // Returns false (after logging why) when the request or SLURM_CPUS_PER_TASK is invalid.
    [[nodiscard]] bool apply();
    [[nodiscard]] int count() const { return count_; }

private:
    std::unique_ptr<tbb::global_control> control_;
    int count_ = 1;
};

// Logs a failed status as one line and returns kExitFailure.
int report_failure(const Status& status);

// Thrown by a subcommand callback to leave with a given exit code after logging.
struct ExitRequest
{
    int code;
};

// Makes \p run (returning an exit code) the subcommand's action; main() turns a non-zero code into
// the process exit code.
template <class Options, class Run>
void set_action(CLI::App& command, std::shared_ptr<Options> options, Run run)
{
    command.callback(
        [options, run]
        {
            const int code = run(*options);
            if (code != kExitOk)
            {
                throw ExitRequest{code};
            }
        });
}

}  // namespace citylod::cli
