#pragma once
// The end of every merge, of cluster shards and of per-tile jobs alike: one path from the jobs'
// united manifest to the output folder, so both merges give the bytes of a local run.

#include <chrono>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/shard.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler::detail
{

//! From \p united (merge_manifests over jobs that together hold every building of \p city, whose
//! files are in \p out_dir): the entries in the city's order, the tiles reassembled when the
//! config asks, the city outputs when the config selects nothing, then OUT/manifest.json written
//! atomically. \p start is when the merge began (timing.merge_s).
[[nodiscard]] Result<MergeSummary> write_merged_outputs(
    const config::RunConfig& config, const tiler::City& city, tbb::task_arena& arena,
    const std::filesystem::path& out_dir, nlohmann::ordered_json united,
    std::chrono::steady_clock::time_point start);

}  // namespace citylod::scheduler::detail
