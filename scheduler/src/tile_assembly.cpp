#include "detail/tile_assembly.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include <tbb/parallel_for.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/output_3dtiles.h"

#include "detail/lod_surfaces.h"
#include "detail/output_glb.h"
#include "detail/output_names.h"
#include "detail/plain_gh.h"

namespace citylod::scheduler::detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct OwnedBuilding
{
    std::array<double, 3> origin{};
    //! Per LOD the first file the mesh reader knows (obj, ply); empty: read `surfaces`.
    std::vector<std::string> lod_files;
    std::string surfaces;
    std::size_t vertices_in = 0;
    std::vector<std::size_t> lod_vertices;
};

// Appends \p part to \p merged, its points shifted by \p offset (part frame -> tile frame).
void append_mesh(Mesh& merged, const Mesh& part, const Vec3d& offset)
{
    std::vector<VertexHandle> remap(part.n_vertices());
    for (auto v : part.vertices())
    {
        remap[static_cast<std::size_t>(v.idx())] = merged.add_vertex(part.point(v) + offset);
    }
    for (auto f : part.faces())
    {
        std::array<VertexHandle, 3> corners;
        std::size_t k = 0;
        for (auto v : part.fv_range(f))
        {
            corners[k++] = remap[static_cast<std::size_t>(v.idx())];
        }
        merged.add_face(corners[0], corners[1], corners[2]);
    }
}

std::array<double, 3> tile_origin(const std::array<double, 6>& bbox)
{
    return {std::round(0.5 * (bbox[0] + bbox[3])) + 0.0,
            std::round(0.5 * (bbox[1] + bbox[4])) + 0.0, std::floor(bbox[2]) + 0.0};
}

struct TileOutcome
{
    OrderedJson entry;
    Status io;  // a write failure: stops the run
};

TileOutcome assemble_one(const config::RunConfig& config, const tiler::City& city,
                         std::size_t tile_index, const std::filesystem::path& out_dir,
                         const std::vector<std::pair<std::string, OwnedBuilding>>& owned)
{
    const auto start = Clock::now();
    const tiler::TileRef& tile = city.tiles()[tile_index];
    const std::array<double, 3> origin = tile_origin(tile.bbox);
    TileOutcome outcome;
    OrderedJson& entry = outcome.entry;
    entry["name"] = tile.name;
    entry["status"] = "failed";
    entry["error"] = nullptr;
    entry["origin"] = origin;
    OrderedJson ids = OrderedJson::array();
    for (const auto& [id, building] : owned)
    {
        ids.push_back(id);
    }
    entry["buildings"] = ids;
    entry["remainder"] = nullptr;
    entry["lods"] = OrderedJson::array();

    // The LOD count of the run: every ok building has one file per LOD.
    std::size_t lod_count = std::max<std::size_t>(config.lods.size(), 1);
    for (const auto& [id, building] : owned)
    {
        lod_count = std::min(lod_count, building.lod_files.size());
    }

    // The terrain keeps, LOD by LOD, the share of vertices the tile's buildings kept.
    std::vector<LodTarget> terrain_lods;
    std::size_t in_total = 0;
    for (const auto& [id, building] : owned)
    {
        in_total += building.vertices_in;
    }
    for (std::size_t k = 0; k < lod_count; ++k)
    {
        double ratio = kPlainGhAutoRatio;
        if (in_total > 0)
        {
            std::size_t kept = 0;
            for (const auto& [id, building] : owned)
            {
                kept += building.lod_vertices[k];
            }
            ratio = static_cast<double>(kept) / static_cast<double>(in_total);
        }
        else if (k < config.lods.size() && config.lods[k].kind == LodTarget::Kind::ratio)
        {
            ratio = config.lods[k].value;
        }
        terrain_lods.push_back({LodTarget::Kind::ratio, std::clamp(ratio, 1e-6, 1.0)});
    }

    auto remainder = city.load_remainder(tile_index);
    if (!remainder)
    {
        entry["error"] = "remainder: " + remainder.status.detail;
        return outcome;
    }
    std::vector<Mesh> terrain(lod_count);
    entry["remainder"] = {{"vertices", remainder->mesh.n_vertices()},
                          {"faces", remainder->mesh.n_faces()}};
    if (remainder->mesh.n_faces() > 0)
    {
        SimplifyParams params = config.simplify;
        params.collapse.lock_boundary = true;
        std::vector<std::uint8_t> locks(remainder->locked_vertices.begin(),
                                        remainder->locked_vertices.end());
        locks.resize(remainder->mesh.n_vertices(), 0);
        Mesh& mesh = remainder->mesh;
        auto simplified = simplify_plain_gh(mesh, params, terrain_lods, locks, nullptr);
        if (!simplified)
        {
            entry["error"] = "remainder: " + simplified.status.detail;
            return outcome;
        }
        for (std::size_t k = 0; k < lod_count && k < simplified->collapse.lods.size(); ++k)
        {
            terrain[k] = std::move(simplified->collapse.lods[k].mesh);
        }
    }

    const Vec3d frame(origin[0], origin[1], origin[2]);
    const std::string folder = "tiles/" + output_name(tile.name);
    std::error_code created;
    std::filesystem::create_directories(out_dir / folder, created);
    for (std::size_t k = 0; k < lod_count; ++k)
    {
        Mesh merged;
        set_mesh_origin(merged, Vec3d(0.0, 0.0, 0.0));
        for (const auto& [id, building] : owned)
        {
            std::optional<Mesh> part;
            Status read_status;
            if (!building.lod_files[k].empty())
            {
                ReadOptions options;
                options.recentre = false;
                auto lod = read_mesh(out_dir / building.lod_files[k], options);
                read_status = lod.status;
                if (lod)
                {
                    part = std::move(lod->mesh);
                }
            }
            else
            {
                auto stored = read_lod_surfaces(out_dir / building.surfaces, Vec3d(0.0, 0.0, 0.0));
                read_status = stored.status;
                if (stored && k < stored->size())
                {
                    part = std::move((*stored)[k].mesh);
                }
                else if (stored)
                {
                    read_status = Status::error(
                        Errc::parse_error, building.surfaces + ": no LOD " + std::to_string(k));
                }
            }
            if (!part)
            {
                entry["error"] = "building " + id + ": " + read_status.detail;
                entry["lods"] = OrderedJson::array();
                return outcome;
            }
            const Vec3d offset(building.origin[0] - origin[0], building.origin[1] - origin[1],
                               building.origin[2] - origin[2]);
            append_mesh(merged, *part, offset + mesh_origin(*part));
        }
        const std::size_t terrain_vertices = terrain[k].n_vertices();
        const std::size_t terrain_faces = terrain[k].n_faces();
        if (terrain_faces > 0)
        {
            append_mesh(merged, terrain[k], mesh_origin(terrain[k]) - frame);
        }
        OrderedJson lod = OrderedJson::object();
        lod["file"] = nullptr;
        lod["files"] = OrderedJson::array();
        lod["vertices"] = merged.n_vertices();
        lod["faces"] = merged.n_faces();
        lod["remainder_vertices"] = terrain_vertices;
        lod["remainder_faces"] = terrain_faces;
        if (merged.n_faces() > 0)
        {
            for (config::OutputFormat format : config.output.formats)
            {
                if (!config::is_mesh_format(format))
                {
                    continue;
                }
                const std::string file =
                    folder + "/lod" + std::to_string(k) + config::extension(format);
                WriteOptions options;
                options.binary = config.output.ply_binary;
                options.ply_comment = "citylod mesh, tile frame (manifest tiles[].origin)";
                const Status written =
                    format == config::OutputFormat::glb
                        ? write_glb(merged, {}, out_dir / file,
                                    detail::glb_options(config.output.glb_compression))
                        : write_mesh(merged, out_dir / file, options);
                if (!written)
                {
                    outcome.io = written;
                    return outcome;
                }
                lod["files"].push_back(file);
            }
            lod["file"] = lod["files"][0];
        }
        entry["lods"].push_back(lod);
    }
    entry["status"] = "ok";
    entry["timing"] = {{"total_s", std::chrono::duration<double>(Clock::now() - start).count()}};
    return outcome;
}

}  // namespace

Result<std::vector<OrderedJson>> assemble_tiles(const config::RunConfig& config,
                                                const tiler::City& city,
                                                const std::filesystem::path& out_dir,
                                                const std::vector<OrderedJson>& buildings)
{
    const auto& tiles = city.tiles();
    std::vector<std::size_t> chosen;
    for (std::size_t t = 0; t < tiles.size(); ++t)
    {
        const auto& only = config.select.tiles;
        if (only.empty() || std::find(only.begin(), only.end(), tiles[t].name) != only.end())
        {
            chosen.push_back(t);
        }
    }
    std::map<std::string, std::vector<std::pair<std::string, OwnedBuilding>>> owned;
    for (const OrderedJson& building : buildings)
    {
        if (building.value("status", "") != "ok" || !building["owner_tile"].is_string())
        {
            continue;
        }
        OwnedBuilding item;
        item.origin = building["origin"].get<std::array<double, 3>>();
        item.vertices_in = building["input"]["vertices"].get<std::size_t>();
        item.surfaces = building.value("surfaces", "");
        for (const auto& lod : building["lods"])
        {
            std::string readable;
            for (const auto& file : lod["files"])
            {
                if (readable.empty() &&
                    format_from_path(file.get<std::string>()) != MeshFormat::unknown)
                {
                    readable = file.get<std::string>();
                }
            }
            item.lod_files.push_back(readable);
            item.lod_vertices.push_back(lod["vertices"].get<std::size_t>());
        }
        owned[building["owner_tile"].get<std::string>()].emplace_back(
            building["id"].get<std::string>(), std::move(item));
    }
    std::vector<TileOutcome> outcomes(chosen.size());
    const std::vector<std::pair<std::string, OwnedBuilding>> none;
    tbb::parallel_for(std::size_t{0}, chosen.size(),
                      [&](std::size_t i)
                      {
                          const auto found = owned.find(tiles[chosen[i]].name);
                          outcomes[i] = assemble_one(config, city, chosen[i], out_dir,
                                                     found == owned.end() ? none : found->second);
                      });
    std::vector<OrderedJson> entries;
    for (TileOutcome& outcome : outcomes)
    {
        if (!outcome.io)
        {
            return outcome.io;
        }
        entries.push_back(std::move(outcome.entry));
    }
    return entries;
}

}  // namespace citylod::scheduler::detail
