#pragma once
// Plumbing shared by `plan`, `run --shard`, `status` and `merge`: the same config (file and/or run
// flags) everywhere, the plan read from the output folder, the city opened as `run` opens it.

#include <memory>
#include <string>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/plan.h"
#include "citylod/tiler/city.h"

namespace citylod::cli
{

//! The version recorded in manifests and plans: release and commit.
[[nodiscard]] std::string tool_version();

//! Opens the city of \p config with the tiler, logging its warnings and size.
[[nodiscard]] Result<std::shared_ptr<const tiler::City>> open_city(const config::RunConfig& config);

//! OUT/plan.json of \p config, parsed; \p source receives its path for messages.
[[nodiscard]] Result<scheduler::Plan> load_plan(const config::RunConfig& config,
                                                std::string* source);

}  // namespace citylod::cli
