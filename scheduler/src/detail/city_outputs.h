#pragma once
// The city outputs on the manifest document itself (the run holds it as JSON already).

#include <filesystem>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! write_city_outputs on \p manifest, whose "outputs" key is set on success.
[[nodiscard]] Status write_city_outputs(nlohmann::ordered_json& manifest,
                                        const std::filesystem::path& out_dir,
                                        const config::RunConfig& config);

}  // namespace citylod::scheduler::detail
