// citylod eval REFERENCE RESULT: how far a result is from its reference (the paper's fitting error,
// the reverse direction, Hausdorff) and, with a truth planes file, which true planes it kept.
// Definitions: docs/metrics.md.

#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/core/metrics.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct EvalOptions
{
    std::string reference;
    std::string result;
    std::string planes;
    bool json = false;
    std::size_t samples = 0;
    std::uint64_t seed = ErrorParams{}.seed;
    ThreadOption threads;
};

// Reads the planes file `citylod segment --planes` writes (and the generator's truth):
// {"planes": [{"normal": [nx, ny, nz], "d": d, "area": a, "faces": n}, ...], ...}, world
// coordinates. Normals are normalised (with d) so a file rounded to a few digits still reads.
Result<std::vector<ReferencePlane>> read_planes(const std::string& path)
{
    auto bad = [&path](const std::string& what)
    { return Status::error(Errc::parse_error, path + ": " + what); };
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, path + ": cannot open the planes file");
    }
    std::ostringstream text;
    text << in.rdbuf();
    const nlohmann::json json = nlohmann::json::parse(text.str(), nullptr, false);
    if (json.is_discarded())
    {
        return bad("not valid JSON");
    }
    if (!json.is_object() || !json.contains("planes") || !json["planes"].is_array())
    {
        return bad("no \"planes\" array");
    }
    std::vector<ReferencePlane> planes;
    const nlohmann::json& list = json["planes"];
    for (std::size_t k = 0; k < list.size(); ++k)
    {
        const nlohmann::json& item = list[k];
        const std::string where = "planes[" + std::to_string(k) + "]: ";
        if (!item.is_object())
        {
            return bad(where + "not an object");
        }
        const auto normal = item.find("normal");
        if (normal == item.end() || !normal->is_array() || normal->size() != 3 ||
            !(*normal)[0].is_number() || !(*normal)[1].is_number() || !(*normal)[2].is_number())
        {
            return bad(where + "\"normal\" must be an array of 3 numbers");
        }
        const auto d = item.find("d");
        if (d == item.end() || !d->is_number())
        {
            return bad(where + "\"d\" must be a number");
        }
        const auto area = item.find("area");
        if (area == item.end() || !area->is_number() || !(area->get<double>() > 0.0) ||
            !std::isfinite(area->get<double>()))
        {
            return bad(where + "\"area\" must be a positive number");
        }
        const Vec3d n((*normal)[0].get<double>(), (*normal)[1].get<double>(),
                      (*normal)[2].get<double>());
        const double length = n.norm();
        if (!std::isfinite(length) || !(length > 0.0) || !std::isfinite(d->get<double>()))
        {
            return bad(where + "\"normal\" must be a finite non-zero vector and \"d\" finite");
        }
        planes.push_back({Plane{n / length, d->get<double>() / length}, area->get<double>()});
    }
    return planes;
}

nlohmann::json stats_json(const DistanceStats& s, double diagonal)
{
    return {{"points", s.samples},
            {"mean_m", s.mean},
            {"rms_m", s.rms},
            {"max_m", s.max},
            {"mean_pct", percent_of_diagonal(s.mean, diagonal)},
            {"rms_pct", percent_of_diagonal(s.rms, diagonal)},
            {"max_pct", percent_of_diagonal(s.max, diagonal)}};
}

nlohmann::json mesh_json(const std::string& file, const Mesh& mesh)
{
    return {{"file", file}, {"vertices", mesh.n_vertices()}, {"faces", mesh.n_faces()}};
}

nlohmann::json planes_json(const std::string& file, const PlaneFidelity& f,
                           const PlaneFidelityParams& params)
{
    nlohmann::json per_plane = nlohmann::json::array();
    for (const PlaneMatch& m : f.planes)
    {
        per_plane.push_back({{"present", m.present},
                             {"coverage", m.coverage},
                             {"covered_area_m2", m.covered_area_m2},
                             {"normal_deviation_deg", m.normal_deviation_deg}});
    }
    return {{"file", file},
            {"true_planes", f.true_planes},
            {"planes_present", f.planes_present},
            {"share_present", f.share_present},
            {"area_weighted_normal_deviation_deg", f.area_weighted_normal_deviation_deg},
            {"unassigned_area_m2", f.unassigned_area_m2},
            {"angle_tolerance_deg", params.angle_tolerance_deg},
            {"offset_tolerance_m", f.offset_tolerance_m},
            {"min_coverage", params.min_coverage},
            {"per_plane", per_plane}};
}

std::string stats_row(const char* label, const DistanceStats& s, double diagonal)
{
    return fmt::format("{:<30} {:>9} {:>12.6f} {:>12.6f} {:>12.6f} {:>8.4f} {:>8.4f} {:>8.4f}\n",
                       label, s.samples, s.mean, s.rms, s.max,
                       percent_of_diagonal(s.mean, diagonal), percent_of_diagonal(s.rms, diagonal),
                       percent_of_diagonal(s.max, diagonal));
}

void print_table(const EvalOptions& options, const Mesh& reference, const Mesh& result,
                 const SurfaceError& e, const PlaneFidelity* planes,
                 const PlaneFidelityParams& plane_params)
{
    const double diag = e.bbox_diagonal;
    std::string out;
    out += fmt::format("reference  {} ({} vertices, {} faces, bbox diagonal {:.4f} m)\n",
                       options.reference, reference.n_vertices(), reference.n_faces(), diag);
    out += fmt::format("result     {} ({} vertices, {} faces)\n\n", options.result,
                       result.n_vertices(), result.n_faces());
    out += fmt::format("{:<30} {:>9} {:>12} {:>12} {:>12} {:>8} {:>8} {:>8}\n", "distance",
                       "points", "mean (m)", "rms (m)", "max (m)", "mean %", "rms %", "max %");
    out += stats_row("reference vertices -> result", e.reference_to_result, diag);
    out += stats_row("result samples -> reference", e.result_to_reference, diag);
    out += stats_row("reference samples -> result", e.reference_samples_to_result, diag);
    out += stats_row("result vertices -> reference", e.result_vertices_to_reference, diag);
    out += fmt::format("{:<30} {:>9} {:>12.6f} {:>12} {:>12} {:>8.4f}\n", "mean error (symmetric)",
                       "", e.mean_symmetric, "", "", percent_of_diagonal(e.mean_symmetric, diag));
    out += fmt::format("{:<30} {:>9} {:>12} {:>12} {:>12.6f} {:>8} {:>8} {:>8.4f}\n",
                       "hausdorff (symmetric)", "", "", "", e.hausdorff, "", "",
                       percent_of_diagonal(e.hausdorff, diag));
    if (planes != nullptr)
    {
        out += fmt::format(
            "\nplanes     {} of {} present ({:.1f}%), area-weighted normal deviation {:.3f} deg\n"
            "           (a plane is present when faces within {:g} deg and {:.4f} m of it cover "
            ">= {:g}% of its area)\n",
            planes->planes_present, planes->true_planes, 100.0 * planes->share_present,
            planes->area_weighted_normal_deviation_deg, plane_params.angle_tolerance_deg,
            planes->offset_tolerance_m, 100.0 * plane_params.min_coverage);
    }
    std::cout << out;
}

int run_eval(EvalOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    const ErrorParams error_params{.samples = options.samples, .seed = options.seed};
    // Read everything before measuring, so a bad planes file fails fast.
    std::vector<ReferencePlane> truth;
    if (!options.planes.empty())
    {
        auto planes = read_planes(options.planes);
        if (!planes)
        {
            return report_failure(planes.status);
        }
        truth = std::move(*planes);
    }
    auto reference = read_mesh(options.reference);
    if (!reference)
    {
        return report_failure(reference.status);
    }
    auto result = read_mesh(options.result);
    if (!result)
    {
        return report_failure(result.status);
    }
    const auto error = measure_surface_error(reference->mesh, result->mesh, error_params);
    if (!error)
    {
        return report_failure(
            Status{error.status.code,
                   options.reference + " vs " + options.result + ": " + error.status.detail});
    }
    spdlog::debug("measured in {:.3f} s", error->seconds);

    const PlaneFidelityParams plane_params{.diagonal_m = error->bbox_diagonal};
    std::optional<PlaneFidelity> fidelity;
    if (!options.planes.empty())
    {
        auto measured = measure_plane_fidelity(truth, result->mesh, plane_params);
        if (!measured)
        {
            return report_failure(
                Status{measured.status.code, options.planes + ": " + measured.status.detail});
        }
        fidelity = std::move(*measured);
    }

    if (!options.json)
    {
        print_table(options, reference->mesh, result->mesh, *error, fidelity ? &*fidelity : nullptr,
                    plane_params);
        return kExitOk;
    }
    const double diag = error->bbox_diagonal;
    nlohmann::json json = {
        {"reference", mesh_json(options.reference, reference->mesh)},
        {"result", mesh_json(options.result, result->mesh)},
        {"bbox_diagonal_m", diag},
        {"seed", options.seed},
        {"reference_to_result", stats_json(error->reference_to_result, diag)},
        {"result_to_reference", stats_json(error->result_to_reference, diag)},
        {"reference_samples_to_result", stats_json(error->reference_samples_to_result, diag)},
        {"result_vertices_to_reference", stats_json(error->result_vertices_to_reference, diag)},
        {"mean_symmetric_m", error->mean_symmetric},
        {"mean_symmetric_pct", percent_of_diagonal(error->mean_symmetric, diag)},
        {"hausdorff_m", error->hausdorff},
        {"hausdorff_pct", percent_of_diagonal(error->hausdorff, diag)},
    };
    if (fidelity)
    {
        json["planes"] = planes_json(options.planes, *fidelity, plane_params);
    }
    std::cout << json.dump(2) << '\n';
    return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& app)
{
    auto options = std::make_shared<EvalOptions>();
    CLI::App* command = app.add_subcommand(
        "eval",
        "Distances of a result to its reference (mean, RMS, max, Hausdorff) and plane fidelity");
    command->add_option("REFERENCE", options->reference, "Reference mesh (input or clean truth)")
        ->required();
    command->add_option("RESULT", options->result, "Result mesh (e.g. a simplified LOD)")
        ->required();
    command->add_option("--planes", options->planes,
                        "Truth planes JSON (as `segment --planes` writes): plane fidelity");
    command->add_flag("--json", options->json, "Machine-readable output on stdout");
    command->add_option("--samples", options->samples,
                        "Area-uniform samples per surface (default: max(200000, faces))");
    command->add_option("--seed", options->seed, "Seed of the sample positions");
    options->threads.add_to(*command);
    set_action(*command, options, run_eval);
}

}  // namespace citylod::cli
