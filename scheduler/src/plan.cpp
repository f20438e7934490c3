// The cluster plan: cost-balanced assignment of buildings to shards and the hash shards check.

#include "citylod/scheduler/plan.h"

#include <algorithm>
#include <numeric>
#include <queue>
#include <utility>

#include <tbb/task_arena.h>

#include "citylod/config/load.h"

#include "detail/hash.h"
#include "detail/identity_arena.h"

namespace citylod::scheduler
{

std::vector<std::uint64_t> Plan::shard_costs() const
{
    std::vector<std::uint64_t> costs(static_cast<std::size_t>(std::max(shards, 0)), 0);
    for (const PlanBuilding& building : buildings)
    {
        if (building.shard >= 0 && building.shard < shards)
        {
            costs[static_cast<std::size_t>(building.shard)] += building.cost;
        }
    }
    return costs;
}

std::vector<int> assign_shards(std::span<const std::uint64_t> costs, int shards)
{
    std::vector<int> assignment(costs.size(), 0);
    if (shards <= 1)
    {
        return assignment;
    }
    std::vector<std::size_t> order(costs.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
    // Min-heap on (load, shard): the lightest shard, the lower index among equals.
    using Load = std::pair<std::uint64_t, int>;
    std::priority_queue<Load, std::vector<Load>, std::greater<>> loads;
    for (int shard = 0; shard < shards; ++shard)
    {
        loads.emplace(0, shard);
    }
    for (std::size_t item : order)
    {
        auto [load, shard] = loads.top();
        loads.pop();
        assignment[item] = shard;
        loads.emplace(load + costs[item], shard);
    }
    return assignment;
}

int default_shard_count(std::span<const std::uint64_t> costs)
{
    const std::uint64_t total = std::accumulate(costs.begin(), costs.end(), std::uint64_t{0});
    const std::uint64_t wanted = (total + kFacesPerShard - 1) / kFacesPerShard;
    const std::uint64_t cap =
        std::min<std::uint64_t>(kMaxShards, std::max<std::uint64_t>(costs.size(), 1));
    return static_cast<int>(std::clamp<std::uint64_t>(wanted, 1, cap));
}

std::string plan_hash(const std::string& run_id, const config::RunConfig& config)
{
    detail::Sha256 hash;
    hash.field(kPlanFormat);
    hash.field(run_id);
    hash.field(config::to_json(config)["select"].dump());
    return hash.hex();
}

Result<Plan> make_plan(const config::RunConfig& config, const tiler::City& city,
                       const std::string& tool_version, int shards)
{
    if (shards < 0 || shards > kMaxShards)
    {
        return Status::error(Errc::bad_params, "shards: must be in [1, " +
                                                   std::to_string(kMaxShards) + "], got " +
                                                   std::to_string(shards));
    }
    tbb::task_arena arena;
    auto identity =
        detail::compute_identity_in_arena(arena, config, city, config.metrics, tool_version);
    if (!identity)
    {
        return identity.status;
    }

    Plan plan;
    plan.tool_version = tool_version;
    plan.run_id = identity->run_id;
    plan.hash = plan_hash(identity->run_id, config);
    std::vector<std::uint64_t> costs;
    for (const tiler::BuildingRef& building : city.buildings())
    {
        costs.push_back(std::max<std::uint64_t>(building.face_estimate, 1));
        plan.buildings.push_back({building.id, building.owner_tile, costs.back(), 0});
    }
    plan.shards = shards > 0          ? shards
                  : config.shards > 0 ? config.shards
                                      : default_shard_count(costs);
    const std::vector<int> assignment = assign_shards(costs, plan.shards);
    for (std::size_t i = 0; i < plan.buildings.size(); ++i)
    {
        plan.buildings[i].shard = assignment[i];
    }
    return plan;
}

std::filesystem::path plan_file(const config::RunConfig& config)
{
    return config.resolve(config.output.folder) / "plan.json";
}

}  // namespace citylod::scheduler
