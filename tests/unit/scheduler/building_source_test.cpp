// The city writers hold a few buildings' meshes at a time (one on one thread), whatever the city's
// size, and still write the bytes of the whole-city merge: the transform, the extent and the
// tileset origin they must know before the first building are the ones computed from every
// building's meshes.

#include "citylod/scheduler/building_source.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/scheduler/output_3dtiles.h"
#include "citylod/scheduler/output_cityjson.h"

#include "output_test_support.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::SimplifiedBuilding;

// Loads copy a building's meshes (as reading its file would) into a holder that counts how many
// buildings are alive at once (loads may come from several threads); \p failing names a building
// whose load fails. With \p copies > 1 the city is the buildings that many times over, each copy
// under its own id.
class CountingBuildingSource final : public BuildingSource
{
public:
    explicit CountingBuildingSource(const std::vector<SimplifiedBuilding>& buildings,
                                    std::size_t failing = std::numeric_limits<std::size_t>::max(),
                                    std::size_t copies = 1)
        : buildings_(buildings), failing_(failing)
    {
        for (std::size_t copy = 0; copy < copies; ++copy)
        {
            for (const SimplifiedBuilding& building : buildings_)
            {
                ids_.push_back(copy == 0 ? building.id : building.id + "~" + std::to_string(copy));
            }
        }
    }

    [[nodiscard]] std::size_t size() const override { return ids_.size(); }
    [[nodiscard]] const std::string& id(std::size_t index) const override { return ids_[index]; }
    [[nodiscard]] Result<std::shared_ptr<const BuildingOutput>> load(
        std::size_t index) const override
    {
        ++counts_.loads;
        if (index == failing_)
        {
            return Status::error(Errc::io_error, "building " + ids_[index] + ": unreadable");
        }
        auto holder =
            std::make_shared<Holder>(counts_, buildings_[index % buildings_.size()], ids_[index]);
        return std::shared_ptr<const BuildingOutput>(holder, &holder->output);
    }

    [[nodiscard]] std::size_t loads() const { return counts_.loads; }
    [[nodiscard]] std::size_t live() const { return counts_.live; }
    [[nodiscard]] std::size_t peak() const { return counts_.peak; }

private:
    struct Counts
    {
        std::atomic<std::size_t> loads{0};
        std::atomic<std::size_t> live{0};
        std::atomic<std::size_t> peak{0};
    };
    struct Holder
    {
        Holder(Counts& counts_in, const SimplifiedBuilding& source, const std::string& id)
            : counts(counts_in), building(source), output(building.output())
        {
            output.id = id;
            const std::size_t now = ++counts.live;
            std::size_t seen = counts.peak.load();
            while (now > seen && !counts.peak.compare_exchange_weak(seen, now))
            {
            }
        }
        Holder(const Holder&) = delete;
        Holder& operator=(const Holder&) = delete;
        ~Holder() { --counts.live; }

        Counts& counts;
        SimplifiedBuilding building;
        BuildingOutput output;
    };

    const std::vector<SimplifiedBuilding>& buildings_;
    std::size_t failing_;
    std::vector<std::string> ids_;
    mutable Counts counts_;
};

class StreamedCityWriters : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        buildings_ = new std::vector<SimplifiedBuilding>();
        buildings_->push_back(
            testing::make_simplified("b/1", synth::Shape::gable, 21, {12.0, 7.0, 1.5}));
        buildings_->push_back(
            testing::make_simplified("b 2", synth::Shape::hip, 22, {-35.0, 18.0, 0.5}));
        buildings_->push_back(
            testing::make_simplified("b3", synth::Shape::l_shape, 23, {48.0, -26.0, 2.25}));
    }
    static void TearDownTestSuite()
    {
        delete buildings_;
        buildings_ = nullptr;
    }
    static std::vector<BuildingOutput> outputs() { return testing::outputs_of(*buildings_); }
    // The lowest and highest CRS coordinate of any LOD's vertex, from the meshes themselves.
    static std::array<double, 6> crs_box(const tiler::GeoReference& georef)
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();
        std::array<double, 6> box{kInf, kInf, kInf, -kInf, -kInf, -kInf};
        for (const SimplifiedBuilding& building : *buildings_)
        {
            for (const Mesh& mesh : building.meshes)
            {
                const Vec3d origin = mesh_origin(mesh);
                for (const auto v : mesh.vertices())
                {
                    for (std::size_t a = 0; a < 3; ++a)
                    {
                        const int axis = static_cast<int>(a);
                        const double c = georef.origin[a] + origin[axis] + mesh.point(v)[axis];
                        box[a] = std::min(box[a], c);
                        box[a + 3] = std::max(box[a + 3], c);
                    }
                }
            }
        }
        return box;
    }

    static std::vector<SimplifiedBuilding>* buildings_;
};

std::vector<SimplifiedBuilding>* StreamedCityWriters::buildings_ = nullptr;

TEST_F(StreamedCityWriters, CityJsonHoldsOneBuildingAndWritesTheBytesOfTheWholeCityMerge)
{
    const auto dir = testing::temp_dir("streamed_cityjson");
    const tiler::GeoReference georef = testing::rd_georef();
    const std::size_t n = buildings_->size();
    CountingBuildingSource source(*buildings_);
    // On one thread; more threads hold two buildings each (OnTwoThreads... below).
    tbb::task_arena one_thread(1);
    Result<CityJsonReport> report = one_thread.execute(
        [&] { return write_cityjson(dir / "streamed.city.json", source, georef); });
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(source.peak(), 1U);
    EXPECT_EQ(source.live(), 0U);
    EXPECT_EQ(source.loads(), 2 * n);  // the bounds, then the features
    EXPECT_EQ(report->buildings, n);

    // The default translate is the lowest vertex of any LOD, floored to the metre; with it, the
    // features merged after the fact (extent from every shared vertex) are the same bytes.
    const std::array<double, 6> box = crs_box(georef);
    CityJsonTransform transform;
    transform.translate = {std::floor(box[0]), std::floor(box[1]), std::floor(box[2])};
    std::vector<std::string> lines;
    for (const SimplifiedBuilding& building : *buildings_)
    {
        Result<std::string> line = encode_cityjson_feature(building.output(), georef, transform);
        ASSERT_TRUE(line.ok()) << line.status.detail;
        lines.push_back(*line);
    }
    const std::string header = encode_cityjson_seq_header(georef, transform);
    ASSERT_TRUE(write_cityjson_from_features(dir / "merged.city.json", header, lines).ok());
    const std::string streamed = testing::read_text(dir / "streamed.city.json");
    EXPECT_EQ(streamed, testing::read_text(dir / "merged.city.json"));

    const json city = json::parse(streamed);
    EXPECT_EQ(city["transform"]["translate"].get<std::vector<double>>(),
              std::vector<double>(transform.translate.begin(), transform.translate.end()));
    EXPECT_EQ(city["CityObjects"].size(), n);
    EXPECT_EQ(city["vertices"].size(), report->vertices);
    // The extent written before the first building bounds every vertex written after it, tightly.
    std::array<double, 6> extent{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (const json& v : city["vertices"])
    {
        for (std::size_t a = 0; a < 3; ++a)
        {
            const double c = transform.translate[a] + transform.scale[a] * v[a].get<double>();
            extent[a] = std::min(extent[a], c);
            extent[a + 3] = std::max(extent[a + 3], c);
        }
    }
    const auto written = city["metadata"]["geographicalExtent"].get<std::array<double, 6>>();
    EXPECT_EQ(written, extent);

    // The seq writer takes the kept bounds: one more load per building, still one at a time.
    report = one_thread.execute(
        [&] { return write_cityjson_seq(dir / "streamed.city.jsonl", source, georef); });
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(source.peak(), 1U);
    EXPECT_EQ(source.loads(), 3 * n);
    std::string expected_seq = header + "\n";
    for (const std::string& line : lines)
    {
        expected_seq += line + "\n";
    }
    EXPECT_EQ(testing::read_text(dir / "streamed.city.jsonl"), expected_seq);
    testing::cleanup(dir);
}

TEST_F(StreamedCityWriters, TilesHoldOneBuildingAndMatchTheBuildingsInMemory)
{
    const auto dir = testing::temp_dir("streamed_tiles");
    const tiler::GeoReference georef = testing::rd_georef();
    const std::size_t n = buildings_->size();
    CountingBuildingSource source(*buildings_);
    Result<Tiles3dReport> streamed = write_3dtiles(dir / "streamed", source, georef);
    ASSERT_TRUE(streamed.ok()) << streamed.status.detail;
    EXPECT_EQ(source.peak(), 1U);
    EXPECT_EQ(source.live(), 0U);
    EXPECT_EQ(source.loads(), 2 * n);

    // The default origin is the centre of every LOD's box at its lowest point, to the metre.
    const std::array<double, 6> box = crs_box(georef);
    const std::array<double, 3> origin{std::round(0.5 * (box[0] + box[3])),
                                       std::round(0.5 * (box[1] + box[4])), std::round(box[2])};
    EXPECT_EQ(streamed->origin_crs, origin);

    const std::vector<BuildingOutput> buildings = outputs();
    Result<Tiles3dReport> held = write_3dtiles(dir / "held", buildings, georef);
    ASSERT_TRUE(held.ok()) << held.status.detail;
    ASSERT_EQ(streamed->files, held->files);
    for (const std::string& file : held->files)
    {
        EXPECT_EQ(testing::read_text(dir / "streamed" / file),
                  testing::read_text(dir / "held" / file))
            << file;
    }
    testing::cleanup(dir);
}

// The CityJSON writers load and encode buildings in parallel but write them in order: on two
// threads at most two buildings per thread are alive, and the files are those of one thread.
TEST_F(StreamedCityWriters, OnTwoThreadsTheCityFilesHoldAFewBuildingsAndKeepTheirBytes)
{
    const auto dir = testing::temp_dir("streamed_two_threads");
    const tiler::GeoReference georef = testing::rd_georef();
    constexpr std::size_t kCopies = 4;
    const std::size_t n = kCopies * buildings_->size();
    tbb::task_arena one_thread(1);
    tbb::task_arena two_threads(2);
    for (const bool seq : {false, true})
    {
        const auto write = [&](tbb::task_arena& arena, const CountingBuildingSource& source,
                               const std::filesystem::path& path)
        {
            return arena.execute(
                [&] {
                    return seq ? write_cityjson_seq(path, source, georef)
                               : write_cityjson(path, source, georef);
                });
        };
        const CountingBuildingSource serial(*buildings_, std::numeric_limits<std::size_t>::max(),
                                            kCopies);
        const CountingBuildingSource parallel(*buildings_, std::numeric_limits<std::size_t>::max(),
                                              kCopies);
        const Result<CityJsonReport> one = write(one_thread, serial, dir / "one.json");
        const Result<CityJsonReport> two = write(two_threads, parallel, dir / "two.json");
        ASSERT_TRUE(one.ok()) << one.status.detail;
        ASSERT_TRUE(two.ok()) << two.status.detail;
        EXPECT_EQ(serial.peak(), 1U);
        EXPECT_LE(parallel.peak(), 4U);
        EXPECT_EQ(parallel.live(), 0U);
        EXPECT_EQ(parallel.loads(), serial.loads());
        EXPECT_EQ(two->buildings, n);
        EXPECT_EQ(two->polygons, one->polygons);
        EXPECT_EQ(two->vertices, one->vertices);
        EXPECT_EQ(testing::read_text(dir / "two.json"), testing::read_text(dir / "one.json"))
            << (seq ? "CityJSONSeq" : "CityJSON");
    }
    testing::cleanup(dir);
}

// A building that cannot be read part-way leaves no file and no temporary behind.
TEST_F(StreamedCityWriters, ABuildingThatFailsToLoadLeavesNothing)
{
    const auto dir = testing::temp_dir("streamed_failure");
    const tiler::GeoReference georef = testing::rd_georef();
    CountingBuildingSource source(*buildings_, 2);
    Result<CityJsonReport> city = write_cityjson(dir / "c.city.json", source, georef);
    EXPECT_EQ(city.status.code, Errc::io_error);
    EXPECT_NE(city.status.detail.find("b3"), std::string::npos) << city.status.detail;
    city = write_cityjson_seq(dir / "c.city.jsonl", source, georef);
    EXPECT_EQ(city.status.code, Errc::io_error);
    Result<Tiles3dReport> tiles = write_3dtiles(dir / "tiles", source, georef);
    EXPECT_EQ(tiles.status.code, Errc::io_error);
    EXPECT_EQ(source.live(), 0U);

    // Given the translate (no bounds needed), the failure comes after the first features went to
    // the temporary file: still nothing left.
    CityJsonOptions options;
    options.translate = std::array<double, 3>{84900.0, 445900.0, -5.0};
    city = write_cityjson_seq(dir / "c.city.jsonl", source, georef, options);
    EXPECT_EQ(city.status.code, Errc::io_error);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
    testing::cleanup(dir);
}

}  // namespace
}  // namespace citylod::scheduler
