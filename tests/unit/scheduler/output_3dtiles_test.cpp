// 3D Tiles 1.1 output: the official tileset schema and tree rules, geometricError from the measured
// LOD errors, the georeference (root ENU->ECEF transform within 5 cm), and every .glb through the
// Khronos glTF Validator (integration).
#include "citylod/scheduler/output_3dtiles.h"

#include <cmath>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include "output_test_support.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::SimplifiedBuilding;
using Point = std::array<double, 3>;

// UTM zone 31N, 80 km west of the central meridian: grid north is about 0.9 degrees off true
// north and the scale factor is not 1, so a plain shift of CRS axes would miss by decimetres.
tiler::GeoReference utm_georef()
{
    tiler::GeoReference georef;
    georef.crs = "EPSG:32631";
    georef.epsg = 32631;
    georef.origin = {420000.0, 5800000.0, 45.0};
    return georef;
}

bool utm_to_wgs84(const Point& crs, Point& lonlath)
{
    double lat = 0.0;
    double lon = 0.0;
    GeographicLib::UTMUPS::Reverse(31, true, crs[0], crs[1], lat, lon);
    lonlath = {lon, lat, crs[2]};
    return true;
}

Point ecef_of_crs(const Point& crs)
{
    Point geo{};
    utm_to_wgs84(crs, geo);
    Point ecef{};
    GeographicLib::Geocentric::WGS84().Forward(geo[1], geo[0], geo[2], ecef[0], ecef[1], ecef[2]);
    return ecef;
}

class Tiles3dOutput : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        buildings_ = new std::vector<SimplifiedBuilding>();
        buildings_->push_back(
            testing::make_simplified("house/1", synth::Shape::gable, 11, {10.0, 5.0, 0.0}));
        buildings_->push_back(
            testing::make_simplified("house 2", synth::Shape::hip, 13, {250.0, -180.0, 3.0}));
    }
    static void TearDownTestSuite()
    {
        delete buildings_;
        buildings_ = nullptr;
    }
    static std::vector<BuildingOutput> outputs() { return testing::outputs_of(*buildings_); }
    static Tiles3dOptions georeferenced(bool quantize = false)
    {
        Tiles3dOptions options;
        options.to_wgs84 = utm_to_wgs84;
        options.glb.quantize = quantize;
        return options;
    }

    static std::vector<SimplifiedBuilding>* buildings_;
};

std::vector<SimplifiedBuilding>* Tiles3dOutput::buildings_ = nullptr;

std::vector<json> lod_chain(const json& top)
{
    std::vector<json> chain{top};
    while (chain.back().contains("children"))
    {
        EXPECT_EQ(chain.back()["children"].size(), 1u);
        chain.push_back(chain.back()["children"][0]);
    }
    return chain;
}

TEST_F(Tiles3dOutput, TilesetIsSchemaValidWithCoarseToFineChainsAndMeasuredErrors)
{
    const auto dir = testing::temp_dir("tiles");
    const std::vector<BuildingOutput> buildings = outputs();
    Result<Tiles3dReport> report = write_3dtiles(dir, buildings, utm_georef(), georeferenced());
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->tiles, 4u);
    ASSERT_EQ(report->files.size(), 5u);
    EXPECT_EQ(report->files.back(), "tileset.json");
    EXPECT_EQ(report->files.front(), "house_1_lod0.glb") << "unsafe id characters replaced";

    const json tileset = json::parse(testing::read_text(dir / "tileset.json"));
    EXPECT_EQ(tileset["asset"]["version"], "1.1");
    const json& root = tileset["root"];
    ASSERT_TRUE(root.contains("transform"));
    EXPECT_EQ(root["refine"], "REPLACE");
    EXPECT_GE(tileset["geometricError"].get<double>(), root["geometricError"].get<double>());
    ASSERT_EQ(root["children"].size(), buildings.size());
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        const std::vector<json> chain = lod_chain(root["children"][b]);
        ASSERT_EQ(chain.size(), buildings[b].lods.size());
        EXPECT_EQ(root["children"][b]["extras"]["id"], buildings[b].id);
        // chain[0] is the coarsest LOD; its error is the largest measured one.
        double expected = 0.0;
        std::vector<double> running;
        for (const LodOutput& lod : buildings[b].lods)
        {
            expected = std::max(expected, lod.error.hausdorff_m);
            running.push_back(expected);
        }
        for (std::size_t depth = 0; depth < chain.size(); ++depth)
        {
            const std::size_t k = chain.size() - 1 - depth;
            EXPECT_EQ(chain[depth]["refine"], "REPLACE");
            EXPECT_DOUBLE_EQ(chain[depth]["geometricError"].get<double>(), running[k]);
            EXPECT_EQ(chain[depth]["content"]["uri"].get<std::string>(), report->files[b * 2 + k]);
            EXPECT_TRUE(std::filesystem::exists(dir / chain[depth]["content"]["uri"]));
            EXPECT_EQ(chain[depth]["boundingVolume"]["box"].size(), 12u);
        }
        EXPECT_GT(running.back(), 0.0) << "the coarsest LOD has a measured error";
        EXPECT_LE(running.back(), root["geometricError"].get<double>());
    }

    const std::string python = testing::python_with_jsonschema();
    if (python.empty())
    {
        GTEST_SKIP() << "no python3 with jsonschema (Debian: python3-jsonschema, installed by "
                        "scripts/bootstrap.sh): schema validation not run";
    }
    const testing::CommandResult result = testing::shell(
        python + " " + testing::quoted(testing::schema_dir() / "validate_tileset.py") +
        " --strict " + testing::quoted(dir / "tileset.json"));
    EXPECT_EQ(result.exit_code, 0) << result.out;
    testing::cleanup(dir);
}

// Composes glTF (Y up) -> tile (Z up) -> building transform -> root transform, and compares each
// drawn vertex with the ECEF position of the mesh vertex its CRS coordinates name.
void expect_placed_within(const std::filesystem::path& dir,
                          const std::vector<BuildingOutput>& buildings,
                          const tiler::GeoReference& georef, double tolerance)
{
    const json tileset = json::parse(testing::read_text(dir / "tileset.json"));
    const auto root = tileset["root"]["transform"].get<std::array<double, 16>>();
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        const json& top = tileset["root"]["children"][b];
        const auto local = top["transform"].get<std::array<double, 16>>();
        const std::vector<json> chain = lod_chain(top);
        for (std::size_t depth = 0; depth < chain.size(); ++depth)
        {
            const std::size_t k = chain.size() - 1 - depth;
            const testing::GlbContents glb =
                testing::read_glb(dir / chain[depth]["content"]["uri"].get<std::string>());
            ASSERT_TRUE(glb.error.empty()) << glb.error;
            const Mesh& mesh = *buildings[b].lods[k].mesh;
            ASSERT_EQ(glb.positions.size(), mesh.n_vertices());
            ASSERT_EQ(glb.triangles, mesh.n_faces());
            std::vector<Point> expected;
            const Vec3d origin = mesh_origin(mesh);
            for (const auto v : mesh.vertices())
            {
                const Vec3d p = mesh.point(v) + origin;
                expected.push_back(ecef_of_crs(
                    {georef.origin[0] + p[0], georef.origin[1] + p[1], georef.origin[2] + p[2]}));
            }
            double worst = 0.0;
            for (const Point& g : glb.positions)
            {
                const Point tile{g[0] + local[12], -g[2] + local[13], g[1] + local[14]};
                Point ecef{};
                for (std::size_t row = 0; row < 3; ++row)
                {
                    ecef[row] = root[row] * tile[0] + root[4 + row] * tile[1] +
                                root[8 + row] * tile[2] + root[12 + row];
                }
                double best = INFINITY;
                for (const Point& e : expected)
                {
                    best =
                        std::min(best, std::hypot(ecef[0] - e[0], ecef[1] - e[1], ecef[2] - e[2]));
                }
                worst = std::max(worst, best);
            }
            EXPECT_LE(worst, tolerance) << buildings[b].id << " LOD " << k;
        }
    }
}

TEST_F(Tiles3dOutput, RootTransformPutsBuildingsWhereTheirCrsCoordinatesSay)
{
    const std::vector<BuildingOutput> buildings = outputs();
    for (const bool quantize : {false, true})
    {
        SCOPED_TRACE(quantize ? "quantised" : "float");
        const auto dir = testing::temp_dir(quantize ? "tiles_q" : "tiles_f");
        Result<Tiles3dReport> report =
            write_3dtiles(dir, buildings, utm_georef(), georeferenced(quantize));
        ASSERT_TRUE(report.ok()) << report.status.detail;
        // The origin is mid-city at the lowest point, and its WGS84 position is where UTM says.
        Point geo{};
        utm_to_wgs84(report->origin_crs, geo);
        EXPECT_NEAR(report->origin_wgs84[0], geo[0], 1e-12);
        EXPECT_NEAR(report->origin_wgs84[1], geo[1], 1e-12);
        expect_placed_within(dir, buildings, utm_georef(), 0.05);
        testing::cleanup(dir);
    }
}

TEST_F(Tiles3dOutput, FailedConversionReturnsAnErrorAndLeavesNoFile)
{
    const auto dir = testing::temp_dir("tiles_fail");
    Tiles3dOptions options = georeferenced();
    const double limit = utm_georef().origin[0] + 100.0;  // the second building is beyond
    options.to_wgs84 = [limit](const Point& crs, Point& out)
    { return crs[0] < limit && utm_to_wgs84(crs, out); };
    const std::vector<BuildingOutput> buildings = outputs();
    options.origin = Point{utm_georef().origin[0], utm_georef().origin[1], 45.0};
    Result<Tiles3dReport> report = write_3dtiles(dir, buildings, utm_georef(), options);
    EXPECT_EQ(report.status.code, Errc::invalid_geometry);
    EXPECT_NE(report.status.detail.find("house 2"), std::string::npos) << report.status.detail;
    EXPECT_TRUE(std::filesystem::is_empty(dir));

    EXPECT_EQ(
        write_3dtiles(dir, std::span<const BuildingOutput>{}, utm_georef(), options).status.code,
        Errc::bad_params);
    std::vector<BuildingOutput> twins = outputs();
    twins[1].id = twins[0].id;
    EXPECT_EQ(write_3dtiles(dir, twins, utm_georef(), options).status.code, Errc::bad_params);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
    testing::cleanup(dir);
}

TEST_F(Tiles3dOutput, WithoutConversionTheTilesetIsLocalAndDeterministic)
{
    const auto dir = testing::temp_dir("tiles_local");
    const std::vector<BuildingOutput> buildings = outputs();
    ASSERT_TRUE(write_3dtiles(dir / "a", buildings, utm_georef()).ok());
    ASSERT_TRUE(write_3dtiles(dir / "b", buildings, utm_georef()).ok());
    const json tileset = json::parse(testing::read_text(dir / "a" / "tileset.json"));
    EXPECT_FALSE(tileset["root"].contains("transform"));
    for (const auto& entry : std::filesystem::directory_iterator(dir / "a"))
    {
        EXPECT_EQ(testing::read_text(entry.path()),
                  testing::read_text(dir / "b" / entry.path().filename()))
            << entry.path().filename();
    }
    testing::cleanup(dir);
}

TEST(Glb, LocalFrameIsYUpWithEveryTriangle)
{
    synth::BuildingSpec spec;
    spec.shape = synth::Shape::gable;
    spec.edge_length_m = 2.0;
    synth::SyntheticBuilding house = synth::make_building(spec);
    const auto dir = testing::temp_dir("glb");
    ASSERT_TRUE(write_glb(house.clean, {}, dir / "house.glb").ok());
    const testing::GlbContents glb = testing::read_glb(dir / "house.glb");
    ASSERT_TRUE(glb.error.empty()) << glb.error;
    EXPECT_EQ(glb.triangles, house.clean.n_faces());
    ASSERT_EQ(glb.positions.size(), house.clean.n_vertices());
    double worst = 0.0;
    for (const auto& g : glb.positions)
    {
        double best = INFINITY;
        for (const auto v : house.clean.vertices())
        {
            const Vec3d& p = house.clean.point(v);
            best = std::min(best, std::hypot(g[0] - p[0], g[1] - p[2], g[2] + p[1]));
        }
        worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-5);
    EXPECT_EQ(write_glb(house.clean, std::vector<std::int32_t>(2, 0), dir / "bad.glb").code,
              Errc::bad_params);
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.glb"));
    testing::cleanup(dir);
}

// Labelled integration (integration_labels.cmake): runs node and the npm package.
TEST(Tiles3dIntegration, GltfValidatorAcceptsEveryGlb)
{
    const std::string validator = testing::gltf_validator_dir();
    if (testing::shell("node --version").exit_code != 0 || validator.empty())
    {
        GTEST_SKIP() << "node or the gltf-validator npm package is missing: run "
                        "scripts/install-gltf-validator.sh (called by scripts/bootstrap.sh)";
    }
    const auto dir = testing::temp_dir("tiles_gltf");
    const std::vector<SimplifiedBuilding> sources{
        testing::make_simplified("a", synth::Shape::dormers, 21, {0.0, 0.0, 0.0}),
        testing::make_simplified("b", synth::Shape::l_shape, 22, {40.0, 10.0, 0.0})};
    std::vector<BuildingOutput> buildings;
    for (const auto& source : sources)
    {
        buildings.push_back(source.output());
    }
    Tiles3dOptions options;
    options.to_wgs84 = utm_to_wgs84;
    ASSERT_TRUE(write_3dtiles(dir / "float", buildings, utm_georef(), options).ok());
    options.glb.quantize = true;
    ASSERT_TRUE(write_3dtiles(dir / "quantised", buildings, utm_georef(), options).ok());
    ASSERT_TRUE(
        write_glb(sources[0].meshes.back(), sources[0].regions.back(), dir / "local.glb").ok());

    std::string files;
    std::size_t count = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    {
        if (entry.path().extension() == ".glb")
        {
            files += " " + testing::quoted(entry.path());
            ++count;
        }
    }
    EXPECT_EQ(count, 9u);
    const testing::CommandResult result =
        testing::shell("GLTF_VALIDATOR_DIR=" + testing::quoted(validator) + " node " +
                       testing::quoted(testing::schema_dir() / "validate_gltf.cjs") +
                       " --warnings-as-errors" + files);
    EXPECT_EQ(result.exit_code, 0) << result.out;
    testing::cleanup(dir);
}

}  // namespace
}  // namespace citylod::scheduler
