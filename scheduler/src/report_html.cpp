#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/scheduler/run_report.h"

#include "detail/report_svg.h"
#include "detail/report_view.h"
#include "detail/text_stream.h"

namespace citylod::scheduler
{
namespace
{

using Json = nlohmann::json;

std::string number(double value, const char* format = "%.4g")
{
    if (!std::isfinite(value))
    {
        return "&ndash;";
    }
    char text[64];
    std::snprintf(text, sizeof(text), format, value);
    return text;
}

std::string count(double value)
{
    return number(value, "%.0f");
}

// A number at \p key of \p object, NaN when absent or not a number.
double get(const Json& object, const char* key)
{
    if (!object.is_object())
    {
        return NAN;
    }
    const auto it = object.find(key);
    return it != object.end() && it->is_number() ? it->get<double>() : NAN;
}

std::string text_at(const Json& object, const char* key)
{
    if (!object.is_object())
    {
        return {};
    }
    const auto it = object.find(key);
    if (it == object.end() || it->is_null())
    {
        return {};
    }
    return it->is_string() ? it->get<std::string>() : it->dump();
}

// Seconds of a building: timing.total_s (the scheduler's key), total_seconds, seconds or total,
// else the sum of the numbers under timing.
double seconds_of(const Json& entry)
{
    const auto it = entry.find("timing");
    if (it == entry.end() || !it->is_object())
    {
        return NAN;
    }
    for (const char* key : {"total_s", "total_seconds", "seconds", "total"})
    {
        const double value = get(*it, key);
        if (std::isfinite(value))
        {
            return value;
        }
    }
    double sum = 0.0;
    bool any = false;
    for (const auto& [key, value] : it->items())
    {
        if (value.is_number())
        {
            sum += value.get<double>();
            any = true;
        }
    }
    return any ? sum : NAN;
}

struct Row
{
    std::string id;
    std::string status;
    std::string error;
    double faces_in = NAN;
    double seconds = NAN;
    std::vector<detail::LodPoint> lods;
    std::string coarsest_file;
};

Result<std::vector<Row>> read_rows(const Json& manifest)
{
    const auto buildings = manifest.find("buildings");
    if (buildings == manifest.end() || !buildings->is_array())
    {
        return Status::error(Errc::parse_error, "manifest: /buildings: missing or not an array");
    }
    std::vector<Row> rows;
    for (std::size_t i = 0; i < buildings->size(); ++i)
    {
        const Json& entry = (*buildings)[i];
        if (!entry.is_object())
        {
            return Status::error(Errc::parse_error,
                                 "manifest: /buildings/" + std::to_string(i) + ": not an object");
        }
        Row row;
        row.id = text_at(entry, "id");
        row.status = text_at(entry, "status");
        row.error = text_at(entry, "error");
        if (entry.contains("input"))
        {
            row.faces_in = get(entry["input"], "faces");
        }
        row.seconds = seconds_of(entry);
        const auto lods = entry.find("lods");
        if (lods != entry.end() && lods->is_array())
        {
            for (const Json& lod : *lods)
            {
                detail::LodPoint point;
                point.vertices = get(lod, "vertices");
                point.faces = get(lod, "faces");
                if (lod.is_object() && lod.contains("error"))
                {
                    point.mean = get(lod["error"], "mean");
                    point.rms = get(lod["error"], "rms");
                    point.hausdorff = get(lod["error"], "hausdorff");
                }
                row.lods.push_back(point);
                const std::string file = text_at(lod, "file");
                if (!file.empty())
                {
                    row.coarsest_file = file;  // the last listed LOD is the coarsest
                }
            }
        }
        rows.push_back(std::move(row));
    }
    return rows;
}

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em;margin:0 0 .3em}
table{border-collapse:collapse;margin:.8em 0}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right;vertical-align:middle}
th{background:#eee;cursor:pointer;user-select:none}
td.id,td.st,td.err{text-align:left}
tr.failed td{background:#fde8e8}
.summary td:first-child{text-align:left;font-weight:600}
.note{color:#666;font-size:.9em}
)";

// Click a header to sort by it (numbers numerically, text alphabetically; again to reverse).
constexpr const char* kScript = R"(
document.querySelectorAll('table.sortable th').forEach(function(th, col){
  th.addEventListener('click', function(){
    var body = th.closest('table').tBodies[0];
    var rows = Array.from(body.rows);
    var dir = th.dataset.dir === 'asc' ? -1 : 1;
    th.dataset.dir = dir === 1 ? 'asc' : 'desc';
    rows.sort(function(a, b){
      var x = a.cells[col].dataset.v, y = b.cells[col].dataset.v;
      var nx = parseFloat(x), ny = parseFloat(y);
      if (!isNaN(nx) && !isNaN(ny)) return dir * (nx - ny);
      if (isNaN(nx) !== isNaN(ny)) return isNaN(nx) ? 1 : -1;
      return dir * String(x).localeCompare(String(y));
    });
    rows.forEach(function(r){ body.appendChild(r); });
  });
});
document.querySelectorAll('a.view3d').forEach(function(a){
  a.addEventListener('click', function(){ if (window.citylodShow) window.citylodShow(a.dataset.id); });
});
)";

// Fills the timing placeholders in (RunReportOptions::timing_script).
constexpr const char* kTimingScript = R"(
document.querySelectorAll('[data-time]').forEach(function(e){
  var v = t.summary[e.dataset.time]; if (v !== undefined) e.textContent = v;
});
document.querySelectorAll('td[data-time-id]').forEach(function(td){
  var v = t.buildings[td.dataset.timeId];
  if (typeof v === 'number') { td.textContent = v.toPrecision(3); td.dataset.v = String(v); }
});
)";

std::string cell(const std::string& html, const std::string& sort_value, const char* css = nullptr)
{
    std::string out = "<td";
    if (css != nullptr)
    {
        out += " class=\"";
        out += css;
        out += "\"";
    }
    out += " data-v=\"" + detail::escape_html(sort_value) + "\">" + html + "</td>";
    return out;
}

std::string numeric_cell(double value, const std::string& html)
{
    return cell(html, std::isfinite(value) ? number(value, "%.17g") : "");
}

// Where the page's text goes, piece by piece: a string, or the report file.
using ReportTextSink = std::function<Status(std::string_view)>;

// The page of render_run_report given to \p emit in pieces of about kReportPiece bytes: a city's
// page holds a top view per building, too much text to build whole (parse errors come before the
// first piece).
constexpr std::size_t kReportPiece = std::size_t{1} << 20;

Status render_run_report_to(std::string_view manifest_json, const RunReportOptions& options,
                            const ReportTextSink& emit)
{
    const Json manifest = Json::parse(manifest_json, nullptr, false);
    if (manifest.is_discarded() || !manifest.is_object())
    {
        return Status::error(Errc::parse_error, "manifest: not a JSON object");
    }
    Result<std::vector<Row>> rows = read_rows(manifest);
    if (!rows.ok())
    {
        return rows.status;
    }

    std::size_t ok = 0;
    std::size_t failed = 0;
    double faces_in = 0.0;
    double faces_out = 0.0;
    bool faces_in_known = true;
    double seconds = 0.0;
    std::vector<double> hausdorff;
    std::size_t max_lods = 0;
    for (const Row& row : *rows)
    {
        if (row.status == "ok")
        {
            ++ok;
        }
        else
        {
            ++failed;
        }
        max_lods = std::max(max_lods, row.lods.size());
        if (row.status != "ok" || row.lods.empty())
        {
            continue;
        }
        if (std::isfinite(row.faces_in))
        {
            faces_in += row.faces_in;
        }
        else
        {
            faces_in_known = false;
        }
        faces_out += std::isfinite(row.lods.back().faces) ? row.lods.back().faces : 0.0;
        if (std::isfinite(row.seconds))
        {
            seconds += row.seconds;
        }
        if (std::isfinite(row.lods.back().hausdorff))
        {
            hausdorff.push_back(row.lods.back().hausdorff);
        }
    }
    double run_seconds = NAN;
    if (manifest.contains("timing"))
    {
        for (const char* key : {"total_s", "total_seconds", "wall_seconds", "seconds", "total"})
        {
            run_seconds = get(manifest["timing"], key);
            if (std::isfinite(run_seconds))
            {
                break;
            }
        }
    }

    std::string html;
    html += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
            detail::escape_html(options.title) + "</title><style>" + kStyle +
            "</style></head><body>\n";
    html += "<h1>" + detail::escape_html(options.title) + "</h1>\n";
    html += "<table class=\"summary\">";
    const auto summary = [&](const std::string& name, const std::string& value)
    { html += "<tr><td>" + detail::escape_html(name) + "</td><td>" + value + "</td></tr>"; };
    for (const char* key : {"run_id", "tool_version"})
    {
        const std::string value = text_at(manifest, key);
        if (!value.empty())
        {
            summary(key, detail::escape_html(value));
        }
    }
    // The scheduler's manifest has crs as an object {input, epsg, ...}; plain text is accepted too.
    if (manifest.contains("crs"))
    {
        const Json& crs = manifest["crs"];
        std::string value = crs.is_object() ? text_at(crs, "input") : text_at(manifest, "crs");
        if (value.empty() && crs.is_object() && std::isfinite(get(crs, "epsg")))
        {
            value = "EPSG:" + count(get(crs, "epsg"));
        }
        if (!value.empty())
        {
            summary("crs", detail::escape_html(value));
        }
    }
    summary("buildings", std::to_string(rows->size()) + " (" + std::to_string(ok) + " ok, " +
                             std::to_string(failed) + " failed)");
    summary("faces in (ok buildings)", faces_in_known && ok > 0 ? count(faces_in) : "&ndash;");
    summary("faces out (coarsest LOD)", ok > 0 ? count(faces_out) : "&ndash;");
    summary("compression (faces in / out)",
            faces_in_known && faces_out > 0.0 ? number(faces_in / faces_out, "%.1fx") : "&ndash;");
    if (!hausdorff.empty())
    {
        std::vector<double> sorted = hausdorff;
        std::sort(sorted.begin(), sorted.end());
        summary("Hausdorff error, coarsest LOD (m)",
                "median " + number(sorted[sorted.size() / 2]) + ", max " + number(sorted.back()));
    }
    const bool late_timing = !options.timing_script.empty();
    summary("building time, summed (s)",
            late_timing ? "<span data-time=\"sum\">&ndash;</span>" : number(seconds));
    summary("run wall time (s)",
            late_timing ? "<span data-time=\"run\">&ndash;</span>" : number(run_seconds));
    html += "</table>\n";

    html += "<h2>Hausdorff error of the coarsest LOD</h2>\n";
    html += hausdorff.empty() ? std::string("<p class=\"note\">no measured error</p>")
                              : detail::histogram_svg(hausdorff, "Hausdorff error (m)");

    html +=
        "\n<h2>Buildings</h2>\n<p class=\"note\">Click a column to sort. Errors are distances "
        "to the input surface in metres (mean / RMS / Hausdorff).";
    if (options.manifest_dir.empty())
    {
        html += " Top views are drawn when the report is made with the manifest's folder.";
    }
    html +=
        "</p>\n<table class=\"sortable\"><thead><tr><th>id</th><th>status</th>"
        "<th>faces in</th>";
    for (std::size_t k = 0; k < max_lods; ++k)
    {
        const std::string lod = "LOD " + std::to_string(k);
        html += "<th>" + lod + " vertices / faces</th><th>" + lod + " error (m)</th>";
    }
    html += "<th>seconds</th><th>error vs vertices</th>";
    if (!options.views.empty())
    {
        html += "<th>3D</th>";
    }
    if (!options.manifest_dir.empty())
    {
        html += "<th>top view (coarsest)</th>";
    }
    html += "<th>message</th></tr></thead><tbody>\n";
    std::unordered_set<std::string> viewable_ids;
    for (const RunReportView& view : options.views)
    {
        viewable_ids.insert(view.id);
    }
    for (const Row& row : *rows)
    {
        if (html.size() >= kReportPiece)
        {
            if (Status emitted = emit(html); !emitted)
            {
                return emitted;
            }
            html.clear();
        }
        html += row.status == "ok" ? "<tr>" : "<tr class=\"failed\">";
        html += cell(detail::escape_html(row.id), row.id, "id");
        html += cell(detail::escape_html(row.status.empty() ? "?" : row.status), row.status, "st");
        html += numeric_cell(row.faces_in, count(row.faces_in));
        for (std::size_t k = 0; k < max_lods; ++k)
        {
            if (k >= row.lods.size())
            {
                html += cell("&ndash;", "") + cell("&ndash;", "");
                continue;
            }
            const detail::LodPoint& lod = row.lods[k];
            html += numeric_cell(lod.faces, count(lod.vertices) + " / " + count(lod.faces));
            html += numeric_cell(lod.hausdorff, number(lod.mean) + " / " + number(lod.rms) + " / " +
                                                    number(lod.hausdorff));
        }
        if (late_timing)
        {
            html += "<td class=\"time\" data-v=\"\" data-time-id=\"" + detail::escape_html(row.id) +
                    "\">&ndash;</td>";
        }
        else
        {
            html += numeric_cell(row.seconds, number(row.seconds, "%.3g"));
        }
        html += cell(detail::error_curve_svg(row.lods), "");
        if (!options.views.empty())
        {
            const bool viewable = viewable_ids.count(row.id) > 0;
            html += cell(viewable ? "<a href=\"#view-title\" class=\"view3d\" data-id=\"" +
                                        detail::escape_html(row.id) + "\">view</a>"
                                  : std::string("&ndash;"),
                         "");
        }
        if (!options.manifest_dir.empty())
        {
            std::string view = "&ndash;";
            if (!row.coarsest_file.empty())
            {
                Result<LoadedMesh> mesh = read_mesh(options.manifest_dir / row.coarsest_file);
                if (mesh.ok())
                {
                    view = detail::top_view_svg(mesh->mesh);
                }
            }
            html += cell(view, "");
        }
        html += cell(detail::escape_html(row.error), row.error, "err");
        html += "</tr>\n";
    }
    html += "</tbody></table>\n";
    if (!options.views.empty())
    {
        std::vector<detail::ViewEntry> entries;
        for (const RunReportView& view : options.views)
        {
            entries.push_back({view.id, view.script});
        }
        html += detail::view_section_html(entries, options.assets);
    }
    if (late_timing)
    {
        html += "<script src=\"" + detail::escape_html(options.timing_script) + "\"></script>\n";
    }
    html += "<script>";
    html += kScript;
    html += "</script>\n</body></html>\n";
    return emit(html);
}

}  // namespace

Result<std::string> render_run_report(std::string_view manifest_json,
                                      const RunReportOptions& options)
{
    std::string html;
    Status rendered = render_run_report_to(manifest_json, options,
                                           [&html](std::string_view piece)
                                           {
                                               html.append(piece);
                                               return Status::success();
                                           });
    if (!rendered.ok())
    {
        return rendered;
    }
    return html;
}

Result<std::string> render_run_timing_script(std::string_view manifest_json)
{
    const Json manifest = Json::parse(manifest_json, nullptr, false);
    if (manifest.is_discarded() || !manifest.is_object())
    {
        return Status::error(Errc::parse_error, "manifest: not a JSON object");
    }
    Result<std::vector<Row>> rows = read_rows(manifest);
    if (!rows.ok())
    {
        return rows.status;
    }
    Json buildings = Json::object();
    double sum = 0.0;
    for (const Row& row : *rows)
    {
        if (std::isfinite(row.seconds))
        {
            buildings[row.id] = row.seconds;
            sum += row.status == "ok" && !row.lods.empty() ? row.seconds : 0.0;
        }
    }
    double run_seconds = NAN;
    if (manifest.contains("timing"))
    {
        run_seconds = get(manifest["timing"], "total_s");
    }
    const Json timing = {
        {"summary",
         {{"sum", number(sum)}, {"run", std::isfinite(run_seconds) ? number(run_seconds) : "-"}}},
        {"buildings", std::move(buildings)}};
    std::string text = timing.dump(-1, ' ', false, Json::error_handler_t::replace);
    for (std::size_t at = text.find('<'); at != std::string::npos; at = text.find('<', at))
    {
        text.replace(at, 1, "\\u003c");
    }
    return "(function(t){" + std::string(kTimingScript) + "})(" + text + ");\n";
}

Status write_run_report(const std::filesystem::path& path, std::string_view manifest_json,
                        const RunReportOptions& options)
{
    // Opened with the first piece, so a bad manifest is reported as before, not a folder.
    detail::StreamedTextFile file(path);
    bool opened = false;
    Status written = Status::success();
    const Status rendered = render_run_report_to(manifest_json, options,
                                                 [&](std::string_view piece)
                                                 {
                                                     if (!opened)
                                                     {
                                                         opened = true;
                                                         written = file.open();
                                                     }
                                                     if (written.ok())
                                                     {
                                                         written = file.append(piece);
                                                     }
                                                     return written;
                                                 });
    if (!written.ok())
    {
        return written;
    }
    if (!rendered.ok())
    {
        return Status::error(rendered.code, path.string() + ": " + rendered.detail);
    }
    return file.commit();
}

}  // namespace citylod::scheduler
