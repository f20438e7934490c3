#pragma once
//! \file run.h
//! The city run behind `citylod run`: every building of a City loaded, simplified into its LOD
//! chain and written as it finishes, in parallel under a memory budget, resumable, with the
//! manifest written last (docs/manifest.md). One building failing never stops the run.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

enum class ProgressMode
{
    automatic,  //!< a progress bar on a terminal, periodic log lines otherwise
    bar,
    log,
    none,
};

struct RunContext
{
    //! Recorded in the manifest and in every journal key (a new build recomputes everything).
    std::string tool_version = "unknown";
    ProgressMode progress = ProgressMode::automatic;
    //! Only the buildings this accepts (by index in City::buildings()) are built; empty = all.
    //! Cluster shards use it; it is not part of the run id.
    std::function<bool(std::size_t building_index)> only;
    //! This job's journal, inside the output folder. Shards write their own; every journal*.jsonl
    //! of the folder is read when resuming.
    std::string journal_name = "journal.jsonl";
    std::string manifest_name = "manifest.json";
    //! Reassemble tiles in this job (see docs/manifest.md for when a job may).
    bool reassemble_tiles = true;
    //! Called with the run id once the inputs are hashed, before anything is built or journaled;
    //! a failing status ends the run with it (a cluster shard checks its plan here, so the inputs
    //! are hashed once).
    std::function<Status(const std::string& run_id)> check_run_id;
    //! Called inside the run's task arena, on the thread that drives the buildings, with true
    //! before the first building starts and false once the last one is recorded: tests attach a
    //! task_scheduler_observer there to watch the threads that work on the buildings.
    std::function<void(bool building)> in_build_arena;
};

struct FailedBuilding
{
    std::string id;
    std::string error;
};

struct RunSummary
{
    std::string run_id;
    std::size_t buildings = 0;  //!< in this job
    std::size_t ok = 0;
    std::size_t failed = 0;
    std::size_t resumed = 0;    //!< taken from the journal, not recomputed
    std::size_t fallbacks = 0;  //!< simplified with the plain Garland-Heckbert fallback
    std::size_t tiles = 0;      //!< reassembled tiles
    std::size_t faces_in = 0;   //!< input faces of the buildings computed in this run
    double seconds = 0.0;
    std::filesystem::path manifest;
    std::vector<FailedBuilding> failures;  //!< sorted by id
};

//! The tiler's view of the config's input, georeference, split and selection.
[[nodiscard]] tiler::CityInputSpec city_input_spec(const config::RunConfig& config);

//! Opens \p config's city on the run's thread count (`threads`; opening decodes tiles in
//! parallel, and `--threads 1` means one core throughout), logging its warnings and size.
[[nodiscard]] Result<std::shared_ptr<const tiler::City>> open_city(const config::RunConfig& config);

//! Runs \p config over an opened \p city. Building failures are in the summary (failed > 0), not
//! in the status; the status fails only when the run itself cannot go on (output folder not
//! writable, inputs unreadable for hashing, manifest not written).
[[nodiscard]] Result<RunSummary> run_city(const config::RunConfig& config, const tiler::City& city,
                                          const RunContext& context = {});

//! Opens the city of \p config with the tiler, then run_city().
[[nodiscard]] Result<RunSummary> run(const config::RunConfig& config,
                                     const RunContext& context = {});

}  // namespace citylod::scheduler
