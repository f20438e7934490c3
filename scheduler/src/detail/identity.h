#pragma once
// What a run's outputs depend on, hashed: the parameters that shape the outputs (not the output
// folder, threads, memory budget or the job's selection), the CRS and the input files' bytes.
// The run id and every building's journal key come from it.

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/core/metrics.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler::detail
{

struct RunIdentity
{
    nlohmann::ordered_json parameters;  //!< the manifest's "parameters"
    nlohmann::ordered_json crs;         //!< the manifest's "crs"
    nlohmann::ordered_json inputs;      //!< the manifest's "inputs": tiles and footprints digests
    std::string run_id;
    std::string building_salt;  //!< tool version, parameters, CRS, footprints digest
    std::map<std::string, std::string> tile_sha256;
};

//! Hashes every tile file once (in parallel, under the caller's task arena).
//! \return io_error naming a file that cannot be read.
[[nodiscard]] Result<RunIdentity> compute_identity(const config::RunConfig& config,
                                                   const tiler::City& city,
                                                   const ErrorParams& error_params,
                                                   const std::string& tool_version);

//! The journal key of a building: its id, owner and source tiles' digests under the run's salt.
[[nodiscard]] std::string building_key(const RunIdentity& identity,
                                       const tiler::BuildingRef& building);

}  // namespace citylod::scheduler::detail
