#include "cli.h"

#include <spdlog/spdlog.h>

#include "citylod/scheduler/threads.h"

namespace citylod::cli
{

void ThreadOption::add_to(CLI::App& command)
{
    command.add_option("--threads", requested,
                       "Worker threads (default: SLURM_CPUS_PER_TASK when set, else all cores)");
}

bool ThreadOption::apply()
{
    std::string error;
    const std::optional<int> resolved = scheduler::resolve_thread_count(requested, &error);
    if (!resolved)
    {
        spdlog::error("{}", error);
        return false;
    }
    count_ = *resolved;
    control_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                     static_cast<std::size_t>(count_));
    return true;
}

int report_failure(const Status& status)
{
    spdlog::error("{}",
                  status.detail.empty() ? std::string(to_string(status.code)) : status.detail);
    return kExitFailure;
}

}  // namespace citylod::cli
