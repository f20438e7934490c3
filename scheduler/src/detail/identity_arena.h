#pragma once
// The opening of plan, run and merge: the run's thread count, its task arena, and the run identity
// hashed inside that arena, so the tile hashing uses the threads the rest of the run will use.

#include <string>

#include <tbb/task_arena.h>

#include "citylod/config/run_config.h"
#include "citylod/core/metrics.h"
#include "citylod/tiler/city.h"

#include "detail/identity.h"

namespace citylod::scheduler::detail
{

//! Resolves config.threads (resolve_thread_count), initialises \p arena with that many threads and
//! computes the run identity in it; \p threads (if given) receives the count.
//! \pre \p arena is not initialised yet.
//! \return bad_params for an invalid thread request, or compute_identity's error.
[[nodiscard]] Result<RunIdentity> compute_identity_in_arena(
    tbb::task_arena& arena, const config::RunConfig& config, const tiler::City& city,
    const ErrorParams& error_params, const std::string& tool_version, int* threads = nullptr);

}  // namespace citylod::scheduler::detail
