// The `footprints` split: buildings are the city surface inside their footprint prisms, clipped
// exactly; neighbours share no face and lose none; the tiling, the footprint CRS and the format
// of the footprint file do not change the result.

#include <cmath>
#include <cstdlib>
#include <map>
#include <thread>

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include "citylod/tiler/city.h"
#include "citylod/tiler/georef.h"

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;
using testing::FootprintFeature;
using testing::Polygon2;
using testing::TriList;

struct Scene
{
    TriList surface;
    std::vector<FootprintFeature> footprints;  // export coordinates
    std::map<std::string, double> footprint_area;
};

double ring_area(const Polygon2& ring)
{
    double sum = 0.0;
    for (std::size_t k = 0; k < ring.size(); ++k)
    {
        const auto& p = ring[k];
        const auto& q = ring[(k + 1) % ring.size()];
        sum += p[0] * q[1] - q[0] * p[1];
    }
    return 0.5 * std::abs(sum);
}

// Ground (1 m grid) under buildings whose walls stand on the footprint outlines: two touching
// houses across x = 20, an L on three tiles, a rotated house on four, a courtyard block, a
// self-intersecting footprint over bare ground and one footprint far from the mesh.
Scene make_scene(double wall_noise_m)
{
    Scene scene;
    testing::add_grid(scene.surface, Vec3d(0, 0, 0), Vec3d(80, 0, 0), Vec3d(0, 60, 0), 80, 60);
    const auto house = [&](const std::string& id, const Polygon2& outline, double height)
    {
        TriList building;
        testing::add_prism_building(building, outline, 0.0, height, 0.5);
        if (wall_noise_m > 0.0)
        {
            for (auto& t : building)
            {
                for (Vec3d& p : t)
                {
                    if (p[2] > 0.0 && p[2] < height)
                    {
                        // Deterministic wobble of the wall vertices around the outline.
                        p[0] += wall_noise_m * std::sin(13.1 * p[1] + 7.7 * p[2]);
                        p[1] += wall_noise_m * std::cos(11.3 * p[0] + 5.1 * p[2]);
                    }
                }
            }
        }
        scene.surface.insert(scene.surface.end(), building.begin(), building.end());
        scene.footprints.push_back(FootprintFeature{id, outline, {}, "house " + id});
        scene.footprint_area[id] = ring_area(outline);
    };
    house("a-west", testing::rectangle(14, 4, 26, 12), 6.0);
    house("b-east", testing::rectangle(26, 4, 32, 12), 9.0);
    house("c-ell", Polygon2{{33, 13}, {47, 13}, {47, 18}, {38, 18}, {38, 27}, {33, 27}}, 7.0);
    house("d-turned", testing::rotated_rectangle(60, 40, 10, 7, 30.0), 8.0);

    // Courtyard block: outer walls, inner walls facing the yard, roof without the yard.
    const Polygon2 outer = testing::rectangle(5, 35, 17, 49);
    const Polygon2 yard = testing::rectangle(9, 39, 13, 45);
    testing::add_prism_building(scene.surface, outer, 0.0, 5.0, 0.5);
    scene.surface.erase(scene.surface.end() - 2 * 24 * 28, scene.surface.end());  // its roof grid
    const Polygon2 yard_cw{yard[0], yard[3], yard[2], yard[1]};
    TriList yard_walls;
    testing::add_prism_building(yard_walls, yard_cw, 0.0, 5.0, 0.5);
    yard_walls.erase(yard_walls.end() - 2, yard_walls.end());  // its (ear-clipped) roof
    scene.surface.insert(scene.surface.end(), yard_walls.begin(), yard_walls.end());
    for (int j = 0; j < 14; ++j)
    {
        for (int i = 0; i < 12; ++i)
        {
            const double x = 5 + i;
            const double y = 35 + j;
            if (x >= 9 && x < 13 && y >= 39 && y < 45)
            {
                continue;
            }
            testing::add_grid(scene.surface, Vec3d(x, y, 5.0), Vec3d(1, 0, 0), Vec3d(0, 1, 0), 1,
                              1);
        }
    }
    scene.footprints.push_back(FootprintFeature{"e-yard", outer, {yard}, "courtyard"});
    scene.footprint_area["e-yard"] = ring_area(outer) - ring_area(yard);

    // A bow tie: invalid, made valid into two triangles of bare ground.
    scene.footprints.push_back(
        FootprintFeature{"f-bowtie", Polygon2{{50, 5}, {58, 12}, {58, 5}, {50, 12}}, {}, "bowtie"});
    scene.footprints.push_back(
        FootprintFeature{"g-far", testing::rectangle(300, 300, 310, 310), {}, "far"});
    // A ring of one point repeated (in any CRS): MakeValid leaves no polygon.
    scene.footprints.push_back(
        FootprintFeature{"h-point", Polygon2{{60, 5}, {60, 5}, {60, 5}, {60, 5}}, {}, "point"});
    return scene;
}

struct SplitRun
{
    std::shared_ptr<const City> city;
    std::vector<BuildingMesh> buildings;
    std::vector<BuildingMesh> remainders;
};

SplitRun run(const CityInputSpec& spec)
{
    SplitRun out;
    Result<std::shared_ptr<const City>> city = City::open(spec);
    EXPECT_TRUE(city) << city.status.detail;
    if (!city)
    {
        return out;
    }
    out.city = *city;
    for (std::size_t i = 0; i < out.city->buildings().size(); ++i)
    {
        Result<BuildingMesh> mesh = out.city->load_building(i);
        EXPECT_TRUE(mesh) << mesh.status.detail;
        out.buildings.push_back(mesh ? std::move(*mesh) : BuildingMesh{});
    }
    for (std::size_t t = 0; t < out.city->tiles().size(); ++t)
    {
        Result<BuildingMesh> mesh = out.city->load_remainder(t);
        EXPECT_TRUE(mesh) << mesh.status.detail;
        out.remainders.push_back(mesh ? std::move(*mesh) : BuildingMesh{});
    }
    return out;
}

// Projected area of the roofs (upward faces above 1 m).
double roof_area(const Mesh& mesh)
{
    const Vec3d origin = mesh_origin(mesh);
    double area = 0.0;
    for (auto f : mesh.faces())
    {
        std::array<Vec3d, 3> p;
        std::size_t k = 0;
        for (auto v : mesh.fv_range(f))
        {
            p[k++] = mesh.point(v) + origin;
        }
        const Vec3d n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
        if (p[0][2] > 1.0 && p[1][2] > 1.0 && p[2][2] > 1.0 && n[2] > 0.0)
        {
            area += 0.5 * n[2];
        }
    }
    return area;
}

struct Fixture
{
    testing::ScratchDir dir;
    Scene scene;
    CityInputSpec spec;

    explicit Fixture(double wall_noise_m = 0.0, const testing::TilingSpec& tiling = {})
        : scene(make_scene(wall_noise_m))
    {
        (void)testing::write_tiles(scene.surface, dir.path() / "export", tiling);
        testing::write_metadata(dir.path() / "export", "EPSG:7415", &testing::kDelftOrigin);
        testing::write_geojson(dir.path() / "footprints.geojson", scene.footprints,
                               "urn:ogc:def:crs:EPSG::28992",
                               {testing::kDelftOrigin[0], testing::kDelftOrigin[1]});
        spec.input = dir.path() / "export";
        spec.split = SplitStrategy::footprints;
        spec.footprints = dir.path() / "footprints.geojson";
        spec.footprint_id_field = "id";
    }
};

const FootprintFeature& feature(const Scene& scene, const std::string& id)
{
    for (const FootprintFeature& f : scene.footprints)
    {
        if (f.id == id)
        {
            return f;
        }
    }
    throw std::runtime_error("no footprint " + id);
}

// Writes \p features (export coordinates, placed at kDelftOrigin) with OGR's \p driver in
// \p srs, fields "id" and "name". \return empty, or what failed.
std::string write_ogr(const fs::path& file, const char* driver_name,
                      const std::vector<FootprintFeature>& features, OGRSpatialReference& srs)
{
    GDALAllRegister();
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name);
    if (driver == nullptr)
    {
        return std::string("no OGR driver ") + driver_name;
    }
    GDALDataset* dataset = driver->Create(file.string().c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    if (dataset == nullptr)
    {
        return "cannot create " + file.string();
    }
    std::string problem;
    OGRLayer* layer = dataset->CreateLayer("footprints", &srs, wkbPolygon, nullptr);
    OGRFieldDefn id("id", OFTString);
    OGRFieldDefn name("name", OFTString);
    if (layer == nullptr || layer->CreateField(&id) != OGRERR_NONE ||
        layer->CreateField(&name) != OGRERR_NONE)
    {
        problem = "cannot create the layer of " + file.string();
    }
    for (std::size_t k = 0; problem.empty() && k < features.size(); ++k)
    {
        const FootprintFeature& f = features[k];
        OGRFeature feature(layer->GetLayerDefn());
        feature.SetField("id", f.id.c_str());
        feature.SetField("name", f.name.c_str());
        OGRPolygon polygon;
        std::vector<const Polygon2*> rings{&f.outer};
        for (const Polygon2& hole : f.holes)
        {
            rings.push_back(&hole);
        }
        for (const Polygon2* ring : rings)
        {
            OGRLinearRing r;
            for (const auto& p : *ring)
            {
                r.addPoint(p[0] + testing::kDelftOrigin[0], p[1] + testing::kDelftOrigin[1]);
            }
            r.closeRings();
            polygon.addRing(&r);
        }
        feature.SetGeometry(&polygon);
        if (layer->CreateFeature(&feature) != OGRERR_NONE)
        {
            problem = "cannot write footprint " + f.id + " to " + file.string();
        }
    }
    GDALClose(dataset);
    return problem;
}

TEST(CityFootprints, EveryFootprintGetsExactlyItsBuilding)
{
    Fixture fixture;
    const SplitRun result = run(fixture.spec);
    ASSERT_TRUE(result.city);
    const auto& refs = result.city->buildings();
    std::vector<std::string> ids;
    for (const BuildingRef& ref : refs)
    {
        ids.push_back(ref.id);
    }
    EXPECT_EQ(ids, (std::vector<std::string>{"a-west", "b-east", "c-ell", "d-turned", "e-yard",
                                             "f-bowtie"}));
    std::map<std::string, std::size_t> tiles;
    for (std::size_t i = 0; i < refs.size(); ++i)
    {
        const BuildingRef& ref = refs[i];
        const Mesh& mesh = result.buildings[i].mesh;
        tiles[ref.id] = ref.source_tiles.size();
        // Clipped exactly: every vertex inside or on its own footprint.
        const FootprintFeature& f = feature(fixture.scene, ref.id);
        const Vec3d origin = mesh_origin(mesh);
        for (auto v : mesh.vertices())
        {
            const Vec3d p = mesh.point(v) + origin;
            const double x = p[0] - testing::kDelftOrigin[0];
            const double y = p[1] - testing::kDelftOrigin[1];
            ASSERT_TRUE(testing::inside_or_on(f.outer, x, y, 1e-3) || ref.id == "f-bowtie")
                << ref.id << " has a vertex outside its footprint: " << x << ", " << y;
            for (const Polygon2& hole : f.holes)
            {
                // Holes here are axis-aligned rectangles (hole[0] lowest, hole[2] highest corner).
                const bool in_yard = x > hole[0][0] + 1e-6 && x < hole[2][0] - 1e-6 &&
                                     y > hole[0][1] + 1e-6 && y < hole[2][1] - 1e-6;
                ASSERT_FALSE(in_yard) << ref.id << " reaches into its courtyard";
            }
        }
        // Its roof, and only its roof: the projected roof area is the footprint's.
        if (ref.id != "f-bowtie")
        {
            EXPECT_NEAR(roof_area(mesh), fixture.scene.footprint_area[ref.id], 1e-6) << ref.id;
        }
        // Attributes travel with the building.
        ASSERT_EQ(ref.attributes.size(), 2U);
        EXPECT_EQ(ref.attributes[0].first, "id");
        EXPECT_EQ(ref.attributes[0].second, ref.id);
        EXPECT_EQ(ref.attributes[1].first, "name");
        // Outline vertices are shared with the ground outside: locked; roof centres are not.
        const auto locked = std::count(result.buildings[i].locked_vertices.begin(),
                                       result.buildings[i].locked_vertices.end(), 1);
        EXPECT_GT(locked, 0) << ref.id;
        if (ref.id != "f-bowtie")  // bare ground: nearly all of it is outline
        {
            EXPECT_LT(static_cast<std::size_t>(locked), mesh.n_vertices() / 2) << ref.id;
        }
    }
    EXPECT_EQ(tiles["a-west"], 2U);
    EXPECT_EQ(tiles["c-ell"], 3U);
    EXPECT_EQ(tiles["d-turned"], 4U);

    // No face shared, none lost: buildings and remainders add up to the city.
    double area = 0.0;
    for (const BuildingMesh& mesh : result.buildings)
    {
        area += testing::measure(mesh.mesh).area;
    }
    for (const BuildingMesh& mesh : result.remainders)
    {
        area += testing::measure(mesh.mesh).area;
    }
    const double truth = testing::soup_area(fixture.scene.surface);
    EXPECT_NEAR(area, truth, 1e-9 * truth);

    // The bow tie was made valid, the far footprint and the one-point ring skipped: all reported,
    // the ring as a footprint that could not be made valid.
    std::string warnings;
    for (const std::string& w : result.city->warnings())
    {
        warnings += w + "\n";
    }
    EXPECT_NE(warnings.find("made valid"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("g-far"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("(id h-point): invalid polygon that cannot be made valid, skipped"),
              std::string::npos)
        << warnings;
    for (const BuildingRef& ref : result.city->buildings())
    {
        EXPECT_NE(ref.id, "h-point");
    }
}

TEST(CityFootprints, ClippedWallsAndTheTilingDoNotChangeTheBuildings)
{
    testing::TilingSpec moved;
    moved.grid_offset_m = {6.5, -3.25};
    moved.tile_size_m = 13.0;
    Fixture tiled(0.04);
    Fixture retiled(0.04, moved);
    const SplitRun a = run(tiled.spec);
    const SplitRun b = run(retiled.spec);
    ASSERT_TRUE(a.city && b.city);
    ASSERT_EQ(a.buildings.size(), b.buildings.size());
    double total = 0.0;
    for (std::size_t i = 0; i < a.buildings.size(); ++i)
    {
        const testing::SurfaceMeasure ma = testing::measure(a.buildings[i].mesh);
        const testing::SurfaceMeasure mb = testing::measure(b.buildings[i].mesh);
        // Exact but for facade pieces (thinner than 1 mm seen from above) within 1 mm of an
        // outline, whose owner depends on how the tiles cut them (docs/tiler.md).
        EXPECT_NEAR(ma.area, mb.area, 1e-5 * ma.area) << a.city->buildings()[i].id;
        EXPECT_NEAR((ma.centroid - mb.centroid).norm(), 0.0, 1e-4);
        total += ma.area;
    }
    for (const BuildingMesh& mesh : a.remainders)
    {
        total += testing::measure(mesh.mesh).area;
    }
    const double truth = testing::soup_area(tiled.scene.surface);
    EXPECT_NEAR(total, truth, 1e-9 * truth);
}

TEST(CityFootprints, MarginTakesTheGroundAroundWithoutOverlap)
{
    Fixture fixture;
    fixture.spec.footprint_margin_m = 0.75;
    const SplitRun wide = run(fixture.spec);
    fixture.spec.footprint_margin_m = 0.0;
    const SplitRun tight = run(fixture.spec);
    ASSERT_TRUE(wide.city && tight.city);
    double area = 0.0;
    for (std::size_t i = 0; i < wide.buildings.size(); ++i)
    {
        EXPECT_GT(testing::measure(wide.buildings[i].mesh).area,
                  testing::measure(tight.buildings[i].mesh).area);
        area += testing::measure(wide.buildings[i].mesh).area;
    }
    for (const BuildingMesh& mesh : wide.remainders)
    {
        area += testing::measure(mesh.mesh).area;
    }
    const double truth = testing::soup_area(fixture.scene.surface);
    EXPECT_NEAR(area, truth, 1e-9 * truth);
    // a-west's buffer reaches into b-east's footprint, which keeps its roof.
    EXPECT_NEAR(roof_area(wide.buildings[1].mesh), fixture.scene.footprint_area["b-east"], 1e-6);
}

TEST(CityFootprints, FootprintsInAnotherCrsAndFormatAreReprojected)
{
    Fixture fixture;
    // The walls stand exactly on the outlines: a reprojection round trip (about 0.4 mm here) would
    // move them in or out of their footprint. A margin keeps them inside in every run.
    fixture.spec.footprint_margin_m = 0.05;
    const SplitRun reference = run(fixture.spec);
    ASSERT_TRUE(reference.city);

    // The same footprints in WGS84 (GeoJSON, lon/lat) and in a GeoPackage in RD New.
    GDALAllRegister();
    OGRSpatialReference rd;
    rd.importFromEPSG(28992);
    rd.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> to_wgs84(
        OGRCreateCoordinateTransformation(&rd, &wgs84));
    ASSERT_TRUE(to_wgs84);
    std::vector<FootprintFeature> lonlat = fixture.scene.footprints;
    for (FootprintFeature& f : lonlat)
    {
        for (Polygon2* ring : {&f.outer})
        {
            for (auto& p : *ring)
            {
                double x = p[0] + testing::kDelftOrigin[0];
                double y = p[1] + testing::kDelftOrigin[1];
                ASSERT_TRUE(to_wgs84->Transform(1, &x, &y));
                p = {x, y};
            }
        }
        for (Polygon2& hole : f.holes)
        {
            for (auto& p : hole)
            {
                double x = p[0] + testing::kDelftOrigin[0];
                double y = p[1] + testing::kDelftOrigin[1];
                ASSERT_TRUE(to_wgs84->Transform(1, &x, &y));
                p = {x, y};
            }
        }
    }
    testing::write_geojson(fixture.dir.path() / "wgs84.geojson", lonlat, "");

    const fs::path gpkg = fixture.dir.path() / "footprints.gpkg";
    ASSERT_EQ(write_ogr(gpkg, "GPKG", fixture.scene.footprints, rd), "");

    for (const fs::path& file : {fixture.dir.path() / "wgs84.geojson", gpkg})
    {
        fixture.spec.footprints = file;
        const SplitRun other = run(fixture.spec);
        ASSERT_TRUE(other.city);
        ASSERT_EQ(other.buildings.size(), reference.buildings.size()) << file;
        const bool exact = file == gpkg;
        // The party wall of a-west and b-east lies on both outlines: a sub-millimetre shift hands
        // it from one to the other, so the pair is compared as one.
        const auto key = [](const std::string& id)
        { return id == "b-east" ? std::string("a-west") : id; };
        std::map<std::string, testing::SurfaceMeasure> got;
        std::map<std::string, testing::SurfaceMeasure> want;
        for (std::size_t i = 0; i < other.buildings.size(); ++i)
        {
            EXPECT_EQ(other.city->buildings()[i].id, reference.city->buildings()[i].id);
            for (const auto& [measures, mesh] : {std::pair{&got, &other.buildings[i].mesh},
                                                 std::pair{&want, &reference.buildings[i].mesh}})
            {
                testing::SurfaceMeasure& m = (*measures)[key(reference.city->buildings()[i].id)];
                const testing::SurfaceMeasure part = testing::measure(*mesh);
                m.centroid =
                    (m.centroid * m.area + part.centroid * part.area) / (m.area + part.area);
                m.area += part.area;
            }
        }
        for (const auto& [id, a] : got)
        {
            const testing::SurfaceMeasure& b = want.at(id);
            EXPECT_NEAR(a.area, b.area, (exact ? 1e-9 : 1e-4) * b.area) << file << " " << id;
            EXPECT_NEAR((a.centroid - b.centroid).norm(), 0.0, exact ? 1e-7 : 1e-3) << id;
        }
    }
}

TEST(CityFootprints, ShapefileAndFlatGeobufGiveTheSameBuildingsAsGeoJson)
{
    Fixture fixture;
    fixture.spec.footprint_margin_m = 0.05;  // as above: walls on the outlines stay put
    const SplitRun reference = run(fixture.spec);
    ASSERT_TRUE(reference.city);
    ASSERT_FALSE(reference.buildings.empty());
    OGRSpatialReference rd;  // the GeoJSON's CRS: no reprojection, the same numbers
    rd.importFromEPSG(28992);
    rd.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    const auto total_area = [](const std::vector<BuildingMesh>& meshes)
    {
        double area = 0.0;
        for (const BuildingMesh& m : meshes)
        {
            area += testing::measure(m.mesh).area;
        }
        return area;
    };
    for (const auto& [driver, name] :
         {std::pair{"ESRI Shapefile", "footprints.shp"}, std::pair{"FlatGeobuf", "footprints.fgb"}})
    {
        const fs::path file = fixture.dir.path() / name;
        ASSERT_EQ(write_ogr(file, driver, fixture.scene.footprints, rd), "");
        fixture.spec.footprints = file;
        const SplitRun other = run(fixture.spec);
        ASSERT_TRUE(other.city) << driver;
        ASSERT_EQ(other.buildings.size(), reference.buildings.size()) << driver;
        for (std::size_t i = 0; i < other.buildings.size(); ++i)
        {
            const BuildingRef& got = other.city->buildings()[i];
            const BuildingRef& want = reference.city->buildings()[i];
            EXPECT_EQ(got.id, want.id) << driver;
            EXPECT_EQ(got.attributes, want.attributes) << driver << " " << want.id;
            const testing::SurfaceMeasure a = testing::measure(other.buildings[i].mesh);
            const testing::SurfaceMeasure b = testing::measure(reference.buildings[i].mesh);
            EXPECT_NEAR(a.area, b.area, 1e-9 * b.area) << driver << " " << want.id;
            EXPECT_NEAR((a.centroid - b.centroid).norm(), 0.0, 1e-7) << driver << " " << want.id;
        }
        const double want_remainder = total_area(reference.remainders);
        EXPECT_NEAR(total_area(other.remainders), want_remainder, 1e-9 * want_remainder) << driver;
    }
}

TEST(CityFootprints, EnuExportWithWgs84Footprints)
{
    // The same scene in an ENU frame: footprints in WGS84, mapped through the tangent plane.
    Fixture reference;
    reference.spec.footprint_margin_m = 0.05;
    const SplitRun expected = run(reference.spec);
    ASSERT_TRUE(expected.city);

    testing::ScratchDir dir;
    (void)testing::write_tiles(reference.scene.surface, dir.path() / "export", {});
    testing::write_metadata(dir.path() / "export", "ENU:52.0,4.36", nullptr);
    GeoReference enu;
    enu.crs = "ENU:52.0,4.36";
    enu.enu = true;
    enu.enu_lat_deg = 52.0;
    enu.enu_lon_deg = 4.36;
    Result<Wgs84Converter> converter = Wgs84Converter::create(enu);
    ASSERT_TRUE(converter);
    std::vector<FootprintFeature> lonlat = reference.scene.footprints;
    for (FootprintFeature& f : lonlat)
    {
        for (auto& p : f.outer)
        {
            const auto ll = converter->to_wgs84({p[0], p[1], 0.0});
            ASSERT_TRUE(ll);
            p = {(*ll)[0], (*ll)[1]};
        }
        for (Polygon2& hole : f.holes)
        {
            for (auto& p : hole)
            {
                const auto ll = converter->to_wgs84({p[0], p[1], 0.0});
                ASSERT_TRUE(ll);
                p = {(*ll)[0], (*ll)[1]};
            }
        }
    }
    testing::write_geojson(dir.path() / "wgs84.geojson", lonlat, "");
    CityInputSpec spec = reference.spec;
    spec.input = dir.path() / "export";
    spec.footprints = dir.path() / "wgs84.geojson";
    const SplitRun got = run(spec);
    ASSERT_TRUE(got.city);
    EXPECT_TRUE(got.city->georeference().enu);
    ASSERT_EQ(got.buildings.size(), expected.buildings.size());
    for (std::size_t i = 0; i < got.buildings.size(); ++i)
    {
        const std::string& id = got.city->buildings()[i].id;
        EXPECT_EQ(id, expected.city->buildings()[i].id);
        if (id == "a-west" || id == "b-east")
        {
            continue;  // their party wall may change hands (see above)
        }
        const double a = testing::measure(got.buildings[i].mesh).area;
        const double b = testing::measure(expected.buildings[i].mesh).area;
        EXPECT_NEAR(a, b, 1e-4 * b) << id;
    }
}

TEST(CityFootprints, ConcurrentLoadsGiveTheSameMeshes)
{
    Fixture fixture;
    fixture.spec.tile_cache_bytes = 1;  // every load decodes its tiles again, concurrently
    Result<std::shared_ptr<const City>> opened = City::open(fixture.spec);
    ASSERT_TRUE(opened);
    const City& city = **opened;
    std::vector<std::size_t> sequential;
    for (std::size_t i = 0; i < city.buildings().size(); ++i)
    {
        Result<BuildingMesh> mesh = city.load_building(i);
        ASSERT_TRUE(mesh);
        sequential.push_back(mesh->mesh.n_faces());
    }
    std::vector<std::size_t> parallel(sequential.size(), 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < 3; ++t)
    {
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = static_cast<std::size_t>(t); i < parallel.size(); i += 3)
                {
                    Result<BuildingMesh> mesh = city.load_building(i);
                    parallel[i] = mesh ? mesh->mesh.n_faces() : 0;
                }
            });
    }
    for (std::thread& thread : threads)
    {
        thread.join();
    }
    EXPECT_EQ(parallel, sequential);
}

TEST(CityFootprints, TilesReadBackFromTheScratchFileGiveIdenticalMeshes)
{
    Fixture fixture;
    Result<std::shared_ptr<const City>> cached = City::open(fixture.spec);
    fixture.spec.tile_cache_bytes = 1;  // no tile survives the open pass: all come back from disk
    Result<std::shared_ptr<const City>> reread = City::open(fixture.spec);
    ASSERT_TRUE(cached && reread);
    testing::expect_same_city(**cached, **reread);
}

TEST(CityFootprints, WithoutAScratchFileTilesAreReadFromTheirMeshFilesAgain)
{
    Fixture fixture;
    Result<std::shared_ptr<const City>> cached = City::open(fixture.spec);
    // No temp folder: the scratch file cannot be made, so every miss parses the tile's mesh again.
    const char* tmpdir = std::getenv("TMPDIR");
    const std::string saved = tmpdir != nullptr ? tmpdir : "";
    ::setenv("TMPDIR", (fixture.dir.path() / "no such folder").c_str(), 1);
    fixture.spec.tile_cache_bytes = 1;
    Result<std::shared_ptr<const City>> reread = City::open(fixture.spec);
    if (tmpdir != nullptr)
    {
        ::setenv("TMPDIR", saved.c_str(), 1);
    }
    else
    {
        ::unsetenv("TMPDIR");
    }
    ASSERT_TRUE(cached && reread);
    testing::expect_same_city(**cached, **reread);
}

TEST(CityFootprints, PerTileJobsCoverEveryBuildingOnce)
{
    Fixture fixture;
    Result<std::shared_ptr<const City>> whole = City::open(fixture.spec);
    ASSERT_TRUE(whole) << whole.status.detail;
    std::vector<std::string> seen;
    for (const TileRef& tile : (*whole)->tiles())
    {
        CityInputSpec spec = fixture.spec;
        spec.only_tiles = {tile.name};
        Result<std::shared_ptr<const City>> job = City::open(spec);
        ASSERT_TRUE(job);
        for (std::size_t i = 0; i < (*job)->buildings().size(); ++i)
        {
            seen.push_back((*job)->buildings()[i].id);
            // A job builds its buildings from every tile they touch: same mesh as the whole run.
            const auto in_whole =
                std::find_if((*whole)->buildings().begin(), (*whole)->buildings().end(),
                             [&](const BuildingRef& r) { return r.id == seen.back(); });
            ASSERT_NE(in_whole, (*whole)->buildings().end());
            Result<BuildingMesh> a = (*job)->load_building(i);
            Result<BuildingMesh> b = (*whole)->load_building(
                static_cast<std::size_t>(in_whole - (*whole)->buildings().begin()));
            ASSERT_TRUE(a && b);
            EXPECT_EQ(a->mesh.n_faces(), b->mesh.n_faces());
            EXPECT_EQ(testing::measure(a->mesh).area, testing::measure(b->mesh).area);
        }
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(seen.size(), (*whole)->buildings().size());
    EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end());

    // A bbox job takes the buildings whose reference point is inside.
    CityInputSpec spec = fixture.spec;
    spec.only_bbox =
        std::array<double, 4>{testing::kDelftOrigin[0] + 0, testing::kDelftOrigin[1] + 0,
                              testing::kDelftOrigin[0] + 33, testing::kDelftOrigin[1] + 30};
    Result<std::shared_ptr<const City>> box = City::open(spec);
    ASSERT_TRUE(box);
    ASSERT_EQ((*box)->buildings().size(), 2U);
    EXPECT_EQ((*box)->buildings()[0].id, "a-west");
    EXPECT_EQ((*box)->buildings()[1].id, "b-east");
}

TEST(CityFootprints, BadFootprintInputsNameTheFile)
{
    Fixture fixture;
    fixture.spec.footprints = fixture.dir.path() / "nothere.gpkg";
    Result<std::shared_ptr<const City>> missing = City::open(fixture.spec);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.status.detail.find("nothere.gpkg"), std::string::npos);
    EXPECT_EQ(missing.status.detail.find('\n'), std::string::npos);

    fixture.spec.footprints = fixture.dir.path() / "footprints.geojson";
    fixture.spec.footprint_id_field = "gml_id";
    Result<std::shared_ptr<const City>> field = City::open(fixture.spec);
    ASSERT_FALSE(field);
    EXPECT_NE(field.status.detail.find("gml_id"), std::string::npos);
    EXPECT_NE(field.status.detail.find("footprints.geojson"), std::string::npos);

    std::vector<FootprintFeature> twice = fixture.scene.footprints;
    twice.push_back(twice.front());
    testing::write_geojson(fixture.dir.path() / "twice.geojson", twice,
                           "urn:ogc:def:crs:EPSG::28992",
                           {testing::kDelftOrigin[0], testing::kDelftOrigin[1]});
    fixture.spec.footprints = fixture.dir.path() / "twice.geojson";
    fixture.spec.footprint_id_field = "id";
    Result<std::shared_ptr<const City>> duplicate = City::open(fixture.spec);
    ASSERT_FALSE(duplicate);
    EXPECT_NE(duplicate.status.detail.find("duplicate"), std::string::npos);

    testing::write_text(fixture.dir.path() / "garbage.geojson", "{ this is not json");
    fixture.spec.footprints = fixture.dir.path() / "garbage.geojson";
    Result<std::shared_ptr<const City>> garbage = City::open(fixture.spec);
    ASSERT_FALSE(garbage);
    EXPECT_NE(garbage.status.detail.find("garbage.geojson"), std::string::npos);

    fixture.spec.footprints.clear();
    Result<std::shared_ptr<const City>> none = City::open(fixture.spec);
    ASSERT_FALSE(none);
    EXPECT_EQ(none.status.code, Errc::bad_params);
}

}  // namespace
}  // namespace citylod::tiler
