#include "citylod/scheduler/threads.h"

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace citylod::scheduler
{

std::optional<int> resolve_thread_count(std::optional<int> requested, std::string* error)
{
    if (requested)
    {
        if (*requested < 1)
        {
            if (error)
            {
                *error = "--threads must be at least 1, got " + std::to_string(*requested);
            }
            return std::nullopt;
        }
        return requested;
    }
    if (const char* slurm = std::getenv("SLURM_CPUS_PER_TASK"); slurm && *slurm)
    {
        int value = 0;
        const char* end = slurm + std::strlen(slurm);
        const auto [ptr, ec] = std::from_chars(slurm, end, value);
        if (ec != std::errc() || ptr != end || value < 1)
        {
            if (error)
            {
                *error =
                    std::string("SLURM_CPUS_PER_TASK is not a positive integer: '") + slurm + "'";
            }
            return std::nullopt;
        }
        return value;
    }
    const unsigned cores = std::thread::hardware_concurrency();
    return cores == 0 ? 1 : static_cast<int>(cores);
}

}  // namespace citylod::scheduler
