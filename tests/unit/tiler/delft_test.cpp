// Real footprints: the BGT building polygons of a block in Delft (c_footprints/delft_bgt) on a
// test city built from the matching 3dfier model (b_lod_models/delft_3dfier): its LoD1 buildings
// and terrain, densified, noisy and tiled. Every footprint must get exactly its building.

#include <bit>
#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <ogrsf_frmts.h>

#include "citylod/core/io.h"
#include "citylod/tiler/city.h"

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;
using testing::Tri;
using testing::TriList;

constexpr double kNoise_m = 0.02;

const fs::path kData = fs::path(CITYLOD_SHARED_DATA_DIR);

void densify(const Tri& t, double max_edge, TriList& out, int depth = 0)
{
    const double longest =
        std::max({(t[1] - t[0]).norm(), (t[2] - t[1]).norm(), (t[0] - t[2]).norm()});
    if (longest <= max_edge || depth > 8)
    {
        out.push_back(t);
        return;
    }
    const Vec3d ab = (t[0] + t[1]) * 0.5;
    const Vec3d bc = (t[1] + t[2]) * 0.5;
    const Vec3d ca = (t[2] + t[0]) * 0.5;
    densify({t[0], ab, ca}, max_edge, out, depth + 1);
    densify({ab, t[1], bc}, max_edge, out, depth + 1);
    densify({ca, bc, t[2]}, max_edge, out, depth + 1);
    densify({ab, bc, ca}, max_edge, out, depth + 1);
}

// The same position always moves the same way, so shared vertices stay shared.
Vec3d noisy(const Vec3d& p)
{
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (int k = 0; k < 3; ++k)
    {
        h ^= std::bit_cast<std::uint64_t>(p[k] + 0.0) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    }
    std::mt19937_64 rng(h);
    std::normal_distribution<double> gauss(0.0, kNoise_m);
    return Vec3d(p[0] + gauss(rng), p[1] + gauss(rng), p[2] + gauss(rng));
}

struct DelftCity
{
    TriList surface;                     // export coordinates
    std::map<std::string, double> roof;  // building id -> roof height (export z)
};

DelftCity load_delft()
{
    std::ifstream in(kData / "b_lod_models" / "delft_3dfier" / "delft.json");
    const nlohmann::json doc = nlohmann::json::parse(in);
    const auto& scale = doc["transform"]["scale"];
    const auto& translate = doc["transform"]["translate"];
    std::vector<Vec3d> vertices;
    for (const auto& v : doc["vertices"])
    {
        vertices.emplace_back(v[0].get<double>() * scale[0].get<double>() +
                                  translate[0].get<double>() - testing::kDelftOrigin[0],
                              v[1].get<double>() * scale[1].get<double>() +
                                  translate[1].get<double>() - testing::kDelftOrigin[1],
                              v[2].get<double>() * scale[2].get<double>() +
                                  translate[2].get<double>() - testing::kDelftOrigin[2]);
    }
    // The footprints' extent (BGT, see SOURCES.md) with a margin: terrain farther away only costs.
    const double x0 = 84825.872 - testing::kDelftOrigin[0] - 5.0;
    const double x1 = 85056.513 - testing::kDelftOrigin[0] + 5.0;
    const double y0 = 447456.724 - testing::kDelftOrigin[1] - 5.0;
    const double y1 = 447624.074 - testing::kDelftOrigin[1] + 5.0;
    DelftCity city;
    TriList exact;
    for (const auto& [id, object] : doc["CityObjects"].items())
    {
        const std::string type = object["type"];
        const bool building = type == "Building";
        if (!building && type != "Road" && type != "LandUse" && type != "PlantCover" &&
            type != "WaterBody")
        {
            continue;
        }
        for (const auto& geometry : object["geometry"])
        {
            const auto surfaces =
                geometry["type"] == "Solid" ? geometry["boundaries"][0] : geometry["boundaries"];
            for (const auto& surface : surfaces)
            {
                const auto& ring = surface[0];
                if (ring.size() != 3)
                {
                    continue;  // 3dfier writes triangles
                }
                const Tri t{vertices[ring[0].get<std::size_t>()],
                            vertices[ring[1].get<std::size_t>()],
                            vertices[ring[2].get<std::size_t>()]};
                const Vec3d n = OpenMesh::cross(t[1] - t[0], t[2] - t[0]);
                if (building && n[2] < -0.5 * n.norm())
                {
                    continue;  // a building's ground surface: not seen by a survey
                }
                const double cx = (t[0][0] + t[1][0] + t[2][0]) / 3.0;
                const double cy = (t[0][1] + t[1][1] + t[2][1]) / 3.0;
                if (cx < x0 || cx > x1 || cy < y0 || cy > y1)
                {
                    continue;
                }
                exact.push_back(t);
                if (building)
                {
                    double& roof = city.roof.try_emplace(id, -1e9).first->second;
                    roof = std::max({roof, t[0][2], t[1][2], t[2][2]});
                }
            }
        }
    }
    TriList dense;
    for (const Tri& t : exact)
    {
        densify(t, 3.0, dense);
    }
    for (const Tri& t : dense)
    {
        city.surface.push_back({noisy(t[0]), noisy(t[1]), noisy(t[2])});
    }
    return city;
}

TEST(Delft, EveryRealFootprintGetsExactlyItsBuilding)
{
    const fs::path footprints = kData / "c_footprints" / "delft_bgt" / "bgt_pand_delft.geojson";
    if (!fs::exists(footprints))
    {
        GTEST_SKIP() << "shared data not found: " << footprints;
    }
    const DelftCity delft = load_delft();
    ASSERT_EQ(delft.roof.size(), 160U);
    testing::ScratchDir dir;
    testing::TilingSpec tiling;
    tiling.tile_size_m = 60.0;
    tiling.grid_offset_m = {-3.0, 11.0};
    (void)testing::write_tiles(delft.surface, dir.path(), tiling);
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);

    CityInputSpec spec;
    spec.input = dir.path();
    spec.split = SplitStrategy::footprints;
    spec.footprints = footprints;
    spec.footprint_id_field = "gml_id";
    Result<std::shared_ptr<const City>> opened = City::open(spec);
    ASSERT_TRUE(opened) << opened.status.detail;
    const City& city = **opened;
    ASSERT_EQ(city.buildings().size(), 160U);

    // The real footprint areas, from the file itself.
    std::map<std::string, double> footprint_area;
    {
        GDALAllRegister();
        GDALDataset* dataset = GDALDataset::Open(footprints.string().c_str(), GDAL_OF_VECTOR);
        ASSERT_NE(dataset, nullptr);
        for (auto& feature : *dataset->GetLayer(0))
        {
            footprint_area[feature->GetFieldAsString("gml_id")] =
                feature->GetGeometryRef()->toPolygon()->get_Area();
        }
        GDALClose(dataset);
    }

    std::size_t multi_tile = 0;
    double total = 0.0;
    for (std::size_t i = 0; i < city.buildings().size(); ++i)
    {
        const BuildingRef& ref = city.buildings()[i];
        ASSERT_EQ(delft.roof.count(ref.id), 1U) << "footprint " << ref.id << " has no building";
        multi_tile += ref.source_tiles.size() > 1 ? 1 : 0;
        Result<BuildingMesh> mesh = city.load_building(i);
        ASSERT_TRUE(mesh) << mesh.status.detail;
        total += testing::measure(mesh->mesh).area;
        // Its own roof, whole, and no other roof: the flat faces at its roof height cover exactly
        // its footprint (up to the noise along the outline).
        const double roof_z = delft.roof.at(ref.id) + testing::kDelftOrigin[2];
        const Vec3d origin = mesh_origin(mesh->mesh);
        double roof = 0.0;
        for (auto f : mesh->mesh.faces())
        {
            std::array<Vec3d, 3> p;
            std::size_t k = 0;
            for (auto v : mesh->mesh.fv_range(f))
            {
                p[k++] = mesh->mesh.point(v) + origin;
            }
            const Vec3d n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
            const double z = (p[0][2] + p[1][2] + p[2][2]) / 3.0;
            if (std::abs(n[2]) > 0.9 * n.norm() && std::abs(z - roof_z) < 0.15)
            {
                roof += 0.5 * std::abs(n[2]);  // the reader may have turned a face over
            }
        }
        const double area = footprint_area.at(ref.id);
        EXPECT_NEAR(roof, area, std::max(0.03 * area, 0.3)) << ref.id;
    }
    EXPECT_GT(multi_tile, 10U);  // the grid cuts many buildings

    double remainder = 0.0;
    for (std::size_t t = 0; t < city.tiles().size(); ++t)
    {
        Result<BuildingMesh> rest = city.load_remainder(t);
        ASSERT_TRUE(rest) << rest.status.detail;
        remainder += testing::measure(rest->mesh).area;
    }
    // The reader drops the party walls two neighbours both hold (duplicate faces): compare with
    // the tiles as read.
    double truth = 0.0;
    for (const TileRef& tile : city.tiles())
    {
        Result<LoadedMesh> loaded = read_mesh(tile.mesh_path);
        ASSERT_TRUE(loaded);
        truth += testing::measure(loaded->mesh).area;
    }
    EXPECT_NEAR(total + remainder, truth, 1e-9 * truth);
}

}  // namespace
}  // namespace citylod::tiler
