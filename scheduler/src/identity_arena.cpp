#include "detail/identity_arena.h"

#include <optional>

#include "citylod/scheduler/threads.h"

namespace citylod::scheduler::detail
{

Result<RunIdentity> compute_identity_in_arena(tbb::task_arena& arena,
                                              const config::RunConfig& config,
                                              const tiler::City& city,
                                              const ErrorParams& error_params,
                                              const std::string& tool_version, int* threads)
{
    std::string thread_error;
    const std::optional<int> count = resolve_thread_count(config.threads, &thread_error);
    if (!count)
    {
        return Status::error(Errc::bad_params, thread_error);
    }
    if (threads != nullptr)
    {
        *threads = *count;
    }
    arena.initialize(*count);
    return arena.execute([&]
                         { return compute_identity(config, city, error_params, tool_version); });
}

}  // namespace citylod::scheduler::detail
