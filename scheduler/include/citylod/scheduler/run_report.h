#pragma once
//! \file run_report.h
//! The visual run report: one self-contained HTML file (inline CSS, SVG and a few lines of script
//! for sorting; no external asset, opens offline from disk) built from the run's manifest.json.
//!
//! Manifest keys read (docs/manifest.schema.json): `buildings[]` with `id`, `status`, `error`
//! (text, failed buildings), `lods[]` {`file`, `vertices`, `faces`, `error` {`mean`, `rms`,
//! `hausdorff`}}, optional `input` {`faces`}, `timing` {`total_s`, else the sum of its numbers};
//! top level: optional `run_id`, `tool_version`, `crs` (text, or an object with `input` or
//! `epsg`), `timing` {`total_s`}. Missing values are shown as a dash, never invented.

#include <filesystem>
#include <string>
#include <string_view>

#include "citylod/core/status.h"

namespace citylod::scheduler
{

struct RunReportOptions
{
    std::string title = "citylod run report";
    //! Folder the manifest's relative `lods[].file` paths start from. When set, each building's
    //! coarsest LOD is read and drawn as a small top view; empty: no drawings.
    std::filesystem::path manifest_dir;
};

//! The HTML text. \return parse_error when \p manifest_json is not JSON or has no `buildings`
//! array (the detail names the JSON path).
[[nodiscard]] Result<std::string> render_run_report(std::string_view manifest_json,
                                                    const RunReportOptions& options = {});

//! render_run_report written atomically to \p path (e.g. OUT/report.html).
[[nodiscard]] Status write_run_report(const std::filesystem::path& path,
                                      std::string_view manifest_json,
                                      const RunReportOptions& options = {});

}  // namespace citylod::scheduler
