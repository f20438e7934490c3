#pragma once
// `citylod merge --jobs`: the per-tile and bbox job folders of one run merged into its output
// folder (the plan-based merge of cluster shards is cmd_merge.cpp's own).

#include <string>
#include <vector>

#include "run_flags.h"

namespace citylod::cli
{

//! Merges \p jobs with the config of \p flags; \return the command's exit code: 3 when the jobs
//! leave buildings out (nothing written), 1 when a job is refused or buildings failed.
[[nodiscard]] int run_job_merge(const RunFlags& flags, const std::vector<std::string>& jobs);

}  // namespace citylod::cli
