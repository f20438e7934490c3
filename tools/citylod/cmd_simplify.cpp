// citylod simplify IN OUT: the paper's pipeline (filter -> segment -> collapse) on one mesh.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/core/metrics.h"
#include "citylod/core/simplify.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct SimplifyOptions
{
    std::string input;
    std::string output;
    std::size_t vertices = 0;
    std::size_t faces = 0;
    double ratio = 0.0;
    double max_error_m = 0.0;
    std::string lods;
    bool no_filter = false;
    bool no_regularize = false;
    std::string metric = "hierarchical";
    int iterations = FilterParams{}.iterations;
    double theta_deg = FilterParams{}.theta_deg;
    double angle_deg = SegmentParams{}.angle_tolerance_deg;
    bool lock_boundary = false;
    std::size_t chunk_faces = CollapseParams{}.chunk_faces;
    bool ascii = false;
    std::string report_path;
    ThreadOption threads;
};

// One progress line on a terminal (rewritten in place), plain log lines at each stage otherwise.
class ProgressLine
{
public:
    ProgressLine() : tty_(isatty(fileno(stderr)) != 0) {}

    void update(std::string_view stage, double fraction)
    {
        if (spdlog::get_level() > spdlog::level::info)
        {
            return;
        }
        const int percent = static_cast<int>(fraction * 100.0);
        if (tty_)
        {
            std::fprintf(stderr, "\rcitylod: %-8.*s %3d%%", static_cast<int>(stage.size()),
                         stage.data(), percent);
            std::fflush(stderr);
            shown_ = true;
        }
        else if (stage != last_stage_ || percent >= last_percent_ + 25)
        {
            spdlog::info("{} {}%", stage, percent);
            last_percent_ = percent;
        }
        last_stage_ = std::string(stage);
    }

    void finish()
    {
        if (shown_)
        {
            std::fprintf(stderr, "\r\033[K");
            std::fflush(stderr);
        }
    }

private:
    bool tty_;
    bool shown_ = false;
    std::string last_stage_;
    int last_percent_ = -100;
};

std::filesystem::path lod_path(const std::filesystem::path& output, std::size_t index)
{
    std::filesystem::path path = output;
    path.replace_filename(output.stem().string() + "_lod" + std::to_string(index) +
                          output.extension().string());
    return path;
}

nlohmann::json mesh_counts(const Mesh& mesh)
{
    return {{"vertices", mesh.n_vertices()}, {"faces", mesh.n_faces()}};
}

int run_simplify(SimplifyOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    SimplifyParams params;
    params.run_filter = !options.no_filter;
    params.filter.iterations = options.iterations;
    params.filter.theta_deg = options.theta_deg;
    params.segment.angle_tolerance_deg = options.angle_deg;
    params.segment.regularize = !options.no_regularize;
    params.collapse.target_vertices = options.vertices;
    params.collapse.target_faces = options.faces;
    params.collapse.target_ratio = options.ratio;
    params.collapse.max_error_m = options.max_error_m;
    params.collapse.lock_boundary = options.lock_boundary;
    params.collapse.chunk_faces = options.chunk_faces;
    // Border vertices that may not move under the collapse must not move under the filter either.
    params.filter.fix_boundary = params.filter.fix_boundary || options.lock_boundary;
    if (!metric_from_string(options.metric, params.collapse.metric))
    {
        spdlog::error("--metric: '{}' is neither 'hierarchical' nor 'gh'", options.metric);
        return kExitUsage;
    }
    if (Status status = validate(params); !status)
    {
        spdlog::error("{}", status.detail);
        return kExitUsage;
    }
    std::vector<LodTarget> lods;
    if (!options.lods.empty())
    {
        std::string error;
        if (!parse_lod_targets(options.lods, lods, error))
        {
            spdlog::error("--lods: {}", error);
            return kExitUsage;
        }
    }
    if (format_from_path(options.output) == MeshFormat::unknown)
    {
        return report_failure(
            Status::error(Errc::unknown_format,
                          options.output + ": unknown output format (use .obj, .ply or .off)"));
    }

    const auto load_start = std::chrono::steady_clock::now();
    auto loaded = read_mesh(options.input);
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    const double load_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
    Mesh& mesh = loaded->mesh;
    spdlog::info("read {}: {} vertices, {} faces", options.input, mesh.n_vertices(),
                 mesh.n_faces());

    // The report measures every output against the input as loaded (before filtering).
    std::optional<Mesh> input;
    if (!options.report_path.empty())
    {
        input = mesh;
    }

    ProgressLine line;
    const Progress progress{.report = [&line](std::string_view stage, double fraction)
                            {
                                line.update(stage, fraction);
                                return true;
                            }};
    auto result = simplify(mesh, params, lods, {}, &progress);
    line.finish();
    if (!result)
    {
        return report_failure(
            Status{result.status.code, options.input + ": " + result.status.detail});
    }
    const SimplifyReport& report = *result;
    spdlog::info(
        "filter: {} iterations, {:.3f} s; segment: {} planes, {} ungrouped faces, {:.3f} s; "
        "collapse: "
        "{} collapses, {:.3f} s",
        report.filter.iterations_run, report.filter_seconds, report.planes,
        report.segment.ungrouped_faces, report.segment_seconds, report.collapse.collapses,
        report.collapse_seconds);

    const auto save_start = std::chrono::steady_clock::now();
    nlohmann::json outputs = nlohmann::json::array();
    std::vector<const Mesh*> output_meshes;
    const WriteOptions write_options{.binary = !options.ascii};
    // The meshes and the report are one result: none is put in place unless all could be written.
    StagedFiles files;
    if (lods.empty())
    {
        if (Status written = files.write_mesh(mesh, options.output, write_options); !written)
        {
            return report_failure(written);
        }
        nlohmann::json entry = mesh_counts(mesh);
        entry["file"] = options.output;
        entry["max_quadric_error_m"] = report.collapse.max_error_m;
        outputs.push_back(entry);
        output_meshes.push_back(&mesh);
    }
    else
    {
        for (std::size_t k = 0; k < report.collapse.lods.size(); ++k)
        {
            const LodSnapshot& lod = report.collapse.lods[k];
            const std::filesystem::path path = lod_path(options.output, k);
            if (Status written = files.write_mesh(lod.mesh, path, write_options); !written)
            {
                return report_failure(written);
            }
            nlohmann::json entry = mesh_counts(lod.mesh);
            entry["file"] = path.string();
            entry["target_vertices"] = lod.target_vertices;
            entry["reached"] = lod.reached;
            entry["max_quadric_error_m"] = lod.max_error_m;
            outputs.push_back(entry);
            output_meshes.push_back(&lod.mesh);
        }
    }
    const double save_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - save_start).count();

    if (!options.report_path.empty())
    {
        const auto error_start = std::chrono::steady_clock::now();
        for (std::size_t k = 0; k < outputs.size(); ++k)
        {
            const auto error = measure_surface_error(*input, *output_meshes[k]);
            if (!error)
            {
                return report_failure(
                    Status{error.status.code, options.input + ": " + error.status.detail});
            }
            const double diagonal = error->bbox_diagonal;
            const DistanceStats& fit = error->reference_to_result;
            outputs[k]["error"] = {
                {"mean_m", fit.mean},
                {"rms_m", fit.rms},
                {"hausdorff_m", error->hausdorff},
                {"mean_symmetric_m", error->mean_symmetric},
                {"mean_pct", percent_of_diagonal(fit.mean, diagonal)},
                {"rms_pct", percent_of_diagonal(fit.rms, diagonal)},
                {"hausdorff_pct", percent_of_diagonal(error->hausdorff, diagonal)},
                {"bbox_diagonal_m", diagonal}};
        }
        const double error_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - error_start).count();
        const CollapseRejections& r = report.collapse.rejected;
        const nlohmann::json json = {
            {"input",
             {{"file", options.input},
              {"vertices", report.vertices_in},
              {"faces", report.faces_in}}},
            {"planes", report.planes},
            {"ungrouped_faces", report.segment.ungrouped_faces},
            {"metric", to_string(params.collapse.metric)},
            {"filtered", params.run_filter},
            {"regularized",
             {{"enabled", params.segment.regularize},
              {"horizontal", report.segment.planes_snapped_horizontal},
              {"vertical", report.segment.planes_snapped_vertical},
              {"azimuth", report.segment.planes_snapped_azimuth},
              {"main_azimuth_deg", report.segment.main_azimuth_deg},
              {"position_noise_m", report.segment.position_noise_m}}},
            {"target_vertices", report.collapse.target_vertices},
            {"collapses", report.collapse.collapses},
            {"relaxed_collapses", report.collapse.relaxed_collapses},
            {"blocking_flips", report.collapse.blocking_flips},
            {"cap_flips", report.collapse.cap_flips},
            {"chunks", report.collapse.chunks},
            {"chunk_collapses", report.collapse.chunk_collapses},
            {"unstuck_collapses", report.collapse.unstuck_collapses},
            {"rejected",
             {{"locked", r.locked},
              {"topology", r.topology},
              {"region", r.region},
              {"error", r.error},
              {"flip", r.flip},
              {"quality", r.quality}}},
            {"outputs", outputs},
            {"timing",
             {{"load_s", load_seconds},
              {"filter_s", report.filter_seconds},
              {"segment_s", report.segment_seconds},
              {"collapse_s", report.collapse_seconds},
              {"save_s", save_seconds},
              {"error_s", error_seconds}}},
        };
        if (Status written = files.write(options.report_path, json.dump(2) + "\n"); !written)
        {
            return report_failure(written);
        }
    }
    if (Status committed = files.commit(); !committed)
    {
        return report_failure(committed);
    }
    for (const auto& entry : outputs)
    {
        spdlog::info("wrote {} ({} vertices, {} faces)", entry["file"].get<std::string>(),
                     entry["vertices"].get<std::size_t>(), entry["faces"].get<std::size_t>());
    }
    return kExitOk;
}

}  // namespace

void add_simplify_command(CLI::App& app)
{
    auto options = std::make_shared<SimplifyOptions>();
    CLI::App* command = app.add_subcommand("simplify",
                                           "Filter, segment and simplify one mesh (Li & Nan 2021); "
                                           "default target 2 x planes vertices");
    command->add_option("IN", options->input, "Input mesh (OBJ, PLY, OFF, STL)")->required();
    command
        ->add_option(
            "OUT", options->output,
            "Output mesh (OBJ, PLY, OFF); with --lods, OUT_lod0, OUT_lod1, ... from fine to coarse")
        ->required();
    auto* vertices = command->add_option("--vertices", options->vertices,
                                         "Target vertex count (an upper bound)");
    auto* faces = command->add_option("--faces", options->faces, "Target face count");
    auto* ratio = command->add_option("--ratio", options->ratio,
                                      "Fraction of the input vertices to keep, (0,1]");
    command->add_option("--max-error", options->max_error_m,
                        "Refuse collapses above this quadric error (m)");
    vertices->excludes(faces)->excludes(ratio);
    faces->excludes(ratio);
    command->add_option("--lods", options->lods,
                        "LOD chain in one pass, e.g. 0.5,0.1,auto (ratios, counts, auto)");
    command->add_flag("--no-filter", options->no_filter, "Skip the filtering stage (ablation)");
    command->add_flag("--no-regularize", options->no_regularize,
                      "Keep the least-squares planes: no snapping to vertical, horizontal or the "
                      "main azimuth (ablation)");
    command
        ->add_option("--metric", options->metric,
                     "Quadric: hierarchical (paper) or gh (Garland-Heckbert)")
        ->check(CLI::IsMember({"hierarchical", "gh"}));
    command->add_option("--iterations", options->iterations, "Filter iterations");
    command->add_option("--theta", options->theta_deg, "Filter normal threshold (deg)");
    command->add_option("--angle", options->angle_deg, "Region growing angle tolerance (deg)");
    command->add_flag("--lock-boundary", options->lock_boundary,
                      "Never move or remove border vertices");
    command
        ->add_option("--chunk-faces", options->chunk_faces,
                     "Collapse meshes of at least 4 x N faces in chunks of about N faces "
                     "first, in parallel (0: never)")
        ->capture_default_str();
    command->add_flag("--ascii", options->ascii, "Write ASCII PLY");
    command->add_option("--report", options->report_path,
                        "Write a JSON report (counts, planes, timings, errors vs the input)");
    options->threads.add_to(*command);
    set_action(*command, options, run_simplify);
}

}  // namespace citylod::cli
