// citylod split CONFIG | --input PATH --out DIR [...]: opens a city input with the tiler and
// writes every building's mesh (and each tile's remainder) as it is handed to the simplifier,
// without simplifying, with a split.json index, for inspection.

#include <filesystem>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/run.h"
#include "citylod/tiler/city.h"

#include "cli.h"
#include "commands.h"
#include "run_flags.h"

namespace citylod::cli
{
namespace
{

namespace fs = std::filesystem;

struct SplitOptions
{
    RunFlags flags;
    std::string format = "obj";
    bool no_remainders = false;
};

// Building ids come from footprint attributes: keep file names portable.
std::string file_stem(const std::string& id, std::set<std::string>& used)
{
    std::string stem;
    for (char c : id)
    {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                          (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.' || c == '+';
        stem += keep ? c : '_';
    }
    if (stem.empty() || stem.front() == '.')
    {
        stem = "_" + stem;
    }
    std::string unique = stem;
    for (int k = 2; used.count(unique) != 0; ++k)
    {
        unique = stem + "~" + std::to_string(k);
    }
    used.insert(unique);
    return unique;
}

nlohmann::json box_json(const std::array<double, 6>& box)
{
    return nlohmann::json::array({box[0], box[1], box[2], box[3], box[4], box[5]});
}

std::size_t locked_count(const tiler::BuildingMesh& mesh)
{
    return static_cast<std::size_t>(
        std::count(mesh.locked_vertices.begin(), mesh.locked_vertices.end(), 1));
}

int run_split(SplitOptions& options)
{
    Result<config::RunConfig> config = options.flags.load();
    if (!config)
    {
        return report_failure(config.status);
    }
    const tiler::CityInputSpec spec = scheduler::city_input_spec(*config);
    // As `citylod run` opens it: on an arena of `threads`, so --threads 1 means one core.
    Result<std::shared_ptr<const tiler::City>> opened = scheduler::open_city(*config);
    if (!opened)
    {
        return report_failure(opened.status);
    }
    const tiler::City& city = **opened;
    const fs::path out = config->resolve(config->output.folder);
    // The meshes are put in place with split.json, or not at all: a folder never holds a partial
    // split that its index does not describe, and a failed split leaves no empty folders.
    StagedFiles files;
    Status created = files.create_folders(out / "buildings");
    if (created && !options.no_remainders)
    {
        created = files.create_folders(out / "remainders");
    }
    if (!created)
    {
        return report_failure(created);
    }
    const std::string extension = "." + options.format;
    const tiler::GeoReference& georef = city.georeference();
    nlohmann::ordered_json index;
    index["input"] = spec.input.string();
    index["split"] = tiler::to_string(spec.split);
    index["crs"] = georef.crs;
    index["epsg"] = georef.epsg;
    index["origin"] = georef.origin;
    index["local"] = georef.local;
    index["weld_tolerance_m"] = city.weld_tolerance_m();
    index["warnings"] = city.warnings();
    index["buildings"] = nlohmann::ordered_json::array();
    std::set<std::string> used;
    std::size_t failed = 0;
    for (std::size_t i = 0; i < city.buildings().size(); ++i)
    {
        const tiler::BuildingRef& ref = city.buildings()[i];
        nlohmann::ordered_json entry;
        entry["id"] = ref.id;
        entry["owner_tile"] = ref.owner_tile;
        entry["source_tiles"] = ref.source_tiles;
        entry["bbox"] = box_json(ref.bbox);
        nlohmann::ordered_json attributes = nlohmann::ordered_json::object();
        for (const auto& [name, value] : ref.attributes)
        {
            attributes[name] = value;
        }
        entry["attributes"] = attributes;
        Result<tiler::BuildingMesh> mesh = city.load_building(i);
        if (!mesh)
        {
            spdlog::error("{}", mesh.status.detail);
            entry["status"] = "failed";
            entry["error"] = mesh.status.detail;
            ++failed;
        }
        else
        {
            const std::string file = "buildings/" + file_stem(ref.id, used) + extension;
            const Status written = files.write_mesh(mesh->mesh, out / file);
            if (!written)
            {
                return report_failure(written);
            }
            entry["status"] = "ok";
            entry["file"] = file;
            entry["vertices"] = mesh->mesh.n_vertices();
            entry["faces"] = mesh->mesh.n_faces();
            entry["locked_vertices"] = locked_count(*mesh);
        }
        index["buildings"].push_back(entry);
    }
    index["tiles"] = nlohmann::ordered_json::array();
    for (std::size_t t = 0; t < city.tiles().size(); ++t)
    {
        const tiler::TileRef& tile = city.tiles()[t];
        nlohmann::ordered_json entry;
        entry["name"] = tile.name;
        entry["faces"] = tile.face_count;
        entry["bbox"] = box_json(tile.bbox);
        if (!options.no_remainders)
        {
            Result<tiler::BuildingMesh> rest = city.load_remainder(t);
            if (!rest)
            {
                spdlog::error("{}", rest.status.detail);
                entry["error"] = rest.status.detail;
                ++failed;
            }
            else if (rest->mesh.n_faces() > 0)
            {
                const std::string file = "remainders/" + file_stem(tile.name, used) + extension;
                const Status written = files.write_mesh(rest->mesh, out / file);
                if (!written)
                {
                    return report_failure(written);
                }
                entry["remainder"] = file;
                entry["remainder_faces"] = rest->mesh.n_faces();
                entry["locked_vertices"] = locked_count(*rest);
            }
        }
        index["tiles"].push_back(entry);
    }
    Status written = files.write(out / "split.json", index.dump(2) + "\n");
    if (written)
    {
        written = files.commit();
    }
    if (!written)
    {
        return report_failure(written);
    }
    spdlog::info("wrote {} buildings{} to {}", city.buildings().size() - failed,
                 options.no_remainders ? "" : " and the tile remainders", out.string());
    if (failed > 0)
    {
        spdlog::error("{} buildings or remainders failed", failed);
        return kExitFailure;
    }
    return kExitOk;
}

}  // namespace

void add_split_command(CLI::App& app)
{
    auto options = std::make_shared<SplitOptions>();
    CLI::App* command = app.add_subcommand(
        "split",
        "Split a city input into its buildings and write their meshes unsimplified (inspection)");
    options->flags.add_to(*command);
    command->add_option("--format", options->format, "Mesh format of the written files")
        ->check(CLI::IsMember({"obj", "ply", "off"}));
    command->add_flag("--no-remainders", options->no_remainders,
                      "Do not write the per-tile remainders (terrain, vegetation)");
    set_action(*command, options, run_split);
}

}  // namespace citylod::cli
