#pragma once
//! \file job_merge.h
//! Merging per-tile and bbox jobs (`citylod run --tiles A,B` / `--bbox ...`, each into its own
//! folder) into one output folder equal to a whole-city run (docs/manifest.md).

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/shard.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

struct JobMergeSummary
{
    MergeSummary merged;
    //! Buildings of the city that no job lists; when there are any nothing is written.
    std::size_t uncovered = 0;
    std::string first_uncovered;               //!< the first of them, by the city's order
    std::vector<std::string> uncovered_tiles;  //!< their owner tiles, sorted
};

//! Merges the jobs in \p job_dirs (each one's manifest.json and the files its buildings name)
//! into config.output.folder: the buildings' files are placed there (hard links or copies,
//! atomically), then the tiles, the city outputs and the manifest are made as the merge of
//! cluster shards makes them. Every check comes before the first write: \return bad_params, one
//! line naming the folder, for a folder without a manifest, a job of another run (its run id,
//! from the parameters, CRS and inputs, is not that of \p config over \p city, or another tool
//! version made it), a building listed by two jobs, a file missing from a job, an output folder
//! that is one of the jobs, or a \p config that selects tiles or a bbox (the merge is the whole
//! city). A city that the jobs do not cover is reported in the summary, nothing written.
[[nodiscard]] Result<JobMergeSummary> merge_jobs(const config::RunConfig& config,
                                                 const tiler::City& city,
                                                 std::span<const std::filesystem::path> job_dirs,
                                                 const std::string& tool_version);

}  // namespace citylod::scheduler
