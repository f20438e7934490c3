#pragma once
//! \file city_outputs.h
//! The city-level outputs of a run, made after its buildings from the manifest and the output
//! folder alone (each ok building's `surfaces` file, see docs/outputs.md): `city.city.json`,
//! `city.city.jsonl` and `tiles/tileset.json` with `tiles/*.glb` as `output.formats` asks, and
//! always `report.html` with its `report_files/`. `citylod run` calls it before writing its
//! manifest; the merge of a cluster run calls it on the merged manifest.

#include <filesystem>
#include <string>
#include <string_view>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"

namespace citylod::scheduler
{

//! Writes the city outputs of \p manifest_json into \p out_dir (each file atomically, the same
//! bytes for the same manifest apart from its timings, which go to report_files/timing.js only).
//! \return the manifest with its "outputs" key set, dumped as a manifest is (for the caller to
//! write as manifest.json), or the error of the first output that cannot be written (parse_error
//! for a bad manifest or surfaces file, io_error naming the file).
[[nodiscard]] Result<std::string> write_city_outputs(std::string_view manifest_json,
                                                     const std::filesystem::path& out_dir,
                                                     const config::RunConfig& config);

}  // namespace citylod::scheduler
