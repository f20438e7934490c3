#pragma once
// Reassembly of input tiles: for each tile and LOD, one mesh holding the LOD of every building
// the tile owns plus the tile's remainder (terrain, vegetation, clutter) simplified with plain
// Garland-Heckbert quadrics and its border and building seams locked, so neighbouring tiles still
// meet without cracks. Written in the tile's frame; a per-tile job's result replaces the tile.

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler::detail
{

//! The manifest's "tiles" entries (sorted by name), for select.tiles when given, else every tile.
//! \p buildings are the run's manifest entries; their LOD files are read back from \p out_dir. A
//! tile that cannot be assembled gets status "failed" with its error; only an unwritable output
//! stops the run (io_error).
[[nodiscard]] Result<std::vector<nlohmann::ordered_json>> assemble_tiles(
    const config::RunConfig& config, const tiler::City& city, const std::filesystem::path& out_dir,
    const std::vector<nlohmann::ordered_json>& buildings);

}  // namespace citylod::scheduler::detail
