// citylod gen: seeded test data with ground truth: a synthetic building (SHAPE OUT_PREFIX), real
// LoD2 buildings from CityJSON (--from-cityjson FILE OUT_PREFIX), or a tiled, georeferenced city
// export (--city OUT_DIR).

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/gen/cityjson.h"
#include "citylod/gen/tiled_city.h"
#include "citylod/gen/truth_planes.h"
#include "citylod/synth/building.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct GenOptions
{
    std::vector<std::string> args;  // SHAPE OUT_PREFIX, or OUT_PREFIX with --from-cityjson
    std::optional<double> noise;
    double edge_m = 0.4;
    double jitter = 0.3;
    std::uint64_t seed = 1;
    std::size_t vertices = 0;
    std::optional<std::size_t> outliers;
    std::string format = "obj";
    std::string cityjson;
    std::vector<std::string> building_ids;
    std::size_t max_buildings = 0;

    std::string city;
    std::string tiles = "3x2";
    double tile_size_m = 60.0;
    double lot_size_m = 20.0;
    std::size_t buildings = 0;
    std::string crs = "EPSG:7415";
    std::string origin;
    std::string footprint_crs;
    std::string grid_offset;
    double border_jitter_m = 1e-5;
    std::optional<double> ground_edge_m;
    int decimals = -1;
    std::string shapes;
    bool keep_positions = false;
    bool coarse_lod = false;
    bool data_folder = false;
    bool disconnected_ground = false;
    bool building_meshes = false;
    bool fixed_yaw = false;
    ThreadOption threads;
};

std::vector<std::string> split(const std::string& text, char separator)
{
    std::vector<std::string> parts;
    std::stringstream stream(text);
    std::string part;
    while (std::getline(stream, part, separator))
    {
        parts.push_back(part);
    }
    return parts;
}

bool parse_numbers(const std::string& text, char separator, std::size_t count,
                   std::vector<double>& out)
{
    out.clear();
    for (const std::string& part : split(text, separator))
    {
        try
        {
            std::size_t used = 0;
            const double value = std::stod(part, &used);
            if (used != part.size() || !std::isfinite(value))
            {
                return false;
            }
            out.push_back(value);
        }
        catch (const std::exception&)
        {
            return false;
        }
    }
    return out.size() == count;
}

int usage(const std::string& message)
{
    spdlog::error("{}", message);
    return kExitUsage;
}

// Writes the noisy mesh, the clean truth and the planes file; on a failure none is put in place
// and files of an earlier run under the same names are left as they were.
int write_outputs(const synth::SyntheticBuilding& building, const std::string& prefix,
                  const std::string& format,
                  const std::vector<std::pair<std::string, std::string>>& info)
{
    const std::string noisy = prefix + "_noisy." + format;
    const std::string truth = prefix + "_truth." + format;
    const std::string planes = prefix + "_planes.json";
    StagedFiles files;
    for (const auto& [mesh, path] : {std::pair{&building.noisy, noisy}, {&building.clean, truth}})
    {
        if (const Status written = files.write_mesh(*mesh, path); !written)
        {
            return report_failure(written);
        }
    }
    const std::string text = gen::truth_planes_json(building, mesh_origin(building.clean), info);
    if (const Status written = files.write(planes, text); !written)
    {
        return report_failure(written);
    }
    if (const Status committed = files.commit(); !committed)
    {
        return report_failure(committed);
    }
    std::size_t ungrouped = 0;
    for (const int plane : building.face_plane)
    {
        ungrouped += plane < 0 ? 1U : 0U;
    }
    spdlog::info(
        "wrote {}, {} and {} ({} vertices, {} faces, {} truth planes, {} faces on none, "
        "mean edge {:.4g} m)",
        noisy, truth, planes, building.noisy.n_vertices(), building.noisy.n_faces(),
        building.planes.size(), ungrouped, building.mean_edge_length_m);
    return kExitOk;
}

int run_city(const GenOptions& options, gen::TiledCitySpec spec)
{
    std::vector<double> numbers;
    const std::vector<std::string> tiles = split(options.tiles, 'x');
    if (tiles.size() != 2 || !parse_numbers(tiles[0] + "," + tiles[1], ',', 2, numbers) ||
        numbers[0] != std::floor(numbers[0]) || numbers[1] != std::floor(numbers[1]))
    {
        return usage("--tiles: expected COLUMNSxROWS, e.g. 3x2, got '" + options.tiles + "'");
    }
    spec.tiles_x = static_cast<int>(numbers[0]);
    spec.tiles_y = static_cast<int>(numbers[1]);
    spec.tile_size_m = options.tile_size_m;
    spec.lot_size_m = options.lot_size_m;
    spec.building_count = options.buildings;
    spec.crs = options.crs;
    spec.footprint_crs = options.footprint_crs;
    spec.border_jitter_m = options.border_jitter_m;
    spec.obj_decimals = options.decimals;
    spec.ground_edge_length_m = options.ground_edge_m.value_or(0.0);
    spec.keep_positions = options.keep_positions;
    spec.write_coarse_lod = options.coarse_lod;
    spec.data_folder = options.data_folder;
    spec.connect_ground = !options.disconnected_ground;
    spec.write_building_meshes = options.building_meshes;
    spec.random_yaw = !options.fixed_yaw;
    if (!options.origin.empty())
    {
        if (!parse_numbers(options.origin, ',', 3, numbers))
        {
            return usage("--origin: expected x,y,z, got '" + options.origin + "'");
        }
        spec.srs_origin = std::array<double, 3>{numbers[0], numbers[1], numbers[2]};
    }
    if (!options.grid_offset.empty())
    {
        if (!parse_numbers(options.grid_offset, ',', 2, numbers))
        {
            return usage("--grid-offset: expected dx,dy, got '" + options.grid_offset + "'");
        }
        spec.grid_offset_m = {numbers[0], numbers[1]};
    }
    if (!options.shapes.empty())
    {
        spec.shapes.clear();
        for (const std::string& name : split(options.shapes, ','))
        {
            synth::Shape shape{};
            if (!synth::shape_from_string(name, shape))
            {
                return usage("--shapes: unknown shape '" + name + "'");
            }
            spec.shapes.push_back(shape);
        }
    }
    if (!options.cityjson.empty())
    {
        spec.source = gen::CitySource::cityjson;
        spec.cityjson = options.cityjson;
        spec.building_ids = options.building_ids;
        spec.max_buildings = options.max_buildings;
    }
    if (const Status valid = gen::validate(spec); !valid)
    {
        return usage(valid.detail);
    }
    auto truth = gen::write_tiled_city(spec, options.city);
    if (!truth)
    {
        return report_failure(truth.status);
    }
    std::size_t faces = 0;
    for (const auto& tile : truth->tiles)
    {
        faces += tile.faces;
    }
    spdlog::info("wrote {}: {} tiles, {} buildings, {} faces, {} (origin {}, {}, {})", options.city,
                 truth->tiles.size(), truth->buildings.size(), faces, truth->crs,
                 truth->srs_origin[0], truth->srs_origin[1], truth->srs_origin[2]);
    return kExitOk;
}

int run_gen(GenOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    if (options.format != "obj" && options.format != "ply" && options.format != "off")
    {
        return usage("--format: obj, ply or off, got '" + options.format + "'");
    }
    synth::BuildingSpec spec;
    spec.edge_length_m = options.edge_m;
    spec.noise_ratio = options.noise.value_or(0.2);
    spec.jitter_ratio = options.jitter;
    spec.seed = options.seed;
    spec.target_vertices = options.vertices;
    spec.outlier_count = options.outliers.value_or(0);
    if (!(spec.edge_length_m > 0.0) || !(spec.noise_ratio >= 0.0) || !(spec.jitter_ratio >= 0.0) ||
        !(spec.jitter_ratio < 1.0))
    {
        return usage("--edge must be > 0, --noise >= 0 and --jitter in [0, 1)");
    }

    if (!options.city.empty())
    {
        if (!options.args.empty())
        {
            return usage("--city OUT_DIR takes no positional argument");
        }
        gen::TiledCitySpec city;
        city.edge_length_m = spec.edge_length_m;
        city.noise_ratio = options.noise.value_or(0.0);
        city.jitter_ratio = spec.jitter_ratio;
        city.seed = spec.seed;
        return run_city(options, city);
    }

    if (!options.cityjson.empty())
    {
        if (options.args.size() != 1)
        {
            return usage("--from-cityjson FILE takes one positional argument: OUT_PREFIX");
        }
        auto model = gen::read_cityjson(
            options.cityjson, gen::CityJsonOptions{.building_ids = options.building_ids,
                                                   .max_buildings = options.max_buildings});
        if (!model)
        {
            return report_failure(model.status);
        }
        double worst = 0.0;
        for (const auto& building : model->buildings)
        {
            worst = std::max(worst, building.max_plane_residual_m);
        }
        spdlog::info(
            "read {} buildings (CityJSON {}), largest corner distance to its planes "
            "{:.3g} m",
            model->buildings.size(), model->version, worst);
        const synth::SyntheticBuilding building = gen::densify_buildings(*model, spec);
        return write_outputs(building, options.args[0], options.format,
                             {{"source", "cityjson"},
                              {"file", std::filesystem::path(options.cityjson).filename().string()},
                              {"buildings", std::to_string(model->buildings.size())}});
    }

    if (options.args.size() != 2)
    {
        return usage(
            "expected SHAPE OUT_PREFIX (or --from-cityjson FILE OUT_PREFIX, or --city "
            "OUT_DIR)");
    }
    const std::string& name = options.args[0];
    if (name == "paper_torus")
    {
        // Table 3 of the paper; explicit --noise / --vertices / --outliers still win.
        const synth::BuildingSpec paper = synth::paper_torus_spec(options.seed);
        spec.shape = paper.shape;
        spec.noise_ratio = options.noise.value_or(paper.noise_ratio);
        spec.target_vertices = options.vertices > 0 ? options.vertices : paper.target_vertices;
    }
    else if (!synth::shape_from_string(name, spec.shape))
    {
        return usage("unknown shape '" + name +
                     "' (plane, flat, gable, hip, l_shape, dormers, tower, dome, block, torus, "
                     "faceted_torus, paper_torus)");
    }
    synth::SyntheticBuilding building;
    try
    {
        building = synth::make_building(spec);
    }
    catch (const std::invalid_argument& error)
    {
        return usage(std::string("--vertices: ") + error.what());
    }
    return write_outputs(
        building, options.args[1], options.format,
        {{"source", "synth"}, {"shape", name}, {"seed", std::to_string(spec.seed)}});
}

}  // namespace

void add_gen_command(CLI::App& app)
{
    auto options = std::make_shared<GenOptions>();
    CLI::App* command = app.add_subcommand(
        "gen",
        "Generate noisy test meshes with ground truth: a synthetic building, real LoD2 "
        "buildings from CityJSON, or a tiled city export");
    command->add_option("ARGS", options->args,
                        "SHAPE OUT_PREFIX, or OUT_PREFIX with --from-cityjson; writes "
                        "OUT_PREFIX_noisy.obj, OUT_PREFIX_truth.obj, OUT_PREFIX_planes.json");
    command->add_option("--noise", options->noise,
                        "Gaussian noise along the normal, fraction of the mean edge (default 0.2; "
                        "0.3 for paper_torus; 0 for --city)");
    command->add_option("--edge", options->edge_m, "Target edge length in metres (default 0.4)");
    command->add_option("--jitter", options->jitter,
                        "Tangential jitter of the triangulation, in [0, 1) (default 0.3)");
    command->add_option("--seed", options->seed, "Seed (default 1)");
    command->add_option("--vertices", options->vertices,
                        "Densify to exactly this many vertices instead of to --edge");
    command->add_option("--outliers", options->outliers,
                        "Vertices moved by 3 mean edges along their normal (default 0)");
    command->add_option("--format", options->format, "obj (default), ply or off");
    command->add_option("--from-cityjson", options->cityjson,
                        "Real buildings from a CityJSON file (finest LoD) as the truth");
    command
        ->add_option("--building", options->building_ids,
                     "Only this CityJSON building (repeatable, or ID,ID,...)")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->delimiter(',');
    command->add_option("--max-buildings", options->max_buildings,
                        "At most this many CityJSON buildings, in id order");
    command->add_option("--city", options->city,
                        "Write a tiled city export (tiles, metadata.xml, footprints, truth.json) "
                        "into this folder");
    command->add_option("--tiles", options->tiles, "Tiles as COLUMNSxROWS (default 3x2)");
    command->add_option("--tile-size", options->tile_size_m, "Tile size in metres (default 60)");
    command->add_option("--lot-size", options->lot_size_m,
                        "Spacing of the lots buildings stand on, in metres (default 20)");
    command->add_option("--buildings", options->buildings,
                        "Number of synthetic buildings (default: every lot)");
    command->add_option("--crs", options->crs, "CRS of the export (default EPSG:7415)");
    command->add_option("--origin", options->origin, "SRSOrigin x,y,z in the CRS");
    command->add_option("--footprint-crs", options->footprint_crs,
                        "CRS of the footprint layers (default: the export's horizontal CRS)");
    command->add_option("--grid-offset", options->grid_offset,
                        "Move the tile grid by dx,dy metres (the city stays)");
    command->add_option("--border-jitter", options->border_jitter_m,
                        "Per-tile displacement of border vertex copies in metres (default 1e-5)");
    command->add_option("--ground-edge", options->ground_edge_m,
                        "Target edge length of the ground (default: --edge)");
    command->add_option("--decimals", options->decimals,
                        "Decimals of tile coordinates (default: 17 significant digits)");
    command->add_option("--shapes", options->shapes,
                        "Synthetic shapes of the lots, comma-separated (default "
                        "flat,gable,hip,l_shape,dormers)");
    command->add_flag("--keep-positions", options->keep_positions,
                      "CityJSON city: keep the real positions instead of a compact lattice");
    command->add_flag("--coarse-lod", options->coarse_lod,
                      "Also write a coarser level per tile (<tile>_L16.obj)");
    command->add_flag("--data-folder", options->data_folder, "Put the tiles under Data/");
    command->add_flag("--disconnected-ground", options->disconnected_ground,
                      "The ground keeps its own copies of the footprint outline vertices");
    command->add_flag("--building-meshes", options->building_meshes,
                      "Also write truth/<id>_clean.obj and truth/<id>_noisy.obj");
    command->add_flag("--no-yaw", options->fixed_yaw, "Do not rotate the lot buildings");
    options->threads.add_to(*command);
    set_action(*command, options, run_gen);
}

}  // namespace citylod::cli
