// The tiler on the synthetic city exports of citylod::gen (ContextCapture layout, metadata.xml,
// footprints in GeoJSON and GeoPackage, buildings on 2, 3 and 4 tiles, truth per building).

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "citylod/gen/tiled_city.h"
#include "citylod/tiler/city.h"

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;

gen::TiledCitySpec small_city()
{
    gen::TiledCitySpec spec;
    spec.tiles_x = 3;
    spec.tiles_y = 2;
    spec.tile_size_m = 40.0;
    spec.edge_length_m = 1.0;
    spec.lot_size_m = 20.0;
    return spec;
}

struct GeneratedExport
{
    testing::ScratchDir dir;
    gen::TiledCityTruth truth;
    explicit GeneratedExport(const gen::TiledCitySpec& spec)
    {
        Result<gen::TiledCityTruth> written = gen::write_tiled_city(spec, dir.path());
        EXPECT_TRUE(written) << written.status.detail;
        if (written)
        {
            truth = std::move(*written);
        }
    }
    [[nodiscard]] const gen::CityBuildingTruth& building(const std::string& id) const
    {
        for (const auto& b : truth.buildings)
        {
            if (b.id == id)
            {
                return b;
            }
        }
        throw std::runtime_error("no truth for " + id);
    }
};

TEST(GenCity, FootprintSplitGivesEveryBuildingItsTilesAndFaces)
{
    const GeneratedExport city(small_city());
    ASSERT_FALSE(city.truth.buildings.empty());
    CityInputSpec spec;
    spec.input = city.dir.path();
    spec.split = SplitStrategy::footprints;
    spec.footprints = city.dir.path() / city.truth.footprints_gpkg;
    spec.footprint_id_field = "id";
    Result<std::shared_ptr<const City>> opened = City::open(spec);
    ASSERT_TRUE(opened) << opened.status.detail;
    const City& c = **opened;
    EXPECT_EQ(c.georeference().epsg, 7415);
    ASSERT_EQ(c.buildings().size(), city.truth.buildings.size());
    std::map<std::size_t, int> by_tile_count;
    double total = 0.0;
    for (std::size_t i = 0; i < c.buildings().size(); ++i)
    {
        const BuildingRef& ref = c.buildings()[i];
        const gen::CityBuildingTruth& truth = city.building(ref.id);
        EXPECT_EQ(ref.source_tiles, truth.tiles) << ref.id;
        ++by_tile_count[ref.source_tiles.size()];
        Result<BuildingMesh> mesh = c.load_building(i);
        ASSERT_TRUE(mesh) << mesh.status.detail;
        const double area = testing::measure(mesh->mesh).area;
        total += area;
        // The border jitter of the export moves seam vertices by up to 1e-5 m.
        EXPECT_NEAR(area, truth.export_area_m2, 1e-6 * truth.export_area_m2) << ref.id;
        EXPECT_EQ(testing::component_count(mesh->mesh), 1) << ref.id;
    }
    EXPECT_GT(by_tile_count[2], 0);
    EXPECT_GT(by_tile_count[3], 0);
    EXPECT_GT(by_tile_count[4], 0);
    for (std::size_t t = 0; t < c.tiles().size(); ++t)
    {
        Result<BuildingMesh> rest = c.load_remainder(t);
        ASSERT_TRUE(rest) << rest.status.detail;
        total += testing::measure(rest->mesh).area;
    }
    EXPECT_NEAR(total, city.truth.total_area_m2, 1e-7 * city.truth.total_area_m2);
}

TEST(GenCity, ComponentsWithGroundSplitFindTheSameBuildingsOnAMovedGrid)
{
    gen::TiledCitySpec moved_spec = small_city();
    moved_spec.grid_offset_m = {13.0, -7.0};
    const GeneratedExport city(small_city());
    const GeneratedExport moved(moved_spec);
    std::vector<std::vector<double>> areas;
    for (const GeneratedExport* e : {&city, &moved})
    {
        CityInputSpec spec;
        spec.input = e->dir.path();
        spec.split_ground = true;
        Result<std::shared_ptr<const City>> opened = City::open(spec);
        ASSERT_TRUE(opened) << opened.status.detail;
        const City& c = **opened;
        EXPECT_EQ(c.buildings().size(), e->truth.buildings.size());
        areas.emplace_back();
        for (std::size_t i = 0; i < c.buildings().size(); ++i)
        {
            Result<BuildingMesh> mesh = c.load_building(i);
            ASSERT_TRUE(mesh) << mesh.status.detail;
            EXPECT_EQ(testing::component_count(mesh->mesh), 1) << c.buildings()[i].id;
            areas.back().push_back(testing::measure(mesh->mesh).area);
        }
    }
    ASSERT_EQ(areas[0].size(), areas[1].size());
    for (std::size_t i = 0; i < areas[0].size(); ++i)
    {
        EXPECT_NEAR(areas[0][i], areas[1][i], 1e-6 * areas[0][i]) << "building " << i;
    }
}

}  // namespace
}  // namespace citylod::tiler
