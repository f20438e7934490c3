#include "detail/building_job.h"

#include <chrono>
#include <cmath>
#include <new>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"
#include "citylod/scheduler/input_view.h"
#include "citylod/scheduler/output_3dtiles.h"

#include "detail/fault_injection.h"
#include "detail/lod_surfaces.h"
#include "detail/output_glb.h"
#include "detail/output_names.h"
#include "detail/plain_gh.h"

namespace citylod::scheduler::detail
{
namespace
{

using Clock = std::chrono::steady_clock;
using OrderedJson = nlohmann::ordered_json;

double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

OrderedJson numbers(std::span<const double> values)
{
    OrderedJson array = OrderedJson::array();
    for (double v : values)
    {
        // -0 prints as "-0.0": keep the bytes independent of how a zero was reached.
        array.push_back(v == 0.0 ? 0.0 : v);
    }
    return array;
}

std::array<double, 6> world_bbox(const Mesh& mesh)
{
    const BoundingBox box = bounding_box(mesh);
    const Vec3d origin = mesh_origin(mesh);
    return {box.min[0] + origin[0], box.min[1] + origin[1], box.min[2] + origin[2],
            box.max[0] + origin[0], box.max[1] + origin[1], box.max[2] + origin[2]};
}

// The building's local frame: the bbox centre in x and y and its lowest point in z, on whole
// metres, so the LOD files hold small numbers and a viewer finds the building standing at z >= 0.
std::array<double, 3> local_origin(const std::array<double, 6>& bbox)
{
    return {std::round(0.5 * (bbox[0] + bbox[3])) + 0.0,
            std::round(0.5 * (bbox[1] + bbox[4])) + 0.0, std::floor(bbox[2]) + 0.0};
}

class BuildingJob
{
public:
    BuildingJob(const JobSettings& settings, std::size_t index)
        : settings_(settings),
          config_(*settings.config),
          ref_(settings.city->buildings()[index]),
          index_(index),
          start_(Clock::now())
    {
    }

    BuildingResult run()
    {
        result_.entry = base_entry();
        try
        {
            process();
        }
        catch (const std::bad_alloc&)
        {
            fail("out of memory");
        }
        catch (const std::exception& error)
        {
            fail(std::string("exception: ") + error.what());
        }
        catch (...)
        {
            fail("unknown exception");
        }
        timing_["total_s"] = seconds_since(start_);
        result_.entry["timing"] = timing_;
        return std::move(result_);
    }

private:
    OrderedJson base_entry() const
    {
        OrderedJson entry = OrderedJson::object();
        entry["id"] = ref_.id;
        entry["status"] = "failed";
        entry["error"] = nullptr;
        entry["owner_tile"] = ref_.owner_tile;
        entry["source_tiles"] = ref_.source_tiles;
        entry["origin"] = nullptr;
        entry["bbox"] = numbers(ref_.bbox);
        entry["bbox_wgs84"] = nullptr;
        if (!ref_.attributes.empty())
        {
            OrderedJson attributes = OrderedJson::object();
            for (const auto& [name, value] : ref_.attributes)
            {
                attributes[name] = value;
            }
            entry["attributes"] = attributes;
        }
        entry["input"] = nullptr;
        entry["planes"] = nullptr;
        entry["metric"] = nullptr;
        entry["fallback"] = nullptr;
        entry["lods"] = OrderedJson::array();
        entry["surfaces"] = nullptr;
        entry["input_view"] = nullptr;
        entry["failed_input"] = nullptr;
        return entry;
    }

    [[nodiscard]] bool over_time() const
    {
        return config_.limits.building_seconds > 0.0 &&
               seconds_since(start_) > config_.limits.building_seconds;
    }

    [[nodiscard]] std::string time_message(const char* where) const
    {
        return "time limit of " + nlohmann::json(config_.limits.building_seconds).dump() +
               " s exceeded " + where;
    }

    void fail(const std::string& error)
    {
        result_.ok = false;
        result_.entry["status"] = "failed";
        result_.entry["error"] = error;
        result_.entry["lods"] = OrderedJson::array();
        result_.entry["surfaces"] = nullptr;
        result_.entry["input_view"] = nullptr;
        for (const auto& file : written_)
        {
            std::error_code ignored;
            std::filesystem::remove(settings_.out_dir / file, ignored);
        }
        written_.clear();
        // The input as loaded, so the failure can be reproduced with `citylod simplify`.
        if (reference_)
        {
            const std::string file = "failed/" + output_name(ref_.id) + ".ply";
            try
            {
                std::error_code ignored;
                std::filesystem::create_directories(settings_.out_dir / "failed", ignored);
                if (write_mesh(*reference_, settings_.out_dir / file).ok())
                {
                    result_.entry["failed_input"] = file;
                }
            }
            catch (...)
            {
                // Keeping the input is a courtesy; the failure is already recorded.
            }
        }
    }

    [[nodiscard]] bool memory_ok(std::size_t faces, const char* what)
    {
        const double limit_mb = config_.limits.building_memory_mb;
        const double estimate_mb = static_cast<double>(faces) * kBytesPerFace / 1048576.0;
        if (limit_mb > 0.0 && estimate_mb > limit_mb)
        {
            fail("memory limit of " + nlohmann::json(limit_mb).dump() +
                 " MB exceeded: " + std::to_string(faces) + " " + what + " need about " +
                 std::to_string(static_cast<long long>(std::ceil(estimate_mb))) + " MB");
            return false;
        }
        return true;
    }

    void process()
    {
        if (!memory_ok(ref_.face_estimate, "faces (estimated)"))
        {
            return;
        }
        const auto load_start = Clock::now();
        auto loaded = settings_.city->load_building(index_);
        timing_["load_s"] = seconds_since(load_start);
        fault_point(FaultPoint::read);
        if (!loaded)
        {
            fail("load: " + loaded.status.detail);
            return;
        }
        Mesh& mesh = loaded->mesh;
        result_.faces_in = mesh.n_faces();
        std::size_t locked_count = 0;
        for (char locked : loaded->locked_vertices)
        {
            locked_count += locked != 0 ? 1U : 0U;
        }
        result_.entry["input"] = {{"vertices", mesh.n_vertices()},
                                  {"faces", mesh.n_faces()},
                                  {"locked_vertices", locked_count}};
        if (mesh.n_faces() == 0)
        {
            fail("the building has no face");
            return;
        }
        const std::array<double, 6> bbox = world_bbox(mesh);
        const std::array<double, 3> origin = local_origin(bbox);
        result_.entry["origin"] = numbers(origin);
        result_.entry["bbox"] = numbers(bbox);
        if (settings_.to_wgs84)
        {
            if (auto wgs84 = settings_.to_wgs84(bbox))
            {
                result_.entry["bbox_wgs84"] = numbers(*wgs84);
            }
        }
        reference_ = mesh;
        if (!memory_ok(mesh.n_faces(), "faces"))
        {
            return;
        }

        std::vector<std::uint8_t> locks;
        if (!loaded->locked_vertices.empty())
        {
            locks.assign(loaded->locked_vertices.begin(), loaded->locked_vertices.end());
            locks.resize(mesh.n_vertices(), 0);
        }
        const Progress progress{.report = [this](std::string_view, double)
                                { return !over_time(); }};

        const auto simplify_start = Clock::now();
        fault_point(FaultPoint::simplify);
        auto simplified =
            segment_fault(ref_.id)
                ? Result<SimplifyReport>(Status::error(
                      Errc::invalid_geometry, "segment: failed on purpose (CITYLOD_FAULT_FAIL)"))
                : simplify(mesh, config_.simplify, config_.lods, locks, &progress);
        std::string metric = to_string(config_.simplify.collapse.metric);
        if (!simplified && simplified.status.code != Errc::cancelled && config_.fallback_gh &&
            simplified.status.code != Errc::bad_params)
        {
            result_.entry["fallback"] = "plain Garland-Heckbert after: " + simplified.status.detail;
            result_.fallback = true;
            mesh = *reference_;
            simplified = simplify_plain_gh(mesh, config_.simplify, config_.lods, locks, &progress);
            metric = to_string(QuadricMetric::garland_heckbert);
        }
        timing_["simplify_s"] = seconds_since(simplify_start);
        if (!simplified)
        {
            fail(simplified.status.code == Errc::cancelled
                     ? time_message("while simplifying")
                     : "simplify: " + simplified.status.detail);
            return;
        }
        if (over_time())
        {
            fail(time_message("while simplifying"));
            return;
        }
        SimplifyReport& report = *simplified;
        timing_["filter_s"] = report.filter_seconds;
        timing_["segment_s"] = report.segment_seconds;
        timing_["collapse_s"] = report.collapse_seconds;
        result_.entry["planes"] = report.planes;
        result_.entry["metric"] = metric;

        // Without an LOD chain the collapse result is the one LOD.
        std::vector<LodSnapshot> lods = std::move(report.collapse.lods);
        if (lods.empty())
        {
            mesh.garbage_collection();
            LodSnapshot only;
            only.target_vertices = report.collapse.target_vertices;
            only.reached = mesh.n_vertices() <= report.collapse.target_vertices;
            only.mesh = std::move(mesh);
            if (report.collapse.face_region.size() == only.mesh.n_faces())
            {
                only.face_region = report.collapse.face_region;
            }
            only.max_error_m = report.collapse.max_error_m;
            lods.push_back(std::move(only));
        }

        OrderedJson lod_entries = OrderedJson::array();
        const auto error_start = Clock::now();
        for (std::size_t k = 0; k < lods.size(); ++k)
        {
            auto error = measure_surface_error(*reference_, lods[k].mesh, settings_.error_params);
            if (!error)
            {
                fail("LOD " + std::to_string(k) + ": error measurement: " + error.status.detail);
                return;
            }
            if (over_time())
            {
                fail(time_message("while measuring the LODs"));
                return;
            }
            OrderedJson lod = OrderedJson::object();
            lod["file"] = nullptr;
            lod["files"] = OrderedJson::array();
            lod["target_vertices"] = lods[k].target_vertices;
            lod["reached"] = lods[k].reached;
            lod["vertices"] = lods[k].mesh.n_vertices();
            lod["faces"] = lods[k].mesh.n_faces();
            lod["error"] = {{"mean", error->reference_to_result.mean},
                            {"rms", error->reference_to_result.rms},
                            {"hausdorff", error->hausdorff},
                            {"mean_symmetric", error->mean_symmetric}};
            lod["max_quadric_error"] = lods[k].max_error_m;
            lod_entries.push_back(lod);
        }
        timing_["error_s"] = seconds_since(error_start);

        const auto write_start = Clock::now();
        const std::string folder = building_folder(ref_.id);
        std::error_code created;
        std::filesystem::create_directories(settings_.out_dir / folder, created);
        const Vec3d frame(origin[0], origin[1], origin[2]);
        for (std::size_t k = 0; k < lods.size(); ++k)
        {
            Mesh& lod_mesh = lods[k].mesh;
            // Written points are point + mesh_origin: move the points into the building's frame
            // (the glTF writer ignores mesh_origin), the same sums the mesh writers would make.
            const Vec3d shift = mesh_origin(lod_mesh) - frame;
            for (const auto v : lod_mesh.vertices())
            {
                lod_mesh.point(v) += shift;
            }
            set_mesh_origin(lod_mesh, Vec3d(0.0, 0.0, 0.0));
            for (config::OutputFormat format : config_.output.formats)
            {
                if (!config::is_mesh_format(format))
                {
                    continue;
                }
                const std::string file =
                    folder + "/lod" + std::to_string(k) + config::extension(format);
                WriteOptions options;
                options.binary = config_.output.ply_binary;
                options.ply_comment = "citylod mesh, building frame (manifest buildings[].origin)";
                const Status written =
                    format == config::OutputFormat::glb
                        ? write_glb(lod_mesh, lods[k].face_region, settings_.out_dir / file,
                                    detail::glb_options(config_.output.glb_compression))
                        : write_mesh(lod_mesh, settings_.out_dir / file, options);
                if (!written)
                {
                    fail("write: " + written.detail);
                    return;
                }
                written_.push_back(file);
                fault_point(FaultPoint::write);
                lod_entries[k]["files"].push_back(file);
            }
            lod_entries[k]["file"] = lod_entries[k]["files"][0];
        }
        std::vector<const Mesh*> meshes;
        std::vector<std::span<const std::int32_t>> regions;
        for (const LodSnapshot& lod : lods)
        {
            meshes.push_back(&lod.mesh);
            regions.emplace_back(lod.face_region);
        }
        const std::string surfaces = folder + "/" + kSurfacesFile;
        if (Status written = write_lod_surfaces(settings_.out_dir / surfaces, meshes, regions);
            !written)
        {
            fail("write: " + written.detail);
            return;
        }
        written_.push_back(surfaces);
        result_.entry["surfaces"] = surfaces;
        // The report's "before": the input as loaded, in the LODs' frame.
        const std::string input_view = folder + "/" + kInputViewFile;
        if (Status written = write_input_view(settings_.out_dir / input_view, *reference_, frame);
            !written)
        {
            fail("write: " + written.detail);
            return;
        }
        written_.push_back(input_view);
        result_.entry["input_view"] = input_view;
        timing_["write_s"] = seconds_since(write_start);
        result_.entry["lods"] = lod_entries;
        result_.entry["status"] = "ok";
        result_.ok = true;
    }

    const JobSettings& settings_;
    const config::RunConfig& config_;
    const tiler::BuildingRef& ref_;
    std::size_t index_;
    Clock::time_point start_;
    BuildingResult result_;
    OrderedJson timing_ = OrderedJson::object();
    std::optional<Mesh> reference_;
    std::vector<std::string> written_;
};

}  // namespace

BuildingResult process_building(const JobSettings& settings, std::size_t index)
{
    return BuildingJob(settings, index).run();
}

std::vector<std::string> entry_files(const nlohmann::ordered_json& entry)
{
    std::vector<std::string> files;
    if (entry.contains("surfaces") && entry["surfaces"].is_string())
    {
        files.push_back(entry["surfaces"].get<std::string>());
    }
    else if (entry.value("status", "") == "ok" && entry.contains("id") && entry["id"].is_string())
    {
        // An ok entry of an older journal, from before the city outputs: rebuilt, as its surfaces
        // file (which they are made from) is missing.
        files.push_back(building_folder(entry["id"].get<std::string>()) + "/" + kSurfacesFile);
    }
    if (entry.contains("input_view") && entry["input_view"].is_string())
    {
        files.push_back(entry["input_view"].get<std::string>());
    }
    else if (entry.value("status", "") == "ok" && entry.contains("id") && entry["id"].is_string())
    {
        // Likewise for an ok entry from before the report showed the input.
        files.push_back(building_folder(entry["id"].get<std::string>()) + "/" + kInputViewFile);
    }
    if (!entry.contains("lods") || !entry["lods"].is_array())
    {
        return files;
    }
    for (const auto& lod : entry["lods"])
    {
        if (lod.contains("files") && lod["files"].is_array())
        {
            for (const auto& file : lod["files"])
            {
                if (file.is_string())
                {
                    files.push_back(file.get<std::string>());
                }
            }
        }
    }
    return files;
}

std::string building_folder(const std::string& id)
{
    return "buildings/" + output_name(id);
}

}  // namespace citylod::scheduler::detail
