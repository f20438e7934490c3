// The city outputs after the buildings: everything is read back from the manifest and the
// buildings' surfaces files (and, for the report's "before", their input view files), so a resumed
// run and the merge of cluster shards make the same bytes as one uninterrupted run. The buildings
// go in manifest order (sorted by id), which is what makes the files independent of the thread
// count.

#include "citylod/scheduler/city_outputs.h"

#include <algorithm>
#include <cstdio>
#include <optional>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/input_view.h"
#include "citylod/scheduler/output_3dtiles.h"
#include "citylod/scheduler/output_cityjson.h"
#include "citylod/scheduler/run_report.h"
#include "citylod/tiler/georef.h"

#include "detail/city_mesh.h"
#include "detail/city_outputs.h"
#include "detail/manifest_buildings.h"
#include "detail/manifest_document.h"
#include "detail/output_glb.h"
#include "detail/output_names.h"
#include "detail/report_view.h"

namespace citylod::scheduler
{
namespace detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

constexpr const char* kCityJson = "city.city.json";
constexpr const char* kCityJsonSeq = "city.city.jsonl";
constexpr const char* kTilesFolder = "tiles";
constexpr const char* kReport = "report.html";
constexpr const char* kReportFiles = "report_files";

Status bad_manifest(const std::string& where, const std::string& what)
{
    return Status::error(Errc::parse_error, "manifest: " + where + ": " + what);
}

// find and get_ref rather than value(): once georeference_of is inlined, GCC's
// -Wnull-dereference sees a null path in value()'s inlined conversion.
std::string crs_text(const OrderedJson& crs, const char* key)
{
    const auto it = crs.find(key);
    return it != crs.end() && it->is_string() ? it->get_ref<const std::string&>() : std::string();
}

// The run's georeference as the manifest records it (crs: input, epsg, wkt, origin, local).
Result<tiler::GeoReference> georeference_of(const OrderedJson& manifest)
{
    if (!manifest.contains("crs") || !manifest["crs"].is_object())
    {
        return bad_manifest("/crs", "missing or not an object");
    }
    const OrderedJson& crs = manifest["crs"];
    tiler::GeoReference georef;
    georef.crs = crs_text(crs, "input");
    georef.crs_wkt = crs_text(crs, "wkt");
    georef.epsg =
        crs.contains("epsg") && crs["epsg"].is_number_integer() ? crs["epsg"].get<int>() : 0;
    const auto local = crs.find("local");
    georef.local = local != crs.end() && local->is_boolean() && local->get_ref<const bool&>();
    if (crs.contains("origin"))
    {
        const OrderedJson& origin = crs["origin"];
        if (!origin.is_array() || origin.size() != 3 ||
            !std::all_of(origin.begin(), origin.end(),
                         [](const OrderedJson& c) { return c.is_number(); }))
        {
            return bad_manifest("/crs/origin", "not three numbers");
        }
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            georef.origin[axis] = origin[axis].get<double>();
        }
    }
    if (georef.crs.rfind("ENU:", 0) == 0)
    {
        if (std::sscanf(georef.crs.c_str() + 4, "%lf,%lf", &georef.enu_lat_deg,
                        &georef.enu_lon_deg) != 2)
        {
            return bad_manifest("/crs/input", "'" + georef.crs + "' is not ENU:lat,lon");
        }
        georef.enu = true;
    }
    return georef;
}

bool wants(const config::RunConfig& config, config::OutputFormat format)
{
    const auto& formats = config.output.formats;
    return std::find(formats.begin(), formats.end(), format) != formats.end();
}

// CRS -> WGS84 for the tileset's ENU frame (GDAL, from this thread only).
ToWgs84 wgs84_of(const tiler::GeoReference& georef)
{
    if (georef.local)
    {
        return {};
    }
    auto converter = tiler::Wgs84Converter::create(georef);
    if (!converter)
    {
        spdlog::warn("3D Tiles without a root transform: {}", converter.status.detail);
        return {};
    }
    auto shared = std::make_shared<tiler::Wgs84Converter>(std::move(*converter));
    return [shared](const std::array<double, 3>& crs, std::array<double, 3>& lonlath)
    {
        auto converted = shared->to_wgs84(crs);
        if (!converted)
        {
            return false;
        }
        lonlath = *converted;
        return true;
    };
}

// One building's view script (its LODs and its input, the large part), written to \p script.
Status write_view_script(const ManifestBuildings& buildings, std::size_t index,
                         const std::filesystem::path& out_dir, const std::string& script)
{
    const ManifestBuilding& building = buildings.entry(index);
    auto loaded = buildings.load(index);
    if (!loaded)
    {
        return loaded.status;
    }
    std::vector<const Mesh*> meshes;
    for (const LodOutput& lod : (*loaded)->lods)
    {
        meshes.push_back(lod.mesh);
    }
    InputView input;
    if (building.input_view.empty())
    {
        input.vertex_count = building.input_vertices;
        input.face_count = building.input_faces;
        input.omitted = "not kept by the citylod that built this building";
    }
    else
    {
        auto read = read_input_view(out_dir / building.input_view);
        if (!read)
        {
            return read.status;
        }
        input = std::move(*read);
    }
    return write_file_atomic(out_dir / script,
                             view_data_script(building.id, meshes, &input, building.frame));
}

// The report with its 3D view; \return the files written, relative to the output folder.
Result<std::vector<std::string>> write_report(const OrderedJson& manifest,
                                              const ManifestBuildings& buildings,
                                              const std::filesystem::path& out_dir)
{
    std::vector<std::string> files{kReport};
    const std::filesystem::path assets = out_dir / kReportFiles;
    RunReportOptions options;
    options.manifest_dir = out_dir;
    options.assets = kReportFiles;
    options.timing_script = std::string(kReportFiles) + "/timing.js";
    auto three = vendor_three(assets);
    if (three)
    {
        for (const std::string& name : *three)
        {
            files.push_back(std::string(kReportFiles) + "/" + name);
        }
        std::error_code error;
        std::filesystem::create_directories(assets / "buildings", error);
        std::vector<std::string> scripts;
        for (std::size_t b = 0; b < buildings.size(); ++b)
        {
            scripts.push_back(std::string(kReportFiles) + "/buildings/" +
                              output_name(buildings.entry(b).id) + ".js");
        }
        // The view scripts are independent files, one building each: made in parallel (serial,
        // they were all of a city run's outputs phase, with one core idle). A thread holds one
        // building at a time, so the writer never holds the city; the first failure in manifest
        // order is the one reported, whatever the thread count.
        std::vector<Status> written(buildings.size(), Status::success());
        tbb::parallel_for(std::size_t{0}, buildings.size(),
                          [&](std::size_t b)
                          { written[b] = write_view_script(buildings, b, out_dir, scripts[b]); });
        for (std::size_t b = 0; b < buildings.size(); ++b)
        {
            if (!written[b])
            {
                return written[b];
            }
            files.push_back(scripts[b]);
            options.views.push_back({buildings.entry(b).id, scripts[b]});
        }
    }
    else
    {
        spdlog::warn("report without its 3D view: {}", three.status.detail);
    }
    const std::string text = dump_manifest(manifest);
    auto timing = render_run_timing_script(text);
    if (!timing)
    {
        return timing.status;
    }
    if (Status written = write_file_atomic(out_dir / options.timing_script, *timing); !written)
    {
        return written;
    }
    files.push_back(options.timing_script);
    if (Status written = write_run_report(out_dir / kReport, text, options); !written)
    {
        return written;
    }
    return files;
}

}  // namespace

Status write_city_outputs(OrderedJson& manifest, const std::filesystem::path& out_dir,
                          const config::RunConfig& config)
{
    if (!manifest.is_object() || !manifest.contains("buildings") ||
        !manifest["buildings"].is_array())
    {
        return bad_manifest("/buildings", "missing or not an array");
    }
    auto georef = georeference_of(manifest);
    if (!georef)
    {
        return georef.status;
    }
    // Each writer loads one building at a time from the surfaces files; only the manifest's
    // metadata and the buildings' bounds are held for the whole city.
    ManifestBuildings buildings(out_dir);
    if (Status read = buildings.read(manifest); !read)
    {
        return read;
    }

    OrderedJson outputs = OrderedJson::object();
    outputs["cityjson"] = nullptr;
    outputs["cityjsonseq"] = nullptr;
    outputs["tileset"] = nullptr;
    outputs["tiles"] = OrderedJson::array();
    if (wants(config, config::OutputFormat::cityjson))
    {
        auto written = write_cityjson(out_dir / kCityJson, buildings, *georef);
        if (!written)
        {
            return written.status;
        }
        outputs["cityjson"] = kCityJson;
    }
    if (wants(config, config::OutputFormat::cityjsonseq))
    {
        auto written = write_cityjson_seq(out_dir / kCityJsonSeq, buildings, *georef);
        if (!written)
        {
            return written.status;
        }
        outputs["cityjsonseq"] = kCityJsonSeq;
    }
    // A tileset needs a building: a run without one lists no tileset rather than an empty tree.
    if (wants(config, config::OutputFormat::tiles3d) && buildings.size() > 0)
    {
        Tiles3dOptions options;
        options.to_wgs84 = wgs84_of(*georef);
        options.glb = detail::glb_options(config.output.glb_compression);
        auto written = write_3dtiles(out_dir / kTilesFolder, buildings, *georef, options);
        if (!written)
        {
            return written.status;
        }
        for (const std::string& file : written->files)
        {
            outputs["tiles"].push_back(std::string(kTilesFolder) + "/" + file);
        }
        outputs["tileset"] = std::string(kTilesFolder) + "/tileset.json";
    }
    if (config.output.city_mesh)
    {
        auto city = write_city_mesh(manifest, out_dir, config);
        if (!city)
        {
            return city.status;
        }
        manifest["city"] = std::move(*city);
    }
    outputs["report"] = nullptr;
    outputs["report_files"] = OrderedJson::array();
    manifest["outputs"] = outputs;
    auto report = write_report(manifest, buildings, out_dir);
    if (!report)
    {
        return report.status;
    }
    outputs["report"] = report->front();
    outputs["report_files"] =
        OrderedJson(std::vector<std::string>(report->begin() + 1, report->end()));
    manifest["outputs"] = std::move(outputs);
    return Status::success();
}

}  // namespace detail

Result<std::string> write_city_outputs(std::string_view manifest_json,
                                       const std::filesystem::path& out_dir,
                                       const config::RunConfig& config)
{
    auto manifest = nlohmann::ordered_json::parse(manifest_json, nullptr, false);
    if (manifest.is_discarded())
    {
        return Status::error(Errc::parse_error, "manifest: not valid JSON");
    }
    if (Status written = detail::write_city_outputs(manifest, out_dir, config); !written)
    {
        return written;
    }
    return detail::dump_manifest(manifest);
}

}  // namespace citylod::scheduler
