#pragma once
// Plumbing shared by `plan`, `run --shard`, `status` and `merge`: the same config (file and/or run
// flags) everywhere, the plan read from the output folder, the city opened as `run` opens it.

#include <memory>
#include <optional>
#include <string>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/plan.h"
#include "citylod/tiler/city.h"

#include "run_flags.h"

namespace citylod::cli
{

//! The version recorded in manifests and plans: release and commit.
[[nodiscard]] std::string tool_version();

//! OUT/plan.json of \p config, parsed; \p source receives its path for messages.
[[nodiscard]] Result<scheduler::Plan> load_plan(const config::RunConfig& config,
                                                std::string* source);

//! What `plan`, `status` and `merge` read before their own work.
struct ClusterInputs
{
    config::RunConfig config;
    scheduler::Plan plan;                     //!< read when ClusterNeeds::plan
    std::string plan_source;                  //!< the plan's path, for messages
    std::shared_ptr<const tiler::City> city;  //!< opened when ClusterNeeds::city
};

struct ClusterNeeds
{
    bool plan = false;
    //! Also validates the config for a run: without the city only the output folder matters.
    bool city = false;
};

//! The config from \p flags, then the plan and the city as \p needs asks, in that order. A problem
//! is logged as one line and gives nullopt with \p exit_code set: kExitUsage for the config,
//! kExitFailure for the plan or the city.
[[nodiscard]] std::optional<ClusterInputs> open_cluster_inputs(const RunFlags& flags,
                                                               const ClusterNeeds& needs,
                                                               int* exit_code);

}  // namespace citylod::cli
