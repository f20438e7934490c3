#pragma once
//! \file run_report.h
//! The visual run report: one HTML file (inline CSS, SVG and a few lines of script for sorting)
//! built from the run's manifest.json, plus optionally an interactive 3D view whose scripts (a
//! vendored three.js and one data script per building) sit in an asset folder next to it; it
//! opens offline from disk.
//!
//! Manifest keys read (docs/manifest.schema.json): `buildings[]` with `id`, `status`, `error`
//! (text, failed buildings), `lods[]` {`file`, `vertices`, `faces`, `error` {`mean`, `rms`,
//! `hausdorff`}}, optional `input` {`faces`}, `timing` {`total_s`, else the sum of its numbers};
//! top level: optional `run_id`, `tool_version`, `crs` (text, or an object with `input` or
//! `epsg`), `timing` {`total_s`}. Missing values are shown as a dash, never invented.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::scheduler
{

struct RunReportView
{
    std::string id;
    std::string script;  //!< the building's view data, relative to the report
};

struct RunReportOptions
{
    std::string title = "citylod run report";
    //! Folder the manifest's relative `lods[].file` paths start from. When set, each building's
    //! coarsest LOD is read and drawn as a small top view; empty: no drawings.
    std::filesystem::path manifest_dir;
    //! The interactive 3D view (three.js in \p assets, a folder relative to the report): one
    //! entry per building with its data script, relative to the report. Empty: no 3D view.
    std::vector<RunReportView> views;
    std::string assets = "report_files";
    //! A script path relative to the report: the timings are left out of the page and loaded
    //! from this script (render_run_timing_script), so the page itself depends only on the
    //! inputs and parameters. Empty: timings are written into the page.
    std::string timing_script;
};

//! The script that fills a report's timings in (RunReportOptions::timing_script).
//! \return parse_error as render_run_report.
[[nodiscard]] Result<std::string> render_run_timing_script(std::string_view manifest_json);

//! The HTML text. \return parse_error when \p manifest_json is not JSON or has no `buildings`
//! array (the detail names the JSON path).
[[nodiscard]] Result<std::string> render_run_report(std::string_view manifest_json,
                                                    const RunReportOptions& options = {});

//! render_run_report written atomically to \p path (e.g. OUT/report.html).
[[nodiscard]] Status write_run_report(const std::filesystem::path& path,
                                      std::string_view manifest_json,
                                      const RunReportOptions& options = {});

}  // namespace citylod::scheduler
