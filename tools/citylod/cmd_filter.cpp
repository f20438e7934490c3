// citylod filter IN OUT: feature-preserving filtering of a mesh (stage 1, paper section 3.1).

#include <numeric>

#include <spdlog/spdlog.h>

#include "citylod/core/filter.h"
#include "citylod/core/io.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct FilterOptions
{
    std::string input;
    std::string output;
    FilterParams params;
    std::string neighbourhood = "auto";
    bool keep_boundary = false;
    bool free_boundary = false;
    bool no_alpha = false;
    bool no_beta = false;
    bool ascii = false;
    ThreadOption threads;
};

int run_filter(FilterOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    if (!neighbourhood_from_string(options.neighbourhood, options.params.neighbourhood))
    {
        spdlog::error("--neighbourhood must be auto, topological or geometric, not '{}'",
                      options.neighbourhood);
        return kExitUsage;
    }
    options.params.fix_boundary = !options.free_boundary;
    options.params.use_alpha = !options.no_alpha;
    options.params.use_beta = !options.no_beta;
    if (const Status valid = validate(options.params); !valid)
    {
        spdlog::error("{}", valid.detail);
        return kExitUsage;
    }
    if (format_from_path(options.output) == MeshFormat::unknown)
    {
        return report_failure(
            Status::error(Errc::unknown_format,
                          options.output + ": unknown output format (use .obj, .ply or .off)"));
    }
    auto loaded = read_mesh(options.input);
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    Mesh& mesh = loaded->mesh;
    const auto report = filter(mesh, options.params);
    if (!report)
    {
        return report_failure(report.status);
    }
    const FilterReport& r = *report;
    const double seconds =
        std::accumulate(r.seconds_per_iteration.begin(), r.seconds_per_iteration.end(), 0.0);
    spdlog::info(
        "filtered {} faces on {} threads: {} iterations{} in {:.3f} s (+{:.3f} s setup, {:.1f} M "
        "face-iterations/s)",
        mesh.n_faces(), options.threads.count(), r.iterations_run,
        r.converged ? " (converged)" : "", seconds, r.setup_seconds,
        seconds > 0.0 ? static_cast<double>(mesh.n_faces()) * r.iterations_run / seconds * 1e-6
                      : 0.0);
    spdlog::info(
        "neighbourhood {} ({} geometric iterations, radius {:.4g} m); input normal dispersion "
        "{:.1f} deg",
        to_string(r.neighbourhood_used), r.geometric_iterations, r.geometric_radius_m,
        r.initial_dispersion_deg);
    spdlog::info("last iteration: max displacement {:.4g} m, mean {:.4g} m, sigma_dist {:.4g} m",
                 r.max_displacement_m, r.mean_displacement_m, r.sigma_dist_m);
    spdlog::info("{} fixed border vertices, {} degenerate faces", r.fixed_vertices,
                 r.degenerate_faces);
    const Status written = write_mesh(mesh, options.output, WriteOptions{.binary = !options.ascii});
    if (!written)
    {
        return report_failure(written);
    }
    spdlog::info("wrote {} ({} vertices, {} faces)", options.output, mesh.n_vertices(),
                 mesh.n_faces());
    return kExitOk;
}

}  // namespace

void add_filter_command(CLI::App& app)
{
    auto options = std::make_shared<FilterOptions>();
    CLI::App* command = app.add_subcommand(
        "filter", "Feature-preserving mesh filtering (bilateral normals + vertex update)");
    command->add_option("IN", options->input, "Input mesh (OBJ, PLY, OFF, STL)")->required();
    command->add_option("OUT", options->output, "Output mesh (OBJ, PLY, OFF)")->required();
    command
        ->add_option("--iterations", options->params.iterations, "Filter iterations (paper: 10-20)")
        ->capture_default_str();
    command->add_option("--theta", options->params.theta_deg, "Normal angle threshold theta (deg)")
        ->capture_default_str();
    command
        ->add_option("--neighbourhood", options->neighbourhood,
                     "auto (geometric while the input is crumpled), topological or geometric")
        ->capture_default_str();
    CLI::Option* keep =
        command->add_flag("--keep-boundary", options->keep_boundary,
                          "Keep border vertices in place (default; tiles still meet)");
    command->add_flag("--free-boundary", options->free_boundary, "Let border vertices move")
        ->excludes(keep);
    command
        ->add_option("--normal-passes", options->params.normal_passes,
                     "Normal filterings per iteration (paper: 1; 3 for heavy noise)")
        ->capture_default_str();
    command->add_flag("--no-alpha{false}", options->params.use_alpha,
                      "Ablation: spatial weight alpha = 1");
    command->add_flag("--no-beta{false}", options->params.use_beta,
                      "Ablation: normal weight beta = 1");
    command->add_flag("--ascii", options->ascii, "Write ASCII PLY instead of binary");
    options->threads.add_to(*command);
    set_action(*command, options, run_filter);
}

}  // namespace citylod::cli
