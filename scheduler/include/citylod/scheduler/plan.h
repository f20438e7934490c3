#pragma once
//! \file plan.h
//! The plan of a cluster run (`citylod plan`, docs/cluster.md): every building of the city with
//! its cost estimate and its shard, balanced by cost, the number of shards N, a hash of the config
//! and the inputs, and the tool version. Every shard, `status` and `merge` read it; nothing else
//! decides which building goes where, so a shard's work depends only on the plan and its index.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

inline constexpr const char* kPlanFormat = "citylod-plan";
inline constexpr int kPlanVersion = 1;
//! Slurm's default MaxArraySize is 1001 (largest index 1000) and many sites set it lower.
inline constexpr int kMaxShards = 1000;
//! Input faces per shard when N is sized from the city. Chosen by us: `citylod run` did about
//! 30 k input faces per second on one core on the cluster test's synthetic city (3 filter
//! iterations), and the paper's 15 iterations on larger buildings are several times slower, so a
//! shard is a few minutes of 8 cores: long against each shard's own indexing and hashing of the
//! inputs, short enough that a lost shard is cheap to redo.
inline constexpr std::uint64_t kFacesPerShard = 20'000'000;

struct PlanBuilding
{
    std::string id;
    std::string owner_tile;
    std::uint64_t cost = 0;  //!< input faces (the tiler's estimate), at least 1
    int shard = 0;
};

struct Plan
{
    std::string tool_version;
    //! plan_hash(): what a shard recomputes from its own config and inputs and must find equal.
    std::string hash;
    std::string run_id;  //!< the manifest's run id (docs/manifest.md)
    int shards = 1;
    std::vector<PlanBuilding> buildings;  //!< in City::buildings() order (sorted by id)

    //! Summed cost of each shard's buildings.
    [[nodiscard]] std::vector<std::uint64_t> shard_costs() const;
};

//! Longest processing time first: items by decreasing cost (ties: lower index first), each to the
//! shard with the least cost so far (ties: lower shard). Deterministic; the largest shard exceeds
//! the mean by less than the largest item. \return the shard of each item.
[[nodiscard]] std::vector<int> assign_shards(std::span<const std::uint64_t> costs, int shards);

//! N sized from the city: one shard per kFacesPerShard of input faces, at least 1, at most
//! kMaxShards and never more than there are buildings.
[[nodiscard]] int default_shard_count(std::span<const std::uint64_t> costs);

//! SHA-256 of the run id (output-shaping parameters, CRS, digests of every input file) and the
//! config's building selection; not of the output folder, threads or memory budget, so shards on
//! machines that mount the data elsewhere agree.
[[nodiscard]] std::string plan_hash(const std::string& run_id, const config::RunConfig& config);

//! Hashes the inputs (as a run does) and assigns every building of \p city. \p shards: 0 =
//! config.shards, and when that is 0 too, default_shard_count().
//! \return bad_params when \p shards is outside [0, kMaxShards], io_error for an unreadable input.
[[nodiscard]] Result<Plan> make_plan(const config::RunConfig& config, const tiler::City& city,
                                     const std::string& tool_version, int shards = 0);

//! OUT/plan.json of \p config.
[[nodiscard]] std::filesystem::path plan_file(const config::RunConfig& config);

//! The plan document (2-space indent, trailing newline); no timing, no path.
[[nodiscard]] std::string plan_to_json(const Plan& plan);

//! \return parse_error "<source>: <JSON path>: <problem>" for anything that is not a valid plan
//! (unknown format, shard out of range, missing keys).
[[nodiscard]] Result<Plan> parse_plan(std::string_view text, const std::string& source);

//! Reads and parses \p file. \return io_error naming it when missing or unreadable.
[[nodiscard]] Result<Plan> read_plan(const std::filesystem::path& file);

//! Writes \p plan atomically to \p file (creating its folder).
[[nodiscard]] Status write_plan(const Plan& plan, const std::filesystem::path& file);

}  // namespace citylod::scheduler
