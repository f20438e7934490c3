// The tiled city export: exact clipping, truth per building, footprints, determinism.

#include "citylod/gen/tiled_city.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include "cli_runner.h"

namespace citylod::gen
{
namespace
{

struct Obj
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::size_t, 3>> faces;
};

// A plain reader: the tiles' exact content, without the core reader's clean-up.
Obj read_obj(const std::filesystem::path& path)
{
    Obj obj;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
    {
        std::istringstream stream(line);
        std::string tag;
        stream >> tag;
        if (tag == "v")
        {
            double x = 0.0;
            double y = 0.0;
            double z = 0.0;
            stream >> x >> y >> z;
            obj.points.emplace_back(x, y, z);
        }
        else if (tag == "f")
        {
            std::array<std::size_t, 3> f{};
            stream >> f[0] >> f[1] >> f[2];
            obj.faces.push_back({f[0] - 1, f[1] - 1, f[2] - 1});
        }
    }
    return obj;
}

double triangle_area(const Obj& obj, const std::array<std::size_t, 3>& f)
{
    const Vec3d& a = obj.points[f[0]];
    return 0.5 * OpenMesh::cross(obj.points[f[1]] - a, obj.points[f[2]] - a).norm();
}

double obj_area(const Obj& obj)
{
    double area = 0.0;
    for (const auto& f : obj.faces)
    {
        area += triangle_area(obj, f);
    }
    return area;
}

bool inside(const std::vector<std::array<double, 2>>& ring, double x, double y)
{
    bool in = false;
    for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    {
        const auto& a = ring[i];
        const auto& b = ring[j];
        if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
        {
            in = !in;
        }
    }
    return in;
}

double distance_to_ring(const std::vector<std::array<double, 2>>& ring, double x, double y)
{
    double best = 1e300;
    for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    {
        const double ax = ring[j][0];
        const double ay = ring[j][1];
        const double dx = ring[i][0] - ax;
        const double dy = ring[i][1] - ay;
        const double t =
            std::clamp(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
        best = std::min(best, std::hypot(ax + t * dx - x, ay + t * dy - y));
    }
    return best;
}

bool in_footprint(const CityBuildingTruth& b, double x, double y, double tolerance)
{
    for (const auto& ring : b.footprint)
    {
        if (inside(ring, x, y) || distance_to_ring(ring, x, y) <= tolerance)
        {
            return true;
        }
    }
    return false;
}

// A small, fast city: 3 x 2 tiles of 40 m, coarse triangles.
TiledCitySpec small_city()
{
    TiledCitySpec spec;
    spec.tile_size_m = 40.0;
    spec.edge_length_m = 1.5;
    spec.ground_edge_length_m = 4.0;
    spec.noise_ratio = 0.0;
    spec.border_jitter_m = 0.0;
    spec.seed = 11;
    return spec;
}

TEST(TiledCity, TilesSumToTheUntiledCityAndBuildingsStraddleTwoThreeAndFourTiles)
{
    testing::TempDir dir;
    const TiledCitySpec spec = small_city();
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    ASSERT_EQ(truth->tiles.size(), 6U);
    EXPECT_EQ(truth->crs, "EPSG:7415");
    EXPECT_EQ(truth->footprint_crs, "EPSG:28992");

    double area = 0.0;
    for (const CityTileTruth& tile : truth->tiles)
    {
        const Obj obj = read_obj(dir.path() / tile.mesh_path);
        ASSERT_EQ(obj.faces.size(), tile.faces) << tile.name;
        // No sliver: rotated buildings are triangulated before they are moved.
        for (const auto& f : obj.faces)
        {
            EXPECT_GT(triangle_area(obj, f), 1e-10) << tile.name;
        }
        const double tile_area = obj_area(obj);
        EXPECT_NEAR(tile_area, tile.area_m2, 1e-9 * tile.area_m2) << tile.name;
        area += tile_area;
        // Every face inside its tile square (coordinates relative to SRSOrigin).
        for (const Vec3d& p : obj.points)
        {
            EXPECT_GE(p[0] + truth->srs_origin[0], tile.square[0] - 1e-6);
            EXPECT_LE(p[0] + truth->srs_origin[0], tile.square[2] + 1e-6);
            EXPECT_GE(p[1] + truth->srs_origin[1], tile.square[1] - 1e-6);
            EXPECT_LE(p[1] + truth->srs_origin[1], tile.square[3] + 1e-6);
        }
    }
    EXPECT_NEAR(area, truth->total_area_m2, 1e-9 * truth->total_area_m2);

    std::set<std::size_t> straddles;
    double building_area = 0.0;
    for (const CityBuildingTruth& b : truth->buildings)
    {
        straddles.insert(b.tiles.size());
        building_area += b.export_area_m2;
        EXPECT_NEAR(b.export_area_m2, b.clean_area_m2, 1e-9 * b.clean_area_m2);  // no noise
        EXPECT_GE(b.planes.size(), 5U) << b.id;
        double plane_area = 0.0;
        for (const CityTruthPlane& p : b.planes)
        {
            plane_area += p.area_m2;
            EXPECT_NEAR(p.plane.normal.norm(), 1.0, 1e-12);
        }
        EXPECT_NEAR(plane_area, b.clean_area_m2, 1e-9 * plane_area) << b.id;
        EXPECT_GT(b.bbox[2], truth->srs_origin[2] - 1e-9);
    }
    EXPECT_NEAR(building_area + truth->ground_area_m2, truth->total_area_m2,
                1e-9 * truth->total_area_m2);
    EXPECT_TRUE(straddles.count(1) && straddles.count(2) && straddles.count(3) &&
                straddles.count(4))
        << "buildings on 1, 2, 3 and 4 tiles";
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "metadata.xml"));
    const std::string metadata = testing::read_text(dir.path() / "metadata.xml");
    EXPECT_NE(metadata.find("<SRS>EPSG:7415</SRS>"), std::string::npos);
    EXPECT_NE(metadata.find("<SRSOrigin>84000,447000,0</SRSOrigin>"), std::string::npos);
}

// Each building's faces stand inside its footprint, and the tiles that hold parts of a building
// are exactly the tiles its truth names.
TEST(TiledCity, FootprintsHoldTheirBuildingsAndTheDeclaredTiles)
{
    testing::TempDir dir;
    TiledCitySpec spec = small_city();
    spec.write_building_meshes = true;
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    std::map<std::string, Obj> tiles;
    for (const CityTileTruth& tile : truth->tiles)
    {
        tiles[tile.name] = read_obj(dir.path() / tile.mesh_path);
    }
    const auto& o = truth->srs_origin;
    for (const CityBuildingTruth& b : truth->buildings)
    {
        const Obj clean = read_obj(dir.path() / "truth" / (b.id + "_clean.obj"));
        ASSERT_EQ(clean.faces.size(), b.faces);
        for (const auto& f : clean.faces)
        {
            const Vec3d c = (clean.points[f[0]] + clean.points[f[1]] + clean.points[f[2]]) / 3.0;
            EXPECT_TRUE(in_footprint(b, c[0], c[1], 1e-6)) << b.id;
            for (const std::size_t v : f)
            {
                EXPECT_TRUE(in_footprint(b, clean.points[v][0], clean.points[v][1], 1e-6)) << b.id;
            }
        }
        // A tile holds a part of the building iff some face above the ground lies in its
        // footprint.
        for (const auto& [name, obj] : tiles)
        {
            bool touches = false;
            for (const auto& f : obj.faces)
            {
                const Vec3d c = (obj.points[f[0]] + obj.points[f[1]] + obj.points[f[2]]) / 3.0;
                if (c[2] + o[2] > b.ground_z + 0.05 &&
                    in_footprint(b, c[0] + o[0], c[1] + o[1], 0.0) && triangle_area(obj, f) > 0.0)
                {
                    touches = true;
                    break;
                }
            }
            const bool declared = std::find(b.tiles.begin(), b.tiles.end(), name) != b.tiles.end();
            EXPECT_EQ(touches, declared) << b.id << " in " << name;
        }
    }
}

TEST(TiledCity, SameSpecSameBytesInEveryFile)
{
    testing::TempDir a;
    testing::TempDir b;
    TiledCitySpec spec = small_city();
    spec.noise_ratio = 0.2;
    spec.border_jitter_m = 1e-5;
    spec.write_coarse_lod = true;
    ASSERT_TRUE(write_tiled_city(spec, a.path()).ok());
    ASSERT_TRUE(write_tiled_city(spec, b.path()).ok());
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(a.path()))
    {
        if (!entry.is_regular_file())
        {
            continue;
        }
        const auto relative = std::filesystem::relative(entry.path(), a.path());
        ASSERT_TRUE(std::filesystem::exists(b.path() / relative)) << relative;
        EXPECT_EQ(testing::read_text(entry.path()), testing::read_text(b.path() / relative))
            << relative;
        ++files;
    }
    EXPECT_GE(files, 6U + 6U + 4U);  // tiles, coarse levels, metadata, 2 footprints, truth
}

// Moving the grid moves only the cuts: building truths stay, a corner building ends up in one
// tile; with border jitter the tiles share border vertices only approximately.
TEST(TiledCity, TranslatedGridChangesOnlyTheClipping)
{
    testing::TempDir a;
    testing::TempDir b;
    TiledCitySpec spec = small_city();
    spec.noise_ratio = 0.2;
    auto base = write_tiled_city(spec, a.path());
    spec.grid_offset_m = {20.0, 20.0};
    spec.border_jitter_m = 1e-4;
    auto moved = write_tiled_city(spec, b.path());
    ASSERT_TRUE(base.ok() && moved.ok());
    ASSERT_EQ(base->buildings.size(), moved->buildings.size());
    EXPECT_EQ(moved->tiles.size(), 12U);  // 4 x 3 tiles cover the same extent
    bool some_tiles_changed = false;
    for (std::size_t i = 0; i < base->buildings.size(); ++i)
    {
        const CityBuildingTruth& x = base->buildings[i];
        const CityBuildingTruth& y = moved->buildings[i];
        EXPECT_EQ(x.id, y.id);
        EXPECT_EQ(x.export_area_m2, y.export_area_m2);
        EXPECT_EQ(x.faces, y.faces);
        ASSERT_EQ(x.planes.size(), y.planes.size());
        some_tiles_changed = some_tiles_changed || x.tiles != y.tiles;
        if (x.tiles.size() == 4)
        {
            EXPECT_EQ(y.tiles.size(), 1U) << x.id << " sits on a tile corner, then in a tile";
        }
    }
    EXPECT_TRUE(some_tiles_changed);
    // Jittered copies: the sum of tile areas is close to, not exactly, the untiled area.
    double area = 0.0;
    for (const CityTileTruth& tile : moved->tiles)
    {
        area += obj_area(read_obj(b.path() / tile.mesh_path));
    }
    EXPECT_NEAR(area, moved->total_area_m2, 1e-5 * moved->total_area_m2);
}

TEST(TiledCity, FootprintLayersCarryIdsAttributesAndReproject)
{
    testing::TempDir dir;
    TiledCitySpec spec = small_city();
    spec.footprint_crs = "EPSG:4326";
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    GDALAllRegister();
    for (const auto& path : {truth->footprints_geojson, truth->footprints_gpkg})
    {
        GDALDataset* dataset = GDALDataset::Open((dir.path() / path).string().c_str(),
                                                 GDAL_OF_VECTOR | GDAL_OF_READONLY);
        ASSERT_NE(dataset, nullptr) << path;
        OGRLayer* layer = dataset->GetLayer(0);
        ASSERT_NE(layer, nullptr);
        EXPECT_EQ(static_cast<std::size_t>(layer->GetFeatureCount()), truth->buildings.size());
        std::set<std::string> ids;
        for (auto& feature : *layer)
        {
            ids.insert(feature->GetFieldAsString("id"));
            EXPECT_GT(feature->GetFieldAsDouble("height_m"), 4.0);
            EXPECT_FALSE(std::string(feature->GetFieldAsString("shape")).empty());
            OGREnvelope box;
            feature->GetGeometryRef()->getEnvelope(&box);
            // Delft, in longitude / latitude (traditional GIS order).
            EXPECT_GT(box.MinX, 4.2);
            EXPECT_LT(box.MaxX, 4.5);
            EXPECT_GT(box.MinY, 51.9);
            EXPECT_LT(box.MaxY, 52.1);
        }
        EXPECT_EQ(ids.size(), truth->buildings.size());
        GDALClose(dataset);
    }
}

TEST(TiledCity, CoarseLevelIsTheSameSurface)
{
    testing::TempDir dir;
    TiledCitySpec spec = small_city();
    spec.write_coarse_lod = true;
    spec.data_folder = true;
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    for (const CityTileTruth& tile : truth->tiles)
    {
        EXPECT_EQ(tile.mesh_path.begin()->string(), "Data");
        const auto coarse_path =
            dir.path() / tile.mesh_path.parent_path() / (tile.name + "_L16.obj");
        ASSERT_TRUE(std::filesystem::exists(coarse_path)) << coarse_path;
        const Obj coarse = read_obj(coarse_path);
        EXPECT_LT(coarse.faces.size() * 4, tile.faces) << tile.name;
        EXPECT_NEAR(obj_area(coarse), tile.area_m2, 1e-9 * tile.area_m2) << tile.name;
    }
}

// Every file below \p root (relative path -> bytes), and every folder (bytes empty, name + "/").
std::map<std::string, std::string> folder_contents(const std::filesystem::path& root)
{
    std::map<std::string, std::string> contents;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root))
    {
        const std::string relative = std::filesystem::relative(entry.path(), root).string();
        if (entry.is_directory())
        {
            contents[relative + "/"] = "";
        }
        else
        {
            contents[relative] = testing::read_text(entry.path());
        }
    }
    return contents;
}

// An export is all or nothing: one that fails leaves the folder byte for byte as the last one
// left it; one that succeeds leaves this city's tiles only (none of the earlier grid's tiles or
// coarse levels) and keeps what is not an export file.
TEST(TiledCity, AFailedExportLeavesTheFolderAsItWasAndASuccessfulOneOnlyItsOwnTiles)
{
    testing::TempDir dir;
    TiledCitySpec first = small_city();
    first.write_coarse_lod = true;
    first.write_truth_json = false;
    ASSERT_TRUE(write_tiled_city(first, dir.path()).ok());
    testing::write_text(dir / "notes.txt", "kept by the user");
    // truth.json cannot be put in place: its name is taken by a folder.
    std::filesystem::create_directory(dir / "truth.json");
    const auto before = folder_contents(dir.path());

    TiledCitySpec second = small_city();
    second.grid_offset_m = {20.0, 20.0};
    second.seed = 12;
    const auto failed = write_tiled_city(second, dir.path());
    EXPECT_EQ(failed.status.code, Errc::io_error);
    EXPECT_NE(failed.status.detail.find("truth.json"), std::string::npos) << failed.status.detail;
    EXPECT_EQ(folder_contents(dir.path()), before);

    std::filesystem::remove(dir / "truth.json");
    const auto written = write_tiled_city(second, dir.path());
    ASSERT_TRUE(written.ok()) << written.status.detail;
    std::set<std::string> expected = {"metadata.xml", "footprints.geojson", "footprints.gpkg",
                                      "truth.json", "notes.txt"};
    for (const CityTileTruth& tile : written->tiles)
    {
        expected.insert(tile.mesh_path.parent_path().string() + "/");
        expected.insert(tile.mesh_path.string());
    }
    std::set<std::string> found;
    for (const auto& [relative, bytes] : folder_contents(dir.path()))
    {
        found.insert(relative);
    }
    EXPECT_EQ(found, expected);
    EXPECT_EQ(testing::read_text(dir / "notes.txt"), "kept by the user");
}

TEST(TiledCity, BadSpecsAreRejectedBeforeAnythingIsWritten)
{
    testing::TempDir dir;
    TiledCitySpec spec = small_city();
    spec.tiles_x = 0;
    EXPECT_EQ(write_tiled_city(spec, dir / "a").status.code, Errc::bad_params);
    spec = small_city();
    spec.shapes = {synth::Shape::dome};
    const auto curved = write_tiled_city(spec, dir / "b");
    EXPECT_EQ(curved.status.code, Errc::bad_params);
    EXPECT_NE(curved.status.detail.find("dome"), std::string::npos);
    spec = small_city();
    spec.crs = "EPSG:999999";
    EXPECT_EQ(write_tiled_city(spec, dir / "c").status.code, Errc::bad_params);
    spec = small_city();
    spec.building_count = 500;
    EXPECT_EQ(write_tiled_city(spec, dir / "d").status.code, Errc::bad_params);
    EXPECT_FALSE(std::filesystem::exists(dir / "a"));
    EXPECT_FALSE(std::filesystem::exists(dir / "b"));
    EXPECT_FALSE(std::filesystem::exists(dir / "d"));
}

TEST(TiledCity, RealBuildingsFromCityJson)
{
    const auto path =
        std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / "b_lod_models/3dbag/multi_lod.json";
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << "shared data not present";
    }
    testing::TempDir dir;
    TiledCitySpec spec;
    spec.source = CitySource::cityjson;
    spec.cityjson = path;
    spec.tiles_x = 2;
    spec.tiles_y = 2;
    spec.tile_size_m = 50.0;
    spec.edge_length_m = 1.5;
    spec.ground_edge_length_m = 4.0;
    spec.border_jitter_m = 0.0;
    spec.lot_size_m = 22.0;
    spec.noise_ratio = 0.2;
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    ASSERT_EQ(truth->buildings.size(), 10U);
    // The terrain is not flat, yet the noise leaves the outer border in place: 2 x 2 tiles.
    EXPECT_EQ(truth->tiles.size(), 4U);
    // Near the data's place in RD New ('s-Hertogenbosch), heights in NAP.
    EXPECT_NEAR(truth->srs_origin[0], 153293.0, 20.0);
    EXPECT_NEAR(truth->srs_origin[1], 414155.0, 20.0);
    std::set<std::size_t> straddles;
    double area = 0.0;
    for (const CityBuildingTruth& b : truth->buildings)
    {
        straddles.insert(b.tiles.size());
        EXPECT_GT(b.height_m, 2.0) << b.id;
        EXPECT_GT(b.ground_z, 4.0) << b.id;
        EXPECT_LT(b.ground_z, 6.0) << b.id;
        EXPECT_EQ(b.shape, "cityjson");
    }
    EXPECT_TRUE(straddles.count(4) && straddles.count(2));
    for (const CityTileTruth& tile : truth->tiles)
    {
        const Obj obj = read_obj(dir.path() / tile.mesh_path);
        area += obj_area(obj);
        for (const auto& f : obj.faces)
        {
            EXPECT_GT(triangle_area(obj, f), 1e-10) << tile.name;
        }
    }
    EXPECT_NEAR(area, truth->total_area_m2, 1e-9 * truth->total_area_m2);
}

// Every lot of a larger city (many rotated buildings): a finite, sliver-free surface.
TEST(TiledCity, LargerCityHasNoDegenerateFaces)
{
    testing::TempDir dir;
    TiledCitySpec spec = small_city();
    spec.tiles_x = 2;
    spec.tiles_y = 2;
    spec.tile_size_m = 60.0;
    spec.noise_ratio = 0.2;
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    EXPECT_EQ(truth->tiles.size(), 4U);
    EXPECT_GE(truth->buildings.size(), 25U);
    for (const CityTileTruth& tile : truth->tiles)
    {
        const Obj obj = read_obj(dir.path() / tile.mesh_path);
        for (const Vec3d& p : obj.points)
        {
            ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
        }
        for (const auto& f : obj.faces)
        {
            EXPECT_GT(triangle_area(obj, f), 1e-10) << tile.name;
        }
    }
}

// The Delft LoD1 block at its real place: the buildings' ids are the BGT footprints' gml_id, and
// the footprints the export writes (the walls' lower borders) cover the real ones.
TEST(TiledCity, DelftAtItsRealPositionsMatchesTheRealFootprints)
{
    const std::filesystem::path data(CITYLOD_SHARED_DATA_DIR);
    const auto model = data / "b_lod_models/delft_3dfier/delft.json";
    const auto bgt = data / "c_footprints/delft_bgt/bgt_pand_delft.geojson";
    if (!std::filesystem::exists(model) || !std::filesystem::exists(bgt))
    {
        GTEST_SKIP() << "shared data not present";
    }
    testing::TempDir dir;
    TiledCitySpec spec;
    spec.source = CitySource::cityjson;
    spec.cityjson = model;
    spec.keep_positions = true;
    spec.tiles_x = 2;
    spec.tiles_y = 2;
    spec.edge_length_m = 3.0;
    spec.ground_edge_length_m = 8.0;
    spec.write_geopackage = false;
    auto truth = write_tiled_city(spec, dir.path());
    ASSERT_TRUE(truth.ok()) << truth.status.detail;
    ASSERT_EQ(truth->buildings.size(), 160U);
    std::map<std::string, double> ours;
    for (const CityBuildingTruth& b : truth->buildings)
    {
        double area = 0.0;
        for (const auto& ring : b.footprint)
        {
            for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
            {
                area += 0.5 * (ring[j][0] * ring[i][1] - ring[i][0] * ring[j][1]);
            }
        }
        ours[b.id] = area;
    }
    GDALAllRegister();
    GDALDataset* dataset =
        GDALDataset::Open(bgt.string().c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY);
    ASSERT_NE(dataset, nullptr);
    std::size_t matched = 0;
    std::size_t close = 0;
    for (auto& feature : *dataset->GetLayer(0))
    {
        const auto it = ours.find(feature->GetFieldAsString("gml_id"));
        if (it == ours.end())
        {
            continue;
        }
        ++matched;
        const double real = feature->GetGeometryRef()->toPolygon()->get_Area();
        close += std::abs(it->second - real) <= 0.01 * real ? 1U : 0U;
    }
    GDALClose(dataset);
    EXPECT_EQ(matched, 160U);
    EXPECT_GE(close, 152U) << "footprint areas within 1% of the BGT polygons";
    double area = 0.0;
    for (const CityTileTruth& tile : truth->tiles)
    {
        area += obj_area(read_obj(dir.path() / tile.mesh_path));
    }
    EXPECT_NEAR(area, truth->total_area_m2, 1e-6 * truth->total_area_m2);
}

}  // namespace
}  // namespace citylod::gen
