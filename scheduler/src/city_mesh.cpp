// The frame is the first ok tile's (tiles sorted by name): tile origins are whole metres, so the
// shift of every other tile into it is exact, and the file's coordinates stay city-sized rather
// than CRS-sized. Counts come from the manifest first because a PLY header needs them before the
// first vertex; each tile file is then checked against them while it streams.

#include "detail/city_mesh.h"

#include <algorithm>
#include <string>
#include <vector>

#include "detail/mesh_stream.h"

namespace citylod::scheduler::detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

constexpr const char* kCityFolder = "city";
// What the PLY header says of the coordinates (docs/manifest.md, key city).
constexpr const char* kCityFrame = "frame of the first ok tile by name (manifest city.origin)";

Status bad_tile(std::size_t index, const std::string& what)
{
    return Status::error(Errc::parse_error,
                         "manifest: /tiles/" + std::to_string(index) + ": " + what);
}

struct TileMeshes
{
    std::string name;
    Vec3d origin;
    //! Per LOD: the file read back (obj or ply; empty when the LOD has no face) and its counts.
    std::vector<std::string> sources;
    std::vector<std::size_t> vertices;
    std::vector<std::size_t> faces;
};

bool is_count(const OrderedJson& value)
{
    return value.is_number_unsigned();
}

Result<TileMeshes> tile_meshes(const OrderedJson& entry, std::size_t index)
{
    TileMeshes tile;
    tile.name = entry.value("name", "");
    const OrderedJson& origin = entry.value("origin", OrderedJson());
    if (!origin.is_array() || origin.size() != 3 ||
        !std::all_of(origin.begin(), origin.end(),
                     [](const OrderedJson& c) { return c.is_number(); }))
    {
        return bad_tile(index, "origin: not three numbers");
    }
    tile.origin = Vec3d(origin[0].get<double>(), origin[1].get<double>(), origin[2].get<double>());
    const OrderedJson& lods = entry.value("lods", OrderedJson());
    if (!lods.is_array())
    {
        return bad_tile(index, "lods: not an array");
    }
    for (std::size_t k = 0; k < lods.size(); ++k)
    {
        const OrderedJson& lod = lods[k];
        const std::string where = "lods/" + std::to_string(k);
        if (!lod.is_object() || !is_count(lod.value("vertices", OrderedJson())) ||
            !is_count(lod.value("faces", OrderedJson())) || !lod.contains("files") ||
            !lod["files"].is_array())
        {
            return bad_tile(index, where + ": needs vertices, faces and files");
        }
        std::string source;
        for (const OrderedJson& file : lod["files"])
        {
            const MeshFormat format =
                file.is_string() ? format_from_path(file.get<std::string>()) : MeshFormat::unknown;
            if (source.empty() && (format == MeshFormat::obj || format == MeshFormat::ply))
            {
                source = file.get<std::string>();
            }
        }
        tile.vertices.push_back(lod["vertices"].get<std::size_t>());
        tile.faces.push_back(lod["faces"].get<std::size_t>());
        if (source.empty() && tile.faces.back() > 0)
        {
            return bad_tile(index, where + ": no obj or ply file to read the tile from");
        }
        tile.sources.push_back(source);
    }
    return tile;
}

}  // namespace

Result<OrderedJson> write_city_mesh(const OrderedJson& manifest,
                                    const std::filesystem::path& out_dir,
                                    const config::RunConfig& config)
{
    std::vector<TileMeshes> tiles;
    const OrderedJson& entries = manifest.value("tiles", OrderedJson::array());
    if (!entries.is_array())
    {
        return Status::error(Errc::parse_error, "manifest: /tiles: not an array");
    }
    for (std::size_t t = 0; t < entries.size(); ++t)
    {
        if (!entries[t].is_object() || entries[t].value("status", "") != "ok")
        {
            continue;
        }
        auto tile = tile_meshes(entries[t], t);
        if (!tile)
        {
            return tile.status;
        }
        tiles.push_back(std::move(*tile));
    }

    OrderedJson city = OrderedJson::object();
    city["origin"] = nullptr;
    city["tiles"] = OrderedJson::array();
    city["lods"] = OrderedJson::array();
    if (tiles.empty())
    {
        return city;
    }
    const Vec3d frame = tiles.front().origin;
    city["origin"] = {frame[0], frame[1], frame[2]};
    std::size_t lod_count = tiles.front().sources.size();
    for (const TileMeshes& tile : tiles)
    {
        city["tiles"].push_back(tile.name);
        lod_count = std::min(lod_count, tile.sources.size());
    }

    std::vector<config::OutputFormat> formats;
    for (config::OutputFormat format : config.output.formats)
    {
        if (format == config::OutputFormat::obj || format == config::OutputFormat::ply)
        {
            formats.push_back(format);
        }
    }
    std::error_code created;
    std::filesystem::create_directories(out_dir / kCityFolder, created);
    if (created)
    {
        return Status::error(
            Errc::io_error,
            (out_dir / kCityFolder).string() + ": cannot create the folder: " + created.message());
    }
    for (std::size_t k = 0; k < lod_count; ++k)
    {
        std::size_t vertices = 0;
        std::size_t faces = 0;
        for (const TileMeshes& tile : tiles)
        {
            vertices += tile.vertices[k];
            faces += tile.faces[k];
        }
        OrderedJson lod = OrderedJson::object();
        lod["file"] = nullptr;
        lod["files"] = OrderedJson::array();
        lod["vertices"] = vertices;
        lod["faces"] = faces;
        if (faces == 0)
        {
            city["lods"].push_back(lod);
            continue;
        }
        std::vector<StreamedMeshFile> writers;
        for (config::OutputFormat format : formats)
        {
            const std::string file =
                std::string(kCityFolder) + "/lod" + std::to_string(k) + config::extension(format);
            auto writer = StreamedMeshFile::open(
                out_dir / file,
                format == config::OutputFormat::obj ? MeshFormat::obj : MeshFormat::ply,
                config.output.ply_binary, vertices, faces, kCityFrame);
            if (!writer)
            {
                return writer.status;
            }
            writers.push_back(std::move(*writer));
            lod["files"].push_back(file);
        }
        for (const TileMeshes& tile : tiles)
        {
            if (tile.faces[k] == 0)
            {
                continue;
            }
            const std::filesystem::path source = out_dir / tile.sources[k];
            auto part = read_written_mesh(source);
            if (!part)
            {
                return part.status;
            }
            if (part->points.size() != tile.vertices[k] || part->triangles.size() != tile.faces[k])
            {
                return Status::error(Errc::parse_error,
                                     source.string() +
                                         ": does not hold the vertices and faces "
                                         "the manifest lists for it");
            }
            for (StreamedMeshFile& writer : writers)
            {
                if (Status added = writer.add(*part, tile.origin - frame); !added)
                {
                    return added;
                }
            }
        }
        for (StreamedMeshFile& writer : writers)
        {
            if (Status committed = writer.commit(); !committed)
            {
                return committed;
            }
        }
        lod["file"] = lod["files"][0];
        city["lods"].push_back(lod);
    }
    return city;
}

}  // namespace citylod::scheduler::detail
