// Real LoD1/LoD2 buildings read from CityJSON as ground truth.

#include "citylod/gen/cityjson.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.h"

namespace citylod::gen
{
namespace
{

const std::filesystem::path kModels =
    std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / "b_lod_models";

struct RealFile
{
    std::string name;
    std::string path;
    std::size_t max_buildings;
    std::string version;
    std::size_t min_buildings;
};

class RealCityJson : public ::testing::TestWithParam<RealFile>
{
};

// The clean mesh is a valid triangle mesh, its faces lie on their truth planes and the planes hold
// (almost) all of the area.
TEST_P(RealCityJson, DensifiedBuildingsLieOnTheirTruthPlanes)
{
    const RealFile file = GetParam();
    if (!std::filesystem::exists(kModels / file.path))
    {
        GTEST_SKIP() << "shared data not present: " << file.path;
    }
    auto model = read_cityjson(kModels / file.path,
                               {.building_ids = {}, .max_buildings = file.max_buildings});
    ASSERT_TRUE(model.ok()) << model.status.detail;
    EXPECT_EQ(model->version, file.version);
    ASSERT_GE(model->buildings.size(), file.min_buildings);
    double residual = 0.0;
    for (const auto& building : model->buildings)
    {
        residual = std::max(residual, building.max_plane_residual_m);
        EXPECT_GT(building.model.plane_count, 4) << building.id;
        EXPECT_EQ(building.polygon_semantic.size(), building.model.polygons.size());
    }
    const synth::SyntheticBuilding b =
        densify_buildings(*model, {.edge_length_m = 1.0, .noise_ratio = 0.2, .seed = 3});
    ASSERT_GT(b.clean.n_faces(), 500U);
    ASSERT_EQ(b.face_plane.size(), b.clean.n_faces());
    std::size_t on_plane = 0;
    double worst = 0.0;
    for (auto f : b.clean.faces())
    {
        EXPECT_GT(b.clean.calc_face_area(f), 0.0);
        const int plane = b.face_plane[static_cast<std::size_t>(f.idx())];
        ASSERT_GE(plane, 0);  // every CityJSON surface is on a truth plane
        ++on_plane;
        for (auto v : b.clean.fv_range(f))
        {
            const Vec3d p = b.clean.point(v);
            ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
            worst = std::max(
                worst,
                std::abs(b.planes[static_cast<std::size_t>(plane)].plane.signed_distance(p)));
        }
    }
    EXPECT_EQ(on_plane, b.clean.n_faces());
    // Where more than three planes meet at a corner (real data is not exact), the corner is a
    // least-squares compromise: the residual stays at the data's millimetre rounding.
    EXPECT_LT(worst, 5e-3) << file.name;
    EXPECT_LE(worst, residual + 1e-9) << file.name;
    RecordProperty("max_plane_distance_m", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(
    Files, RealCityJson,
    ::testing::Values(RealFile{"bag3d", "3dbag/multi_lod.json", 0, "2.0", 10},
                      RealFile{"delft", "delft_3dfier/delft.json", 25, "2.0", 25},
                      RealFile{"zurich", "zurich/zurich_subset_lod2.json", 15, "1.1", 15}),
    [](const auto& test_case) { return test_case.param.name; });

TEST(CityJson, TakesTheFinestLodAndHonoursTheTransform)
{
    const auto path = kModels / "3dbag/multi_lod.json";
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << "shared data not present";
    }
    auto model = read_cityjson(path);
    ASSERT_TRUE(model.ok()) << model.status.detail;
    ASSERT_EQ(model->buildings.size(), 10U);
    bool slanted = false;
    Vec3d low(1e300, 1e300, 1e300);
    Vec3d high = -low;
    for (const auto& building : model->buildings)
    {
        EXPECT_EQ(building.lod, "2.2") << building.id;
        for (const Plane& plane : building.model.planes)
        {
            slanted =
                slanted || (std::abs(plane.normal[2]) > 0.2 && std::abs(plane.normal[2]) < 0.98);
        }
        for (const auto& polygon : building.model.polygons)
        {
            for (const Vec3d& p : polygon.loop)
            {
                low.minimize(p + model->origin);
                high.maximize(p + model->origin);
            }
        }
    }
    EXPECT_TRUE(slanted) << "LoD2.2 roofs are slanted, LoD1.x ones are not";
    // The bbox of the data (SOURCES.md), in RD New + NAP after the transform.
    EXPECT_NEAR(low[0], 153301.4, 0.1);
    EXPECT_NEAR(low[1], 414163.5, 0.1);
    EXPECT_NEAR(high[0], 153776.3, 0.1);
    EXPECT_NEAR(high[1], 414688.4, 0.1);
    EXPECT_NEAR(high[2], 14.0, 0.1);
}

TEST(CityJson, SelectsBuildingsByIdAndReportsBadInput)
{
    const auto path = kModels / "3dbag/multi_lod.json";
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << "shared data not present";
    }
    auto one = read_cityjson(path, {.building_ids = {"2128302"}});
    ASSERT_TRUE(one.ok()) << one.status.detail;
    ASSERT_EQ(one->buildings.size(), 1U);
    EXPECT_EQ(one->buildings[0].id, "2128302");
    auto capped = read_cityjson(path, {.building_ids = {}, .max_buildings = 3});
    ASSERT_TRUE(capped.ok());
    EXPECT_EQ(capped->buildings.size(), 3U);

    const auto missing = read_cityjson(path, {.building_ids = {"no-such-id"}});
    EXPECT_EQ(missing.status.code, Errc::bad_params);
    EXPECT_NE(missing.status.detail.find("no-such-id"), std::string::npos);

    testing::TempDir dir;
    EXPECT_EQ(read_cityjson(dir / "absent.json").status.code, Errc::io_error);
    testing::write_text(dir / "garbage.json", "{\"type\": \"CityJSON\", ");
    const auto garbage = read_cityjson(dir / "garbage.json");
    EXPECT_EQ(garbage.status.code, Errc::parse_error);
    EXPECT_NE(garbage.status.detail.find("garbage.json"), std::string::npos);
    testing::write_text(dir / "bad_index.json",
                        R"({"type": "CityJSON", "version": "2.0", "vertices": [[0,0,0]],
                            "transform": {"scale": [1,1,1], "translate": [0,0,0]},
                            "CityObjects": {"b": {"type": "Building", "geometry": [
                              {"type": "MultiSurface", "lod": "2", "boundaries": [[[0, 7, 9]]]}]}}})");
    const auto bad = read_cityjson(dir / "bad_index.json");
    EXPECT_EQ(bad.status.code, Errc::parse_error);
    EXPECT_NE(bad.status.detail.find("out of range"), std::string::npos) << bad.status.detail;
}

// A hand-made CityJSON 1.0 cube with a hole in its top, no transform (version 1.0 allows that).
TEST(CityJson, ReadsVersion1WithoutTransformAndTriangulatesHoles)
{
    testing::TempDir dir;
    testing::write_text(dir / "cube.json", R"({"type": "CityJSON", "version": "1.0",
      "vertices": [[0,0,0],[4,0,0],[4,4,0],[0,4,0],[0,0,4],[4,0,4],[4,4,4],[0,4,4],
                   [1,1,4],[3,1,4],[3,3,4],[1,3,4],[1,1,3],[3,1,3],[3,3,3],[1,3,3]],
      "CityObjects": {"cube": {"type": "Building", "geometry": [{"type": "Solid", "lod": 2,
        "boundaries": [[
          [[0,3,2,1]], [[4,5,6,7],[8,11,10,9]], [[0,1,5,4]], [[1,2,6,5]], [[2,3,7,6]], [[3,0,4,7]],
          [[12,13,14,15]], [[8,9,13,12]], [[9,10,14,13]], [[10,11,15,14]], [[11,8,12,15]]]]}]}}})");
    auto model = read_cityjson(dir / "cube.json");
    ASSERT_TRUE(model.ok()) << model.status.detail;
    ASSERT_EQ(model->buildings.size(), 1U);
    const CityJsonBuilding& cube = model->buildings[0];
    EXPECT_EQ(cube.surfaces_with_holes, 1U);
    EXPECT_EQ(cube.model.plane_count, 11);
    const synth::SyntheticBuilding b =
        densify_buildings(*model, {.edge_length_m = 0.5, .jitter_ratio = 0.0});
    // Closed: the holed top meets the shaft walls edge to edge.
    std::size_t boundary = 0;
    for (auto e : b.clean.edges())
    {
        boundary += b.clean.is_boundary(e) ? 1U : 0U;
    }
    EXPECT_EQ(boundary, 0U);
    const double area = surface_area(b.clean);
    EXPECT_NEAR(area, 6 * 16.0 - 4.0 + 4.0 + 4 * 2.0, 1e-9);
}

}  // namespace
}  // namespace citylod::gen
