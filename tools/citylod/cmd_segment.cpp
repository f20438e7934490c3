// citylod segment IN OUT.ply: filter, extract the planar regions (paper section 3.2) and write the
// mesh with per-face region ids and colours, optionally the planes as JSON.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "citylod/core/filter.h"
#include "citylod/core/io.h"
#include "citylod/core/segment.h"
#include "citylod/core/simplify.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct SegmentOptions
{
    std::string input;
    std::string output;
    std::string planes;
    bool no_filter = false;
    bool no_regularize = false;
    double angle_deg = SegmentParams{}.angle_tolerance_deg;
    ThreadOption threads;
};

// A colour per region that depends on the region id only: hues spaced by the golden angle, so
// neighbouring ids (often neighbouring regions) differ strongly.
std::array<std::uint8_t, 3> region_colour(std::int32_t region)
{
    if (region < 0)
    {
        return {128, 128, 128};
    }
    const double golden = 0.6180339887498949;
    const double hue = std::fmod(0.1 + golden * static_cast<double>(region), 1.0) * 6.0;
    const double saturation = region % 2 == 0 ? 0.65 : 0.85;
    const double value = region % 3 == 0 ? 0.95 : 0.8;
    const double chroma = value * saturation;
    const double x = chroma * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0));
    std::array<double, 3> rgb{0.0, 0.0, 0.0};
    switch (static_cast<int>(hue))
    {
        case 0:
            rgb = {chroma, x, 0.0};
            break;
        case 1:
            rgb = {x, chroma, 0.0};
            break;
        case 2:
            rgb = {0.0, chroma, x};
            break;
        case 3:
            rgb = {0.0, x, chroma};
            break;
        case 4:
            rgb = {x, 0.0, chroma};
            break;
        default:
            rgb = {chroma, 0.0, x};
            break;
    }
    const double m = value - chroma;
    std::array<std::uint8_t, 3> out{};
    for (std::size_t k = 0; k < 3; ++k)
    {
        out[k] = static_cast<std::uint8_t>(std::lround(255.0 * (rgb[k] + m)));
    }
    return out;
}

// Planes in world coordinates: mesh points are relative to mesh_origin, so n.(x - o) + d = 0
// becomes n.x + (d - n.o) = 0.
nlohmann::json planes_json(const Structure& structure, const Vec3d& origin)
{
    nlohmann::json planes = nlohmann::json::array();
    for (const Region& region : structure.regions)
    {
        const Vec3d& n = region.plane.normal;
        planes.push_back({{"normal", {n[0], n[1], n[2]}},
                          {"d", region.plane.d - OpenMesh::dot(n, origin)},
                          {"area", region.area_m2},
                          {"faces", region.faces}});
    }
    return {{"planes", planes}, {"ungrouped_faces", structure.stats.ungrouped_faces}};
}

int run_segment(SegmentOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    if (format_from_path(options.output) != MeshFormat::ply)
    {
        return report_failure(Status::error(
            Errc::unknown_format,
            options.output + ": segment writes PLY (per-face region and colour), use .ply"));
    }
    SegmentParams params{.angle_tolerance_deg = options.angle_deg,
                         .regularize = !options.no_regularize};
    if (const Status valid = validate(params); !valid)
    {
        spdlog::error("{}", valid.detail);
        return kExitUsage;
    }
    auto loaded = read_mesh(options.input);
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    Mesh& mesh = loaded->mesh;

    std::vector<Vec3d> normals;
    if (!options.no_filter)
    {
        auto filtered = filter(mesh);
        if (!filtered)
        {
            return report_failure(filtered.status);
        }
        normals = std::move(filtered->face_normals);
        params = segment_params_after_filter(params, *filtered);
        double seconds = 0.0;
        for (const double s : filtered->seconds_per_iteration)
        {
            seconds += s;
        }
        spdlog::info("filtered: {} iterations, {:.2f} s", filtered->iterations_run, seconds);
    }
    auto segmented = segment(mesh, normals, params);
    if (!segmented)
    {
        return report_failure(segmented.status);
    }
    const Structure& structure = *segmented;
    const SegmentStats& stats = structure.stats;
    spdlog::info(
        "segmented: {} planes ({} coarse, {} small reassigned, {} small ungrouped, {} merged), {} "
        "ungrouped faces, {} contour edges, {} + {} vertices projected, {:.2f} s",
        stats.regions, stats.coarse_regions, stats.small_regions_reassigned,
        stats.small_regions_ungrouped, stats.regions_merged, stats.ungrouped_faces,
        stats.contour_edges, stats.contour_vertices_projected, stats.corner_vertices_projected,
        stats.seconds);
    if (params.regularize)
    {
        spdlog::info(
            "regularized: {} planes horizontal, {} vertical, {} to the main azimuth {:.2f} deg "
            "(position noise {:.4g} m)",
            stats.planes_snapped_horizontal, stats.planes_snapped_vertical,
            stats.planes_snapped_azimuth, stats.main_azimuth_deg, stats.position_noise_m);
    }
    spdlog::debug(
        "thresholds: angle {} deg, min area {:.4g} m2, min width {:.4g} m, fit {:.4g} m, merge {} "
        "deg / {:.4g} m, max projection {:.4g} m (mean edge {:.4g} m, bbox diagonal {:.4g} m)",
        stats.angle_tolerance_deg, stats.min_region_area_m2, stats.min_region_width_m,
        stats.fit_threshold_m, stats.merge_angle_deg, stats.merge_offset_m, stats.max_projection_m,
        stats.mean_edge_length_m, stats.bbox_diagonal_m);

    std::vector<std::array<std::uint8_t, 3>> colours(structure.face_region.size());
    for (std::size_t f = 0; f < colours.size(); ++f)
    {
        colours[f] = region_colour(structure.face_region[f]);
    }
    // The mesh and its planes file are one result: neither is put in place unless both are written.
    StagedFiles files;
    const Status written =
        files.write_mesh(mesh, options.output,
                         WriteOptions{.face_region = structure.face_region, .face_color = colours});
    if (!written)
    {
        return report_failure(written);
    }
    if (!options.planes.empty())
    {
        const std::string text = planes_json(structure, mesh_origin(mesh)).dump(2) + "\n";
        if (const Status saved = files.write(options.planes, text); !saved)
        {
            return report_failure(saved);
        }
    }
    if (const Status committed = files.commit(); !committed)
    {
        return report_failure(committed);
    }
    spdlog::info("wrote {} ({} faces){}", options.output, mesh.n_faces(),
                 options.planes.empty() ? "" : " and " + options.planes);
    return kExitOk;
}

}  // namespace

void add_segment_command(CLI::App& app)
{
    auto options = std::make_shared<SegmentOptions>();
    CLI::App* command = app.add_subcommand(
        "segment", "Filter a mesh and extract its planar regions (PLY with per-face region ids)");
    command->add_option("IN", options->input, "Input mesh (OBJ, PLY, OFF, STL)")->required();
    command->add_option("OUT", options->output, "Output mesh (.ply) with face region and colour")
        ->required();
    command->add_option("--planes", options->planes,
                        "Also write the region planes as JSON (world coordinates)");
    command->add_flag("--no-filter", options->no_filter,
                      "Segment the input as is (no feature-preserving filtering first)");
    command->add_flag("--no-regularize", options->no_regularize,
                      "Keep the least-squares planes: no snapping to vertical, horizontal or the "
                      "main azimuth (ablation)");
    command->add_option("--angle", options->angle_deg,
                        "Region growing angle tolerance in degrees (default 15)");
    options->threads.add_to(*command);
    set_action(*command, options, run_segment);
}

}  // namespace citylod::cli
