#pragma once
//! \file shard.h
//! One shard of a cluster run and what `status` and `merge` read back (docs/cluster.md).
//!
//! A shard is "index I of the plan's N". It builds the plan's buildings of shard I with its own
//! journal (journal-I-of-N.jsonl) and writes its record, shards/I-of-N.json (the manifest of its
//! buildings), last and atomically: the record is the shard's commit point. Paths depend only on
//! the plan and the index, never on job ids, so a requeued or replaced task resumes where the
//! previous attempt stopped.

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/plan.h"
#include "citylod/scheduler/run.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

//! `--shard I/N` or `--shard auto`.
struct ShardRequest
{
    bool automatic = false;
    int index = -1;
    int count = 0;
};

//! \return bad_params "--shard 'x': ..." unless \p text is "auto" or "I/N" with 0 <= I < N.
[[nodiscard]] Result<ShardRequest> parse_shard_request(std::string_view text);

//! The environment (std::getenv, or a map in tests).
using EnvLookup = std::function<const char*(const char*)>;

//! Where `--shard auto` finds its index, first set wins: Slurm job arrays, Kubernetes Indexed
//! Jobs, AWS Batch array jobs. The count is never taken from the scheduler (a re-run of some
//! indices has a smaller SLURM_ARRAY_TASK_COUNT), only from the plan.
inline constexpr std::array<const char*, 3> kShardIndexVariables{
    "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"};

//! \return bad_params when none is set or the first set one is not a non-negative integer.
[[nodiscard]] Result<int> shard_index_from_environment(const EnvLookup& lookup);

//! The index \p request names, checked against \p plan (read from \p plan_source): N must be the
//! plan's, the index below it. \return bad_params with one line naming both.
[[nodiscard]] Result<int> resolve_shard(const ShardRequest& request, const Plan& plan,
                                        const std::string& plan_source, const EnvLookup& lookup);

//! "shards/I-of-N.json" and "journal-I-of-N.jsonl", relative to the output folder.
[[nodiscard]] std::string shard_record_name(int index, int shards);
[[nodiscard]] std::string shard_journal_name(int index, int shards);

//! Runs shard \p index of \p plan over \p city: refuses (bad_params, one line naming \p
//! plan_source) a plan of another tool version, whose hash differs from this config and its
//! inputs, or whose buildings are not the city's; then run_city() over the shard's buildings.
//! \p context's tool version must be set; its selection, journal and manifest name are replaced.
[[nodiscard]] Result<RunSummary> run_shard(const config::RunConfig& config, const tiler::City& city,
                                           const Plan& plan, int index,
                                           const std::string& plan_source, RunContext context);

enum class ShardState
{
    done,     //!< record present, every building ok
    failed,   //!< record present, some buildings failed (a re-run retries only those)
    missing,  //!< no record yet (not run, still running, or lost)
    stale,    //!< a record that does not belong to this plan (other run id, version or buildings)
};

[[nodiscard]] const char* to_string(ShardState state);

struct ShardReport
{
    int index = 0;
    ShardState state = ShardState::missing;
    std::size_t failed_buildings = 0;
    std::string detail;  //!< why a record is stale
};

//! The state of every shard of \p plan from the records in \p out_dir.
[[nodiscard]] std::vector<ShardReport> shard_status(const Plan& plan,
                                                    const std::filesystem::path& out_dir);

//! The indices that are not done (missing, failed or stale), ascending.
[[nodiscard]] std::vector<int> incomplete_shards(std::span<const ShardReport> reports);

//! Slurm `--array` syntax of ascending \p indices: runs of consecutive indices as ranges,
//! "2,7,40-43".
[[nodiscard]] std::string array_syntax(std::span<const int> indices);

struct MergeSummary
{
    std::size_t buildings = 0;
    std::size_t ok = 0;
    std::size_t failed = 0;
    std::size_t tiles = 0;
    std::filesystem::path manifest;
    std::vector<int> incomplete;  //!< set (and nothing written) when shards are missing or stale
};

//! The manifest from the shard records, with the tiles reassembled when the config asks for them
//! (a shard never reassembles: its buildings are a part of every tile), written atomically to
//! OUT/manifest.json: byte-identical, apart from "timing", to the manifest of a local run of the
//! same config. Refuses (bad_params) a plan that does not match \p config and the inputs of \p
//! city. When shards are incomplete nothing is written and the summary lists them.
[[nodiscard]] Result<MergeSummary> merge_shards(const config::RunConfig& config,
                                                const tiler::City& city, const Plan& plan,
                                                const std::string& plan_source,
                                                const std::string& tool_version);

}  // namespace citylod::scheduler
