// write_tiled_city: places the buildings, joins them with the ground, densifies, adds the noise,
// clips at the tile borders and writes the export with its truth.

#include "citylod/gen/tiled_city.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <system_error>

#include "citylod/core/io.h"
#include "citylod/core/polygon.h"
#include "citylod/gen/cityjson.h"
#include "citylod/synth/model.h"
#include "citylod/synth/random.h"

#include "city_layout.h"
#include "city_model.h"
#include "city_output.h"
#include "city_surface.h"
#include "tile_clip.h"

namespace citylod::gen
{
namespace
{

using detail::CityBuilding;
using detail::Extent;
using detail::Soup;

std::string tile_name(long i, long j)
{
    char text[48];
    std::snprintf(text, sizeof(text), "Tile_%+04ld_%+04ld", i, j);
    return text;
}

bool closed_flat_shape(synth::Shape shape)
{
    switch (shape)
    {
        case synth::Shape::flat:
        case synth::Shape::gable:
        case synth::Shape::hip:
        case synth::Shape::l_shape:
        case synth::Shape::dormers:
            return true;
        default:
            return false;
    }
}

std::string fixed3(double value)
{
    char text[64];
    std::snprintf(text, sizeof(text), "%.3f", value);
    return text;
}

struct Layout
{
    std::vector<CityBuilding> buildings;
    Extent extent{};
    std::array<double, 3> origin{};
    double tile_size_m = 0.0;
};

Result<Layout> lay_out(const TiledCitySpec& spec)
{
    Layout layout;
    layout.tile_size_m = spec.tile_size_m;
    if (spec.source == CitySource::synthetic)
    {
        layout.origin = spec.srs_origin.value_or(std::array<double, 3>{84000.0, 447000.0, 0.0});
        layout.extent = {0.0, 0.0, spec.tiles_x * spec.tile_size_m,
                         spec.tiles_y * spec.tile_size_m};
        auto placed = detail::place_synthetic(spec, layout.extent);
        if (!placed)
        {
            return placed.status;
        }
        layout.buildings = std::move(*placed);
        return layout;
    }

    auto model = read_cityjson(spec.cityjson, CityJsonOptions{.building_ids = spec.building_ids,
                                                              .max_buildings = spec.max_buildings});
    if (!model)
    {
        return model.status;
    }
    if (model->buildings.empty())
    {
        return Status::error(Errc::parse_error, spec.cityjson.string() + ": no building");
    }
    // Footprints in the model's own frame first, to find the bbox the city must hold.
    std::vector<CityBuilding> local;
    double lo[2] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    double hi[2] = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
    for (const CityJsonBuilding& source : model->buildings)
    {
        auto building = detail::cityjson_building(source, model->origin, model->origin);
        if (!building)
        {
            return Status::error(building.status.code,
                                 spec.cityjson.string() + ": " + building.status.detail);
        }
        for (const auto& ring : building->footprint)
        {
            for (const Vec3d& p : ring)
            {
                for (std::size_t k = 0; k < 2; ++k)
                {
                    lo[k] = std::min(lo[k], p[k]);
                    hi[k] = std::max(hi[k], p[k]);
                }
            }
        }
        local.push_back(std::move(*building));
    }
    const double margin = spec.ground_margin_m;
    const std::array<double, 3> floor_origin{std::floor(model->origin[0] + lo[0] - margin),
                                             std::floor(model->origin[1] + lo[1] - margin), 0.0};
    layout.origin = spec.keep_positions ? floor_origin : spec.srs_origin.value_or(floor_origin);
    const Vec3d shift(model->origin[0] - layout.origin[0], model->origin[1] - layout.origin[1],
                      model->origin[2] - layout.origin[2]);
    for (CityBuilding& building : local)
    {
        detail::move_building(building, Vec3d(0, 0, 0), 0.0, shift);
    }
    if (spec.keep_positions)
    {
        const double width = hi[0] + shift[0] + margin;
        const double height = hi[1] + shift[1] + margin;
        layout.tile_size_m = std::ceil(std::max(width / spec.tiles_x, height / spec.tiles_y));
        layout.extent = {0.0, 0.0, spec.tiles_x * layout.tile_size_m,
                         spec.tiles_y * layout.tile_size_m};
    }
    else
    {
        layout.extent = {0.0, 0.0, spec.tiles_x * spec.tile_size_m,
                         spec.tiles_y * spec.tile_size_m};
        if (const Status placed = detail::place_on_lattice(local, spec, layout.extent); !placed)
        {
            return placed;
        }
    }
    layout.buildings = std::move(local);
    std::sort(layout.buildings.begin(), layout.buildings.end(),
              [](const CityBuilding& a, const CityBuilding& b) { return a.id < b.id; });
    return layout;
}

// Soup of the exact model (the coarse level): its polygons triangulated, equal points joined.
Soup coarse_soup(const synth::PolygonModel& model)
{
    Soup soup;
    std::map<std::array<double, 3>, std::uint32_t> index_of;
    for (const auto& polygon : model.polygons)
    {
        for (const auto& t : triangulate_polygon(polygon.loop))
        {
            std::array<std::uint32_t, 3> face{};
            for (std::size_t k = 0; k < 3; ++k)
            {
                const Vec3d& p = polygon.loop[t[k]];
                const auto [it, inserted] =
                    index_of.emplace(std::array<double, 3>{p[0], p[1], p[2]},
                                     static_cast<std::uint32_t>(soup.points.size()));
                if (inserted)
                {
                    soup.points.push_back(p);
                }
                face[k] = it->second;
            }
            soup.faces.push_back(face);
            soup.face_part.push_back(polygon.part);
        }
    }
    return soup;
}

struct Grid
{
    double x0 = 0.0;
    double y0 = 0.0;
    double size = 1.0;
    [[nodiscard]] long column(double x) const
    {
        return static_cast<long>(std::floor((x - x0) / size));
    }
    [[nodiscard]] long row(double y) const
    {
        return static_cast<long>(std::floor((y - y0) / size));
    }
};

void clip_to_grid(Soup& soup, const Grid& grid, const Extent& extent)
{
    for (long i = grid.column(extent[0]) + 1;
         grid.x0 + static_cast<double>(i) * grid.size < extent[2]; ++i)
    {
        const double x = grid.x0 + static_cast<double>(i) * grid.size;
        if (x > extent[0])
        {
            detail::split_at(soup, 0, x);
        }
    }
    for (long j = grid.row(extent[1]) + 1; grid.y0 + static_cast<double>(j) * grid.size < extent[3];
         ++j)
    {
        const double y = grid.y0 + static_cast<double>(j) * grid.size;
        if (y > extent[1])
        {
            detail::split_at(soup, 1, y);
        }
    }
}

std::pair<long, long> tile_of(const Soup& soup, std::size_t f, const Grid& grid)
{
    const auto& face = soup.faces[f];
    const Vec3d c = (soup.points[face[0]] + soup.points[face[1]] + soup.points[face[2]]) / 3.0;
    return {grid.column(c[0]), grid.row(c[1])};
}

// The faces of one tile with their own vertex copies, in first-use order.
struct TileMesh
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::uint32_t, 3>> faces;
};

TileMesh tile_mesh(const Soup& soup, const std::vector<std::size_t>& faces)
{
    TileMesh mesh;
    std::map<std::uint32_t, std::uint32_t> local;
    for (const std::size_t f : faces)
    {
        std::array<std::uint32_t, 3> face{};
        for (std::size_t k = 0; k < 3; ++k)
        {
            const std::uint32_t v = soup.faces[f][k];
            const auto [it, inserted] =
                local.emplace(v, static_cast<std::uint32_t>(mesh.points.size()));
            if (inserted)
            {
                mesh.points.push_back(soup.points[v]);
            }
            face[k] = it->second;
        }
        mesh.faces.push_back(face);
    }
    return mesh;
}

// Each tile's own copy of its border vertices moves within the border's plane.
void jitter_border(TileMesh& mesh, const std::array<double, 4>& square, const Extent& extent,
                   double amount, std::uint64_t seed)
{
    if (amount <= 0.0)
    {
        return;
    }
    synth::Random random(seed);
    for (Vec3d& p : mesh.points)
    {
        const bool on_x = (p[0] == square[0] && square[0] > extent[0]) ||
                          (p[0] == square[2] && square[2] < extent[2]);
        const bool on_y = (p[1] == square[1] && square[1] > extent[1]) ||
                          (p[1] == square[3] && square[3] < extent[3]);
        if (!on_x && !on_y)
        {
            continue;
        }
        const double dx = (2.0 * random.uniform() - 1.0) * amount;
        const double dy = (2.0 * random.uniform() - 1.0) * amount;
        const double dz = (2.0 * random.uniform() - 1.0) * amount;
        if (!on_x)
        {
            p[0] = std::clamp(p[0] + dx, square[0], square[2]);
        }
        if (!on_y)
        {
            p[1] = std::clamp(p[1] + dy, square[1], square[3]);
        }
        p[2] += dz;
    }
}

std::uint64_t tile_seed(std::uint64_t seed, long i, long j)
{
    synth::Random mix(seed ^ (static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL) ^
                      (static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL));
    return mix.next();
}

// The files of one export, written all or nothing (StagedFiles); it remembers the tile files so
// that what an earlier export left in the tile folders can go once this one is in place.
class ExportFiles
{
public:
    Status write(const std::filesystem::path& path, std::string_view bytes)
    {
        if (const Status made = batch_.create_folders(path.parent_path()); !made)
        {
            return made;
        }
        written_.insert(path);
        return batch_.write(path, bytes);
    }

    // Renames the files into place, then removes the tile folders (Tile_*) under \p tile_root and
    // the files in them that this export did not write, so the folder holds this city's tiles only.
    Status commit(const std::filesystem::path& tile_root)
    {
        if (const Status committed = batch_.commit(); !committed)
        {
            return committed;
        }
        std::error_code error;
        std::vector<std::filesystem::path> stale;
        for (const auto& tile : std::filesystem::directory_iterator(tile_root, error))
        {
            if (!tile.is_directory() || tile.path().filename().string().rfind("Tile_", 0) != 0)
            {
                continue;
            }
            std::size_t kept = 0;
            for (const auto& entry : std::filesystem::directory_iterator(tile.path(), error))
            {
                if (written_.count(entry.path()) == 0)
                {
                    stale.push_back(entry.path());
                }
                else
                {
                    ++kept;
                }
            }
            if (kept == 0)
            {
                stale.push_back(tile.path());
            }
        }
        for (const auto& path : stale)
        {
            std::filesystem::remove_all(path, error);
        }
        return Status::success();
    }

private:
    StagedFiles batch_;
    std::set<std::filesystem::path> written_;
};

}  // namespace

Status validate(const TiledCitySpec& spec)
{
    const auto bad = [](const std::string& what) { return Status::error(Errc::bad_params, what); };
    if (spec.tiles_x < 1 || spec.tiles_y < 1 || spec.tiles_x > 1000 || spec.tiles_y > 1000)
    {
        return bad("tiles: must be between 1x1 and 1000x1000");
    }
    if (!(spec.tile_size_m > 0.0) || !std::isfinite(spec.tile_size_m))
    {
        return bad("tile_size_m: must be > 0");
    }
    if (!std::isfinite(spec.grid_offset_m[0]) || !std::isfinite(spec.grid_offset_m[1]))
    {
        return bad("grid_offset_m: must be finite");
    }
    if (!(spec.edge_length_m > 0.0) || !std::isfinite(spec.edge_length_m))
    {
        return bad("edge_length_m: must be > 0");
    }
    if (!(spec.ground_edge_length_m >= 0.0) || !std::isfinite(spec.ground_edge_length_m))
    {
        return bad("ground_edge_length_m: must be >= 0");
    }
    if (!(spec.noise_ratio >= 0.0) || !std::isfinite(spec.noise_ratio))
    {
        return bad("noise_ratio: must be >= 0");
    }
    if (!(spec.jitter_ratio >= 0.0) || !(spec.jitter_ratio < 1.0))
    {
        return bad("jitter_ratio: must be in [0, 1)");
    }
    if (!(spec.border_jitter_m >= 0.0) || !(spec.border_jitter_m < 0.01 * spec.tile_size_m))
    {
        return bad("border_jitter_m: must be >= 0 and below 1% of the tile size");
    }
    if (spec.obj_decimals > 17)
    {
        return bad("obj_decimals: at most 17");
    }
    if (!(spec.ground_margin_m >= 0.0) || !std::isfinite(spec.ground_margin_m))
    {
        return bad("ground_margin_m: must be >= 0");
    }
    if (spec.source == CitySource::synthetic)
    {
        if (spec.shapes.empty())
        {
            return bad("shapes: at least one");
        }
        for (const synth::Shape shape : spec.shapes)
        {
            if (!closed_flat_shape(shape))
            {
                return bad(std::string("shapes: ") + synth::to_string(shape) +
                           " cannot stand in a city (flat, gable, hip, l_shape, dormers)");
            }
        }
        if (!(spec.lot_size_m >= 16.0) || !std::isfinite(spec.lot_size_m))
        {
            return bad("lot_size_m: must be >= 16 (the largest shape needs that much)");
        }
    }
    else if (spec.cityjson.empty())
    {
        return bad("cityjson: a CityJSON file is needed for a city from CityJSON");
    }
    std::string error;
    if (detail::horizontal_crs(spec.crs, error).empty())
    {
        return bad("crs: " + error);
    }
    if (!spec.footprint_crs.empty() && detail::horizontal_crs(spec.footprint_crs, error).empty())
    {
        return bad("footprint_crs: " + error);
    }
    return Status::success();
}

Result<TiledCityTruth> write_tiled_city(const TiledCitySpec& spec,
                                        const std::filesystem::path& out_dir)
{
    if (const Status valid = validate(spec); !valid)
    {
        return valid;
    }
    auto laid = lay_out(spec);
    if (!laid)
    {
        return laid.status;
    }
    Layout& layout = *laid;
    const Extent& extent = layout.extent;
    const Vec3d origin(layout.origin[0], layout.origin[1], layout.origin[2]);
    auto assembled = detail::assemble_city(layout.buildings, extent, spec);
    if (!assembled)
    {
        return assembled.status;
    }
    const detail::CitySurface& city = *assembled;

    synth::DenseModel dense =
        synth::densify_model(city.model, synth::DensifyOptions{.edge_length_m = spec.edge_length_m,
                                                               .jitter_ratio = spec.jitter_ratio,
                                                               .seed = spec.seed * 2 + 1,
                                                               .weld_parts = spec.connect_ground});
    Mesh noisy = dense.mesh;
    const double sigma = spec.noise_ratio * dense.mean_edge_length_m;
    synth::add_normal_noise(noisy, sigma, spec.seed * 2 + 2);
    // The city's outer border stays where it is: a terrain vertex on it keeps its border coordinate
    // (its normal need not be vertical), so no face leaves the extent.
    for (auto v : noisy.vertices())
    {
        const Vec3d& clean = dense.mesh.point(v);
        Vec3d p = noisy.point(v);
        for (std::size_t k = 0; k < 2; ++k)
        {
            if (clean[k] == extent[k] || clean[k] == extent[k + 2])
            {
                p[k] = clean[k];
            }
        }
        noisy.set_point(v, p);
    }

    Soup soup;
    soup.points.reserve(noisy.n_vertices());
    for (auto v : noisy.vertices())
    {
        soup.points.push_back(noisy.point(v));
    }
    for (auto f : noisy.faces())
    {
        std::array<std::uint32_t, 3> face{};
        std::size_t k = 0;
        for (auto v : noisy.fv_range(f))
        {
            face[k++] = static_cast<std::uint32_t>(v.idx());
        }
        soup.faces.push_back(face);
        soup.face_part.push_back(dense.face_part[static_cast<std::size_t>(f.idx())]);
    }
    const std::size_t dense_faces = soup.faces.size();

    TiledCityTruth truth;
    truth.crs = spec.crs;
    std::string error;
    truth.footprint_crs =
        spec.footprint_crs.empty() ? detail::horizontal_crs(spec.crs, error) : spec.footprint_crs;
    truth.srs_origin = layout.origin;
    truth.extent = {extent[0] + origin[0], extent[1] + origin[1], extent[2] + origin[0],
                    extent[3] + origin[1]};
    truth.mean_edge_length_m = dense.mean_edge_length_m;
    truth.noise_sigma_m = sigma;

    // Per building: truth from the dense (unclipped) surface.
    const std::size_t count = layout.buildings.size();
    truth.buildings.resize(count);
    std::vector<double> top(count, std::numeric_limits<double>::lowest());
    for (std::size_t b = 0; b < count; ++b)
    {
        CityBuildingTruth& t = truth.buildings[b];
        const CityBuilding& building = layout.buildings[b];
        t.id = building.id;
        t.shape = building.shape;
        t.ground_z = std::numeric_limits<double>::max();
        for (const auto& ring : building.footprint)
        {
            std::vector<std::array<double, 2>> points;
            for (const Vec3d& p : ring)
            {
                points.push_back({p[0] + origin[0], p[1] + origin[1]});
                t.ground_z = std::min(t.ground_z, p[2] + origin[2]);
            }
            t.footprint.push_back(std::move(points));
        }
        t.bbox = {std::numeric_limits<double>::max(),    std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max(),    std::numeric_limits<double>::lowest(),
                  std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
        const int first = city.plane_begin[b];
        for (int p = first; p < first + city.plane_count[b]; ++p)
        {
            const synth::TruthPlane& plane = dense.planes[static_cast<std::size_t>(p)];
            Plane world = plane.plane;
            world.d -= OpenMesh::dot(world.normal, origin);
            t.planes.push_back(CityTruthPlane{world, plane.area_m2, 0});
        }
    }
    for (auto f : dense.mesh.faces())
    {
        const auto index = static_cast<std::size_t>(f.idx());
        const int part = dense.face_part[index];
        const double clean_area = dense.mesh.calc_face_area(f);
        const double export_area = noisy.calc_face_area(f);
        truth.total_area_m2 += export_area;
        if (part < 0)
        {
            truth.ground_area_m2 += export_area;
            continue;
        }
        CityBuildingTruth& t = truth.buildings[static_cast<std::size_t>(part)];
        t.clean_area_m2 += clean_area;
        t.export_area_m2 += export_area;
        ++t.faces;
        const int plane = dense.face_plane[index];
        if (plane < 0)
        {
            ++t.ungrouped_faces;
        }
        else
        {
            ++t.planes[static_cast<std::size_t>(plane -
                                                city.plane_begin[static_cast<std::size_t>(part)])]
                  .faces;
        }
        for (auto v : noisy.fv_range(f))
        {
            const Vec3d p = noisy.point(v) + origin;
            for (std::size_t k = 0; k < 3; ++k)
            {
                t.bbox[k] = std::min(t.bbox[k], p[k]);
                t.bbox[k + 3] = std::max(t.bbox[k + 3], p[k]);
            }
        }
        for (auto v : dense.mesh.fv_range(f))
        {
            top[static_cast<std::size_t>(part)] =
                std::max(top[static_cast<std::size_t>(part)], dense.mesh.point(v)[2] + origin[2]);
        }
    }
    for (std::size_t b = 0; b < count; ++b)
    {
        CityBuildingTruth& t = truth.buildings[b];
        t.height_m = top[b] - t.ground_z;
        t.attributes.emplace_back("shape", t.shape);
        t.attributes.emplace_back("height_m", fixed3(t.height_m));
        for (const auto& attribute : layout.buildings[b].attributes)
        {
            if (attribute.first != "shape" && attribute.first != "height_m")
            {
                t.attributes.push_back(attribute);
            }
        }
    }

    // Clip at the tile borders and sort the pieces into tiles.
    const Grid grid{spec.grid_offset_m[0], spec.grid_offset_m[1], layout.tile_size_m};
    clip_to_grid(soup, grid, extent);
    std::map<std::pair<long, long>, std::vector<std::size_t>> tile_faces;
    for (std::size_t f = 0; f < soup.faces.size(); ++f)
    {
        tile_faces[tile_of(soup, f, grid)].push_back(f);
    }
    std::vector<std::set<std::string>> building_tiles(count);

    const std::filesystem::path tile_root = spec.data_folder ? out_dir / "Data" : out_dir;
    ExportFiles files;
    Soup coarse;
    std::map<std::pair<long, long>, std::vector<std::size_t>> coarse_faces;
    if (spec.write_coarse_lod)
    {
        coarse = coarse_soup(city.model);
        clip_to_grid(coarse, grid, extent);
        for (std::size_t f = 0; f < coarse.faces.size(); ++f)
        {
            coarse_faces[tile_of(coarse, f, grid)].push_back(f);
        }
    }
    for (const auto& [index, faces] : tile_faces)
    {
        CityTileTruth tile;
        tile.name = tile_name(index.first, index.second);
        const std::filesystem::path relative =
            (spec.data_folder ? std::filesystem::path("Data") : std::filesystem::path()) /
            tile.name / (tile.name + ".obj");
        tile.mesh_path = relative;
        const double x0 = grid.x0 + static_cast<double>(index.first) * grid.size;
        const double y0 = grid.y0 + static_cast<double>(index.second) * grid.size;
        const std::array<double, 4> square{x0, y0, x0 + grid.size, y0 + grid.size};
        tile.square = {square[0] + origin[0], square[1] + origin[1], square[2] + origin[0],
                       square[3] + origin[1]};
        std::set<std::string> ids;
        for (const std::size_t f : faces)
        {
            const double area = detail::face_area(soup, f);
            tile.area_m2 += area;
            const int part = soup.face_part[f];
            if (part >= 0 && area > 0.0)
            {
                ids.insert(truth.buildings[static_cast<std::size_t>(part)].id);
                building_tiles[static_cast<std::size_t>(part)].insert(tile.name);
            }
            if (part >= 0)
            {
                ++truth.buildings[static_cast<std::size_t>(part)].clipped_faces;
            }
        }
        tile.buildings.assign(ids.begin(), ids.end());
        TileMesh mesh = tile_mesh(soup, faces);
        jitter_border(mesh, square, extent, spec.border_jitter_m,
                      tile_seed(spec.seed, index.first, index.second));
        tile.vertices = mesh.points.size();
        tile.faces = mesh.faces.size();
        const std::string comment = "citylod gen: tile " + tile.name +
                                    ", coordinates relative to <SRSOrigin> of metadata.xml";
        if (const Status written =
                files.write(out_dir / relative,
                            detail::obj_text(mesh.points, mesh.faces, spec.obj_decimals, comment));
            !written)
        {
            return written;
        }
        if (spec.write_coarse_lod)
        {
            const auto it = coarse_faces.find(index);
            if (it != coarse_faces.end())
            {
                TileMesh lod = tile_mesh(coarse, it->second);
                jitter_border(lod, square, extent, spec.border_jitter_m,
                              tile_seed(spec.seed + 1, index.first, index.second));
                const std::filesystem::path path =
                    out_dir / relative.parent_path() / (tile.name + "_L16.obj");
                if (const Status written =
                        files.write(path, detail::obj_text(lod.points, lod.faces, spec.obj_decimals,
                                                           comment + ", coarse level"));
                    !written)
                {
                    return written;
                }
            }
        }
        truth.tiles.push_back(std::move(tile));
    }
    for (std::size_t b = 0; b < count; ++b)
    {
        truth.buildings[b].tiles.assign(building_tiles[b].begin(), building_tiles[b].end());
    }
    (void)dense_faces;

    truth.metadata_xml = "metadata.xml";
    if (const Status written = files.write(out_dir / truth.metadata_xml,
                                           detail::metadata_xml(spec.crs, layout.origin));
        !written)
    {
        return written;
    }
    const std::string footprint_crs = truth.footprint_crs;
    const auto write_footprints = [&](const std::string& name, const std::string& driver)
    {
        const std::filesystem::path path = out_dir / name;
        auto bytes = detail::footprint_file(truth.buildings, spec.crs, footprint_crs, driver, path);
        return bytes ? files.write(path, *bytes) : bytes.status;
    };
    if (spec.write_geojson)
    {
        truth.footprints_geojson = "footprints.geojson";
        if (const Status written = write_footprints(truth.footprints_geojson, "GeoJSON"); !written)
        {
            return written;
        }
    }
    if (spec.write_geopackage)
    {
        truth.footprints_gpkg = "footprints.gpkg";
        if (const Status written = write_footprints(truth.footprints_gpkg, "GPKG"); !written)
        {
            return written;
        }
    }
    if (spec.write_building_meshes)
    {
        for (std::size_t b = 0; b < count; ++b)
        {
            for (const bool clean : {true, false})
            {
                const Mesh& source = clean ? dense.mesh : noisy;
                std::vector<std::size_t> faces;
                for (auto f : source.faces())
                {
                    if (dense.face_part[static_cast<std::size_t>(f.idx())] == static_cast<int>(b))
                    {
                        faces.push_back(static_cast<std::size_t>(f.idx()));
                    }
                }
                Soup one;
                for (auto v : source.vertices())
                {
                    one.points.push_back(source.point(v) + origin);
                }
                for (const std::size_t f : faces)
                {
                    std::array<std::uint32_t, 3> face{};
                    std::size_t k = 0;
                    for (auto v : source.fv_range(FaceHandle(static_cast<int>(f))))
                    {
                        face[k++] = static_cast<std::uint32_t>(v.idx());
                    }
                    one.faces.push_back(face);
                    one.face_part.push_back(0);
                }
                std::vector<std::size_t> all(one.faces.size());
                for (std::size_t i = 0; i < all.size(); ++i)
                {
                    all[i] = i;
                }
                const TileMesh mesh = tile_mesh(one, all);
                const std::string& id = truth.buildings[b].id;
                const std::filesystem::path path =
                    out_dir / "truth" / (id + (clean ? "_clean.obj" : "_noisy.obj"));
                if (const Status written = files.write(
                        path, detail::obj_text(mesh.points, mesh.faces, -1,
                                               "citylod gen: building " + id +
                                                   (clean ? ", clean truth" : ", as exported") +
                                                   ", CRS coordinates"));
                    !written)
                {
                    return written;
                }
            }
        }
    }
    if (spec.write_truth_json)
    {
        if (const Status written = files.write(out_dir / "truth.json", truth_to_json(truth));
            !written)
        {
            return written;
        }
    }
    if (const Status committed = files.commit(tile_root); !committed)
    {
        return committed;
    }
    return truth;
}

}  // namespace citylod::gen
