#pragma once
// What a shard and the merge check before trusting a plan: made by this tool version, over this
// city's buildings, with the hash of this config and these inputs.

#include <string>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/plan.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler::detail
{

//! \return bad_params naming \p plan_source when the plan was made by another tool version or
//! lists other buildings than \p city.
[[nodiscard]] Status check_plan_city(const Plan& plan, const std::string& plan_source,
                                     const tiler::City& city, const std::string& tool_version);

//! \return bad_params naming \p plan_source when plan_hash(run_id, config) is not the plan's.
[[nodiscard]] Status check_plan_hash(const Plan& plan, const std::string& plan_source,
                                     const std::string& run_id, const config::RunConfig& config);

}  // namespace citylod::scheduler::detail
