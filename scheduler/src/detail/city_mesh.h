#pragma once
// The whole-run LOD meshes (output.city_mesh), made from the reassembled tiles the manifest lists,
// so a local run, a resumed run and the merge of a cluster run write them the same way.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! For each LOD and each of obj/ply in output.formats, `city/lod<k>.<ext>`: every ok tile of
//! \p manifest's "tiles" (in their order, by name) read back from its obj or ply file, shifted from
//! its frame into the frame of the first ok tile, streamed one tile at a time, written atomically.
//! \return the manifest's "city" entry {origin, tiles, lods: [{file, files, vertices, faces}]}, or
//! parse_error for a bad tile entry or file, io_error for an unwritable output.
[[nodiscard]] Result<nlohmann::ordered_json> write_city_mesh(const nlohmann::ordered_json& manifest,
                                                             const std::filesystem::path& out_dir,
                                                             const config::RunConfig& config);

}  // namespace citylod::scheduler::detail
