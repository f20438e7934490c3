#pragma once
//! \file threads.h
//! How many worker threads a run uses.

#include <optional>
#include <string>

namespace citylod::scheduler
{

//! An explicit request wins; otherwise SLURM_CPUS_PER_TASK when a cluster job sets it (so a shard
//! uses what it was allocated, not the whole node); otherwise every core of the machine.
//! \return a count >= 1, or nullopt with \p error set when the request or the variable is invalid.
[[nodiscard]] std::optional<int> resolve_thread_count(std::optional<int> requested,
                                                      std::string* error = nullptr);

}  // namespace citylod::scheduler
