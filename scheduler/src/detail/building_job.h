#pragma once
// One building from index to files: load it from the City, simplify it into the LOD chain,
// measure every LOD against the input, write the LODs in the building's local frame. Never throws
// and never stops the run: every failure (status, exception, time or memory guard) becomes a
// manifest entry with status "failed", and the input goes to failed/.

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/core/metrics.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler::detail
{

//! Estimated peak memory of one building per input face: the loaded mesh and its reference copy,
//! the filter's and the segmentation's arrays, the collapse heap and quadrics, the LOD snapshots
//! and the error measurement's trees. Measured: peak RSS of `citylod run` on one synthetic gable
//! grows by 0.73 kB per face from 29,200 to 116,256 faces (LODs 0.1,auto, one thread); twice
//! that, for LOD chains with finer snapshots and the tiler's tile cache.
inline constexpr double kBytesPerFace = 1500.0;

//! Converts a CRS bbox (minx, miny, minz, maxx, maxy, maxz) to WGS84 (lon_min, lat_min, h_min,
//! lon_max, lat_max, h_max); nullopt when the run has no georeference. Thread-safe.
using BboxToWgs84 =
    std::function<std::optional<std::array<double, 6>>(const std::array<double, 6>&)>;

struct JobSettings
{
    const config::RunConfig* config = nullptr;
    const tiler::City* city = nullptr;
    std::filesystem::path out_dir;
    ErrorParams error_params;
    BboxToWgs84 to_wgs84;
};

struct BuildingResult
{
    nlohmann::ordered_json entry;  //!< the manifest entry (docs/manifest.md)
    bool ok = false;
    bool fallback = false;
    std::size_t faces_in = 0;
};

[[nodiscard]] BuildingResult process_building(const JobSettings& settings, std::size_t index);

//! Relative paths (from the output folder) of the files an ok entry lists, for the resume check.
[[nodiscard]] std::vector<std::string> entry_files(const nlohmann::ordered_json& entry);

//! The folder (relative to the output folder) of a building's LOD files.
[[nodiscard]] std::string building_folder(const std::string& id);

}  // namespace citylod::scheduler::detail
