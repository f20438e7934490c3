// The `components` split over tiled exports: buildings cut by tile borders come out whole (one
// connected piece, no face duplicated or lost), whatever the tiling.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "citylod/tiler/city.h"

#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

using testing::TriList;

// Buildings on 1, 2, 3 and 4 tiles of a 20 m grid (no ground: every building is a component).
TriList straddling_city()
{
    TriList city;
    testing::add_gable_building(city, 3, 23, 9, 29, 5, 2, 0.5);    // inside tile (0, 1)
    testing::add_gable_building(city, 14, 3, 26, 11, 6, 3, 0.5);   // x = 20: 2 tiles
    testing::add_gable_building(city, 35, 3, 67, 11, 7, 2, 0.5);   // x = 40, 60: 3 tiles
    testing::add_gable_building(city, 13, 33, 27, 47, 8, 3, 0.5);  // (20, 40): 4 tiles
    return city;
}

struct Opened
{
    std::shared_ptr<const City> city;
    std::vector<BuildingMesh> meshes;
};

Opened open_and_load(const CityInputSpec& spec)
{
    Opened out;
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
        if (mesh)
        {
            out.meshes.push_back(std::move(*mesh));
        }
    }
    return out;
}

CityInputSpec spec_for(const std::filesystem::path& dir)
{
    CityInputSpec spec;
    spec.input = dir;
    return spec;
}

TEST(CityComponents, BuildingsOnTwoThreeAndFourTilesComeOutWhole)
{
    testing::ScratchDir dir;
    const TriList city = straddling_city();
    const std::vector<std::string> tiles = testing::write_tiles(city, dir.path(), {});
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);
    ASSERT_GE(tiles.size(), 6U);

    const Opened opened = open_and_load(spec_for(dir.path()));
    ASSERT_TRUE(opened.city);
    ASSERT_EQ(opened.city->buildings().size(), 4U);
    std::vector<std::size_t> tile_counts;
    double loaded_area = 0.0;
    for (std::size_t i = 0; i < opened.meshes.size(); ++i)
    {
        const BuildingRef& ref = opened.city->buildings()[i];
        const Mesh& mesh = opened.meshes[i].mesh;
        tile_counts.push_back(ref.source_tiles.size());
        EXPECT_EQ(testing::component_count(mesh), 1) << ref.id << " is not one connected piece";
        EXPECT_EQ(opened.meshes[i].report.duplicate_faces, 0U);
        loaded_area += testing::measure(mesh).area;
        EXPECT_NE(std::find(ref.source_tiles.begin(), ref.source_tiles.end(), ref.owner_tile),
                  ref.source_tiles.end());
        // Seams are welded inside the building: nothing else shares its vertices.
        EXPECT_EQ(std::count(opened.meshes[i].locked_vertices.begin(),
                             opened.meshes[i].locked_vertices.end(), 1),
                  0);
    }
    std::sort(tile_counts.begin(), tile_counts.end());
    EXPECT_EQ(tile_counts, (std::vector<std::size_t>{1, 2, 3, 4}));
    const double truth = testing::soup_area(city);
    EXPECT_NEAR(loaded_area, truth, 1e-9 * truth);

    // Each building matches the same building built from one untiled file.
    testing::ScratchDir single;
    testing::write_obj(city, single.path() / "city.obj");
    testing::write_metadata(single.path(), "EPSG:7415", &testing::kDelftOrigin);
    const Opened whole = open_and_load(spec_for(single.path() / "city.obj"));
    ASSERT_EQ(whole.meshes.size(), opened.meshes.size());
    for (std::size_t i = 0; i < whole.meshes.size(); ++i)
    {
        EXPECT_EQ(whole.city->buildings()[i].id, opened.city->buildings()[i].id);
        const testing::SurfaceMeasure a = testing::measure(whole.meshes[i].mesh);
        const testing::SurfaceMeasure b = testing::measure(opened.meshes[i].mesh);
        EXPECT_NEAR(a.area, b.area, 1e-9 * a.area);
        EXPECT_NEAR((a.centroid - b.centroid).norm(), 0.0, 1e-7);  // CRS coordinates ~1e5
        for (int k = 0; k < 6; ++k)
        {
            EXPECT_NEAR(whole.city->buildings()[i].bbox[static_cast<std::size_t>(k)],
                        opened.city->buildings()[i].bbox[static_cast<std::size_t>(k)], 1e-9);
        }
        // CRS coordinates: the origin of metadata.xml is added.
        EXPECT_GT(mesh_origin(opened.meshes[i].mesh)[0], 84000.0);
    }
}

TEST(CityComponents, MovingTheTileGridChangesNothing)
{
    const TriList city = straddling_city();
    std::vector<Opened> runs;
    std::vector<std::unique_ptr<testing::ScratchDir>> dirs;
    for (const std::array<double, 2> offset :
         {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{7.3, -4.1},
          std::array<double, 2>{-11.75, 13.5}})
    {
        dirs.push_back(std::make_unique<testing::ScratchDir>());
        testing::TilingSpec tiling;
        tiling.grid_offset_m = offset;
        tiling.tile_size_m = 15.0;
        (void)testing::write_tiles(city, dirs.back()->path(), tiling);
        testing::write_metadata(dirs.back()->path(), "EPSG:7415", &testing::kDelftOrigin);
        runs.push_back(open_and_load(spec_for(dirs.back()->path())));
        ASSERT_TRUE(runs.back().city);
    }
    for (std::size_t r = 1; r < runs.size(); ++r)
    {
        ASSERT_EQ(runs[r].meshes.size(), runs[0].meshes.size());
        for (std::size_t i = 0; i < runs[0].meshes.size(); ++i)
        {
            EXPECT_EQ(runs[r].city->buildings()[i].id, runs[0].city->buildings()[i].id);
            const testing::SurfaceMeasure a = testing::measure(runs[0].meshes[i].mesh);
            const testing::SurfaceMeasure b = testing::measure(runs[r].meshes[i].mesh);
            EXPECT_NEAR(a.area, b.area, 1e-9 * a.area) << "building " << i << " run " << r;
            EXPECT_NEAR((a.centroid - b.centroid).norm(), 0.0, 1e-7);  // CRS coordinates ~1e5
            EXPECT_EQ(testing::component_count(runs[r].meshes[i].mesh), 1);
        }
    }
}

TEST(CityComponents, ApproximateSeamsAreWeldedWithinTheDerivedTolerance)
{
    testing::ScratchDir dir;
    const TriList city = straddling_city();
    testing::TilingSpec tiling;
    tiling.border_jitter_m = 2e-4;  // the copies of border vertices differ by up to 0.4 mm
    (void)testing::write_tiles(city, dir.path(), tiling);
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);
    const Opened opened = open_and_load(spec_for(dir.path()));
    ASSERT_TRUE(opened.city);
    EXPECT_NEAR(opened.city->weld_tolerance_m(), kWeldEdgeFraction * 0.5, 0.03);
    ASSERT_EQ(opened.meshes.size(), 4U);
    double area = 0.0;
    for (const BuildingMesh& mesh : opened.meshes)
    {
        EXPECT_EQ(testing::component_count(mesh.mesh), 1);
        area += testing::measure(mesh.mesh).area;
    }
    const double truth = testing::soup_area(city);
    EXPECT_NEAR(area, truth, 1e-5 * truth);

    // Without welding (a tolerance below the jitter) the straddlers fall apart.
    CityInputSpec spec = spec_for(dir.path());
    spec.weld_tolerance_m = 1e-6;
    Result<std::shared_ptr<const City>> unwelded = City::open(spec);
    ASSERT_TRUE(unwelded) << unwelded.status.detail;
    EXPECT_GT((*unwelded)->buildings().size(), 4U);
}

// Ground on the same lattice as the walls (0.5 m) with holes under the buildings, so walls meet it
// edge to edge: the whole city is one surface until the ground is split off. \return its area.
double add_ground_around_buildings(TriList& city)
{
    const std::vector<std::array<double, 4>> holes{
        {3, 23, 9, 29}, {14, 3, 26, 11}, {35, 3, 67, 11}, {13, 33, 27, 47}};
    double ground = 0.0;
    for (int j = 0; j < 112; ++j)
    {
        for (int i = 0; i < 152; ++i)
        {
            const double x = -4 + 0.5 * i;
            const double y = -4 + 0.5 * j;
            const bool under = std::any_of(
                holes.begin(), holes.end(),
                [&](const auto& h) { return x >= h[0] && x < h[2] && y >= h[1] && y < h[3]; });
            if (!under)
            {
                testing::add_grid(city, Vec3d(x, y, 0), Vec3d(0.5, 0, 0), Vec3d(0, 0.5, 0), 1, 1);
                ground += 0.25;
            }
        }
    }
    return ground;
}

TEST(CityComponents, GroundSplitSeparatesBuildingsJoinedByTheTerrain)
{
    testing::ScratchDir dir;
    TriList city = straddling_city();
    const double ground = add_ground_around_buildings(city);
    (void)testing::write_tiles(city, dir.path(), {});
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);

    CityInputSpec spec = spec_for(dir.path());
    Result<std::shared_ptr<const City>> joined = City::open(spec);
    ASSERT_TRUE(joined) << joined.status.detail;
    EXPECT_EQ((*joined)->buildings().size(), 1U);

    spec.split_ground = true;
    const Opened split = open_and_load(spec);
    ASSERT_TRUE(split.city);
    ASSERT_EQ(split.city->buildings().size(), 4U);
    double buildings = 0.0;
    for (const BuildingMesh& mesh : split.meshes)
    {
        EXPECT_EQ(testing::component_count(mesh.mesh), 1);
        buildings += testing::measure(mesh.mesh).area;
        // The wall bottoms meet the ground: those vertices are locked.
        EXPECT_GT(std::count(mesh.locked_vertices.begin(), mesh.locked_vertices.end(), 1), 0);
    }
    double remainder = 0.0;
    for (std::size_t t = 0; t < split.city->tiles().size(); ++t)
    {
        Result<BuildingMesh> rest = split.city->load_remainder(t);
        ASSERT_TRUE(rest) << rest.status.detail;
        remainder += testing::measure(rest->mesh).area;
    }
    const double truth = testing::soup_area(city);
    EXPECT_NEAR(buildings + remainder, truth, 1e-9 * truth);
    EXPECT_NEAR(remainder, ground, 1e-6);
}

// TMPDIR pointed at a missing folder for its life: no scratch file can be made.
class NoScratchFile
{
public:
    explicit NoScratchFile(const std::filesystem::path& missing)
    {
        const char* current = std::getenv("TMPDIR");
        saved_ = current != nullptr ? std::optional<std::string>(current) : std::nullopt;
        ::setenv("TMPDIR", missing.c_str(), 1);
    }
    ~NoScratchFile()
    {
        if (saved_)
        {
            ::setenv("TMPDIR", saved_->c_str(), 1);
        }
        else
        {
            ::unsetenv("TMPDIR");
        }
    }
    NoScratchFile(const NoScratchFile&) = delete;
    NoScratchFile& operator=(const NoScratchFile&) = delete;

private:
    std::optional<std::string> saved_;
};

// The welded borders go through the scratch file (or stay in memory without one) and come back
// with their tiles: the buildings, remainders and locks must not depend on that, on the cache or
// on the threads opening the city.
TEST(CityComponents, ThreadsCacheAndScratchFileDoNotChangeTheCity)
{
    testing::ScratchDir dir;
    TriList city = straddling_city();
    (void)add_ground_around_buildings(city);
    (void)testing::write_tiles(city, dir.path(), {});
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);
    CityInputSpec spec = spec_for(dir.path());
    spec.split_ground = true;
    const auto open_on = [&](int threads, std::size_t cache_bytes)
    {
        spec.tile_cache_bytes = cache_bytes;
        std::optional<Result<std::shared_ptr<const City>>> opened;
        tbb::task_arena(threads).execute([&] { opened.emplace(City::open(spec)); });
        EXPECT_TRUE(*opened) << opened->status.detail;
        return std::move(*opened);
    };
    const auto reference = open_on(1, std::size_t{64} << 20U);
    const auto two_threads_no_cache = open_on(2, 1);
    ASSERT_TRUE(reference && two_threads_no_cache);
    ASSERT_EQ((*reference)->buildings().size(), 4U);
    testing::expect_same_city(**reference, **two_threads_no_cache);
    std::optional<Result<std::shared_ptr<const City>>> in_memory;
    {
        NoScratchFile no_scratch(dir.path() / "no such folder");
        in_memory.emplace(open_on(2, 1));
    }
    ASSERT_TRUE(*in_memory);
    testing::expect_same_city(**reference, ***in_memory);
}

TEST(CityComponents, PerTileJobsListEachBuildingExactlyOnce)
{
    testing::ScratchDir dir;
    const TriList city = straddling_city();
    const std::vector<std::string> tiles = testing::write_tiles(city, dir.path(), {});
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);
    Result<std::shared_ptr<const City>> whole = City::open(spec_for(dir.path()));
    ASSERT_TRUE(whole);
    std::vector<std::string> seen;
    for (const std::string& tile : tiles)
    {
        CityInputSpec spec = spec_for(dir.path());
        spec.only_tiles = {tile};
        Result<std::shared_ptr<const City>> job = City::open(spec);
        ASSERT_TRUE(job) << job.status.detail;
        for (const BuildingRef& ref : (*job)->buildings())
        {
            EXPECT_EQ(ref.owner_tile, tile);
            seen.push_back(ref.id);
        }
    }
    std::sort(seen.begin(), seen.end());
    std::vector<std::string> all;
    for (const BuildingRef& ref : (*whole)->buildings())
    {
        all.push_back(ref.id);
    }
    EXPECT_EQ(seen, all);

    CityInputSpec bad = spec_for(dir.path());
    bad.only_tiles = {"Tile_+999_+999"};
    Result<std::shared_ptr<const City>> refused = City::open(bad);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.status.detail.find("Tile_+999_+999"), std::string::npos);
}

// Clutter is decided on the whole welded component, against min_component_area_m2: under it a
// component is no building (dropped, or kept in the tile remainders with keep_small_components),
// at or above it a building of its own, also when each of its tile pieces alone is under it.
TEST(CityComponents, ComponentsUnderTheAreaThresholdAreClutter)
{
    TriList house;
    testing::add_gable_building(house, 3, 3, 9, 9, 5, 2, 0.5);
    TriList small;  // 1 x 1 x 1 m inside tile (0, 0)
    testing::add_prism_building(small, testing::rectangle(12, 12, 13, 13), 0.0, 1.0, 0.5);
    TriList split;  // 2 x 1 x 1 m across x = 20: two halves of half its area
    testing::add_prism_building(split, testing::rectangle(19, 14, 21, 15), 0.0, 1.0, 0.5);
    TriList shed;  // 2 x 2 x 2 m inside tile (1, 0)
    testing::add_prism_building(shed, testing::rectangle(30, 4, 32, 6), 0.0, 2.0, 0.5);
    TriList city;
    for (const TriList* part : {&house, &small, &split, &shed})
    {
        city.insert(city.end(), part->begin(), part->end());
    }
    testing::ScratchDir dir;
    ASSERT_GE(testing::write_tiles(city, dir.path(), {}).size(), 2U);
    testing::write_metadata(dir.path(), "EPSG:7415", &testing::kDelftOrigin);
    const double house_area = testing::soup_area(house);
    const double small_area = testing::soup_area(small);
    const double split_area = testing::soup_area(split);
    const double shed_area = testing::soup_area(shed);
    ASSERT_LT(small_area, split_area);
    ASSERT_LT(split_area, shed_area);
    ASSERT_LT(shed_area, house_area);

    struct Case
    {
        double threshold;
        std::vector<double> buildings;  // areas, ascending
        double clutter;
        std::size_t clutter_count;
    };
    const double between_small_and_split = 0.5 * (small_area + split_area);
    ASSERT_LT(0.5 * split_area, between_small_and_split);  // each half alone would be clutter
    const std::vector<Case> cases{
        {between_small_and_split, {split_area, shed_area, house_area}, small_area, 1},
        {0.5 * (split_area + shed_area), {shed_area, house_area}, small_area + split_area, 2},
    };
    for (const Case& c : cases)
    {
        for (const bool keep : {false, true})
        {
            CityInputSpec spec = spec_for(dir.path());
            spec.min_component_area_m2 = c.threshold;
            spec.keep_small_components = keep;
            const Opened opened = open_and_load(spec);
            ASSERT_TRUE(opened.city);
            std::vector<double> areas;
            for (const BuildingMesh& mesh : opened.meshes)
            {
                areas.push_back(testing::measure(mesh.mesh).area);
            }
            std::sort(areas.begin(), areas.end());
            ASSERT_EQ(areas.size(), c.buildings.size()) << "threshold " << c.threshold;
            for (std::size_t i = 0; i < areas.size(); ++i)
            {
                EXPECT_NEAR(areas[i], c.buildings[i], 1e-9 * c.buildings[i]);
            }
            double remainder_area = 0.0;
            for (std::size_t t = 0; t < opened.city->tiles().size(); ++t)
            {
                Result<BuildingMesh> remainder = opened.city->load_remainder(t);
                ASSERT_TRUE(remainder) << remainder.status.detail;
                remainder_area += testing::measure(remainder->mesh).area;
            }
            // No ground in this city: the remainders hold the clutter or nothing.
            EXPECT_NEAR(remainder_area, keep ? c.clutter : 0.0, 1e-9 * c.clutter)
                << "threshold " << c.threshold << " keep " << keep;
            const std::string count = std::to_string(c.clutter_count) + " components smaller than";
            EXPECT_TRUE(std::any_of(opened.city->warnings().begin(), opened.city->warnings().end(),
                                    [&](const std::string& w)
                                    { return w.find(count) != std::string::npos; }))
                << count;
        }
    }
}

}  // namespace
}  // namespace citylod::tiler
