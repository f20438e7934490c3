// `citylod run --city-mesh` on the bundled sample city (2 x 2 tiles of 50 m): the reassembled
// tiles meet without cracks and keep their border where the input had it, the whole-run mesh is
// exactly their union in one frame, and its bytes do not depend on the thread count nor on a
// crash and resume. Without the option there is neither the file nor the manifest key.

#include <array>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "cli_cities.h"
#include "cli_runner.h"
#include "json_schema.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::quoted;
using testing::read_json;
using testing::read_text;
using testing::run_command;
using testing::TempDir;

using testing::kSampleCity;
using testing::kSourceDir;

using Point = std::array<double, 3>;

// An OBJ as citylod writes it (v and f lines), without any clean-up, so indices and counts are
// those of the file.
struct ObjFile
{
    std::vector<Point> points;
    std::vector<std::array<std::size_t, 3>> faces;
};

ObjFile read_obj(const std::filesystem::path& path)
{
    ObjFile obj;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
    {
        std::istringstream fields(line);
        std::string kind;
        fields >> kind;
        if (kind == "v")
        {
            Point p{};
            fields >> p[0] >> p[1] >> p[2];
            obj.points.push_back(p);
        }
        else if (kind == "f")
        {
            std::array<std::size_t, 3> f{};
            fields >> f[0] >> f[1] >> f[2];
            obj.faces.push_back({f[0] - 1, f[1] - 1, f[2] - 1});
        }
    }
    return obj;
}

double area(const ObjFile& obj)
{
    double total = 0.0;
    for (const auto& f : obj.faces)
    {
        const Point& a = obj.points[f[0]];
        const Point& b = obj.points[f[1]];
        const Point& c = obj.points[f[2]];
        const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const Point v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const Point n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                      u[0] * v[1] - u[1] * v[0]};
        total += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return total;
}

Point shifted(const Point& p, const json& origin)
{
    return {p[0] + origin[0].get<double>(), p[1] + origin[1].get<double>(),
            p[2] + origin[2].get<double>()};
}

// A CRS position to the micrometre: a tile's point and the same point of the whole-run mesh are
// one value written in two frames, so their sums with the frames' origins may differ in the last
// bits of a double.
using Micrometres = std::array<long long, 3>;

Micrometres micrometres(const Point& p)
{
    return {std::llround(p[0] * 1e6), std::llround(p[1] * 1e6), std::llround(p[2] * 1e6)};
}

std::string run_flags(const std::filesystem::path& out, int threads)
{
    return testing::sample_city_run_flags(out, threads, "obj,ply");
}

// The files of the whole-run mesh (relative path -> bytes).
std::map<std::string, std::string> city_files(const std::filesystem::path& out)
{
    std::map<std::string, std::string> files;
    if (!std::filesystem::exists(out / "city"))
    {
        return files;
    }
    for (const auto& item : std::filesystem::directory_iterator(out / "city"))
    {
        files[item.path().filename().string()] = read_text(item.path());
    }
    return files;
}

class SampleCityMesh : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        scratch_ = new TempDir;
        if (!std::filesystem::exists(kSampleCity / "footprints.gpkg"))
        {
            return;
        }
        const auto one = run_command(run_flags(*scratch_ / "one", 1) + " --city-mesh", *scratch_);
        const auto two = run_command(run_flags(*scratch_ / "two", 2) + " --city-mesh", *scratch_);
        const auto off = run_command(run_flags(*scratch_ / "off", 2), *scratch_);
        const auto split = run_command("split --input " + quoted(kSampleCity) + " --footprints " +
                                           quoted(kSampleCity / "footprints.gpkg") + " --out " +
                                           quoted(*scratch_ / "split"),
                                       *scratch_);
        exits_ = {one.exit_code, two.exit_code, off.exit_code, split.exit_code};
        errors_ = one.err + two.err + off.err + split.err;
    }
    static void TearDownTestSuite()
    {
        delete scratch_;
        scratch_ = nullptr;
    }
    void SetUp() override
    {
        ASSERT_TRUE(std::filesystem::exists(kSampleCity / "footprints.gpkg"))
            << "the sample city is part of the repository: " << kSampleCity;
        ASSERT_EQ(exits_, (std::array<int, 4>{0, 0, 0, 0})) << errors_;
        manifest_ = read_json(out() / "manifest.json");
        ASSERT_EQ(manifest_["tiles"].size(), 4U);
        for (const auto& tile : manifest_["tiles"])
        {
            ASSERT_EQ(tile["status"], "ok") << tile.dump();
        }
    }
    static std::filesystem::path out() { return *scratch_ / "one"; }

    static TempDir* scratch_;
    static std::array<int, 4> exits_;
    static std::string errors_;
    json manifest_;
};

TempDir* SampleCityMesh::scratch_ = nullptr;
std::array<int, 4> SampleCityMesh::exits_{-1, -1, -1, -1};
std::string SampleCityMesh::errors_;

// The input tile's x/y extent in the run CRS (tile files are relative to the CRS origin).
std::array<double, 4> input_extent(const std::string& tile, const json& crs_origin)
{
    const ObjFile input = read_obj(kSampleCity / tile / (tile + ".obj"));
    std::array<double, 4> box{1e300, 1e300, -1e300, -1e300};
    for (const Point& p : input.points)
    {
        const Point q = shifted(p, crs_origin);
        box = {std::min(box[0], q[0]), std::min(box[1], q[1]), std::max(box[2], q[0]),
               std::max(box[3], q[1])};
    }
    return box;
}

// Whether \p points holds a point within \p tolerance of \p p in every coordinate.
bool holds_near(const std::set<Point>& points, const Point& p, double tolerance)
{
    for (auto it = points.lower_bound({p[0] - tolerance, -1e300, -1e300});
         it != points.end() && (*it)[0] <= p[0] + tolerance; ++it)
    {
        if (std::abs((*it)[1] - p[1]) <= tolerance && std::abs((*it)[2] - p[2]) <= tolerance)
        {
            return true;
        }
    }
    return false;
}

// The remainder as the tiler hands it to the simplifier (`citylod split`, world coordinates).
std::set<Point> loaded_remainder(const std::filesystem::path& folder, const std::string& tile)
{
    const json split = read_json(folder / "split.json");
    std::set<Point> points;
    for (const auto& entry : split["tiles"])
    {
        if (entry["name"] == tile)
        {
            for (const Point& p : read_obj(folder / entry["remainder"].get<std::string>()).points)
            {
                points.insert(p);
            }
        }
    }
    return points;
}

TEST_F(SampleCityMesh, NeighbouringTilesShareTheirLockedRemainderBorderExactly)
{
    const json& crs_origin = manifest_["crs"]["origin"];
    ASSERT_EQ(crs_origin.size(), 3U);
    struct Tile
    {
        std::string name;
        json origin;
        std::array<double, 4> extent;
        std::set<Point> remainder;  // as loaded
    };
    std::vector<Tile> tiles;
    for (const auto& entry : manifest_["tiles"])
    {
        const std::string name = entry["name"];
        tiles.push_back({name, entry["origin"], input_extent(name, crs_origin),
                         loaded_remainder(*scratch_ / "split", name)});
        ASSERT_FALSE(tiles.back().remainder.empty()) << name;
    }
    const std::size_t lods = manifest_["tiles"][0]["lods"].size();
    ASSERT_GE(lods, 2U);
    std::size_t pairs = 0;
    std::size_t checked = 0;
    for (std::size_t k = 0; k < lods; ++k)
    {
        for (std::size_t a = 0; a < tiles.size(); ++a)
        {
            const json& lod_a = manifest_["tiles"][a]["lods"][k];
            const ObjFile mesh_a = read_obj(out() / lod_a["file"].get<std::string>());
            ASSERT_EQ(mesh_a.faces.size(), lod_a["faces"].get<std::size_t>());
            // The remainder is appended after the buildings: the last vertices and faces.
            const std::size_t first_vertex =
                mesh_a.points.size() - lod_a["remainder_vertices"].get<std::size_t>();
            const std::size_t first_face =
                mesh_a.faces.size() - lod_a["remainder_faces"].get<std::size_t>();
            std::map<std::pair<std::size_t, std::size_t>, int> edge_faces;
            for (std::size_t f = first_face; f < mesh_a.faces.size(); ++f)
            {
                for (std::size_t c = 0; c < 3; ++c)
                {
                    const std::size_t u = mesh_a.faces[f][c];
                    const std::size_t v = mesh_a.faces[f][(c + 1) % 3];
                    ASSERT_GE(std::min(u, v), first_vertex);
                    ++edge_faces[{std::min(u, v), std::max(u, v)}];
                }
            }
            std::set<std::size_t> border;
            for (const auto& [edge, count] : edge_faces)
            {
                if (count == 1)
                {
                    border.insert(edge.first);
                    border.insert(edge.second);
                }
            }
            for (std::size_t b = 0; b < tiles.size(); ++b)
            {
                const auto& ea = tiles[a].extent;
                const auto& eb = tiles[b].extent;
                // Neighbours share a whole side: the border is x = shared (or y = shared).
                int axis = -1;
                double line = 0.0;
                if (ea[1] == eb[1] && ea[3] == eb[3] && (ea[2] == eb[0] || ea[0] == eb[2]))
                {
                    axis = 0;
                    line = ea[2] == eb[0] ? ea[2] : ea[0];
                }
                else if (ea[0] == eb[0] && ea[2] == eb[2] && (ea[3] == eb[1] || ea[1] == eb[3]))
                {
                    axis = 1;
                    line = ea[3] == eb[1] ? ea[3] : ea[1];
                }
                if (axis < 0)
                {
                    continue;
                }
                const json& lod_b = manifest_["tiles"][b]["lods"][k];
                std::set<Point> mesh_b;
                for (const Point& p : read_obj(out() / lod_b["file"].get<std::string>()).points)
                {
                    mesh_b.insert(shifted(p, tiles[b].origin));
                }
                std::size_t on_line = 0;
                for (std::size_t v : border)
                {
                    const Point p = shifted(mesh_a.points[v], tiles[a].origin);
                    if (std::abs(p[axis] - line) > 1e-6)
                    {
                        continue;  // a building seam or an outer side of the city
                    }
                    ++on_line;
                    // Locked: where the tiler handed it over (1 um: the frames' sums round).
                    EXPECT_TRUE(holds_near(tiles[a].remainder, p, 1e-6))
                        << tiles[a].name << " lod" << k << " vertex " << v << " moved";
                    // The sample's noise left a few points at the ends of each shared side a
                    // tenth of a millimetre off their twin in the input itself: no twin to keep.
                    if (!holds_near(tiles[b].remainder, p, 1e-6))
                    {
                        continue;
                    }
                    ++checked;
                    EXPECT_EQ(mesh_b.count(p), 1U) << tiles[a].name << " lod" << k << " vertex "
                                                   << v << " has no twin in " << tiles[b].name;
                }
                EXPECT_GT(on_line, 2U) << tiles[a].name << " / " << tiles[b].name;
                ++pairs;
            }
        }
    }
    // 2 x 2 tiles: 4 neighbouring pairs, each seen from both sides, per LOD.
    EXPECT_EQ(pairs, 8U * lods);
    EXPECT_GT(checked, 50U * lods);
}

TEST_F(SampleCityMesh, WholeRunMeshIsTheUnionOfTheTileMeshesInOneFrame)
{
    ASSERT_TRUE(manifest_.contains("city")) << manifest_.dump();
    const json& city = manifest_["city"];
    // The frame is the first tile's (by name).
    EXPECT_EQ(city["origin"], manifest_["tiles"][0]["origin"]);
    EXPECT_EQ(city["tiles"].size(), 4U);
    const std::size_t lods = manifest_["tiles"][0]["lods"].size();
    ASSERT_EQ(city["lods"].size(), lods);
    for (std::size_t k = 0; k < lods; ++k)
    {
        const json& lod = city["lods"][k];
        EXPECT_EQ(lod["files"], json({"city/lod" + std::to_string(k) + ".obj",
                                      "city/lod" + std::to_string(k) + ".ply"}));
        std::size_t faces = 0;
        std::size_t vertices = 0;
        double tile_area = 0.0;
        std::set<Micrometres> tile_points;
        for (const auto& tile : manifest_["tiles"])
        {
            const ObjFile mesh = read_obj(out() / tile["lods"][k]["file"].get<std::string>());
            faces += mesh.faces.size();
            vertices += mesh.points.size();
            tile_area += area(mesh);
            for (const Point& p : mesh.points)
            {
                tile_points.insert(micrometres(shifted(p, tile["origin"])));
            }
        }
        const ObjFile whole = read_obj(out() / lod["file"].get<std::string>());
        EXPECT_EQ(whole.faces.size(), faces);
        EXPECT_EQ(whole.points.size(), vertices);
        EXPECT_EQ(lod["faces"].get<std::size_t>(), faces);
        EXPECT_NEAR(area(whole), tile_area, 1e-9 * tile_area);
        // Every point is a tile's point, moved exactly into the city frame.
        std::set<Micrometres> whole_points;
        for (const Point& p : whole.points)
        {
            whole_points.insert(micrometres(shifted(p, city["origin"])));
        }
        EXPECT_EQ(whole_points, tile_points);

        // The streamed files open in the mesh reader, with every face.
        for (const auto& file : lod["files"])
        {
            const auto read = read_soup(out() / file.get<std::string>());
            ASSERT_TRUE(read.ok()) << read.status.detail;
            EXPECT_EQ(read->report.input_faces, faces) << file;
        }
    }
    const auto check = testing::validate_with_json_schema(kSourceDir / "docs/manifest.schema.json",
                                                          {out() / "manifest.json"});
    if (check.available)
    {
        EXPECT_TRUE(check.valid) << check.output;
    }
}

TEST_F(SampleCityMesh, WholeRunMeshIsByteIdenticalForOneAndTwoThreadsAndAfterAResume)
{
    const auto one = city_files(out());
    EXPECT_EQ(one.size(), 2 * manifest_["city"]["lods"].size());
    EXPECT_EQ(city_files(*scratch_ / "two"), one);
    EXPECT_EQ(read_json(*scratch_ / "two/manifest.json")["city"], manifest_["city"]);

    // Killed while it writes its buildings' files, then resumed from the journal.
    const auto killed = *scratch_ / "killed";
    const std::string command = "exec env CITYLOD_FAULT_KILL=write:5 " + std::string(CITYLOD_EXE) +
                                " " + run_flags(killed, 1) + " --city-mesh >/dev/null 2>&1";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
    EXPECT_EQ(WTERMSIG(status), SIGKILL);
    ASSERT_FALSE(std::filesystem::exists(killed / "city"));
    const auto resumed = run_command(run_flags(killed, 2) + " --city-mesh", *scratch_);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(city_files(killed), one);
    EXPECT_EQ(read_json(killed / "manifest.json")["city"], manifest_["city"]);
}

TEST_F(SampleCityMesh, WithoutTheOptionThereIsNoWholeRunMesh)
{
    const auto off = *scratch_ / "off";
    EXPECT_FALSE(std::filesystem::exists(off / "city"));
    const json manifest = read_json(off / "manifest.json");
    EXPECT_FALSE(manifest.contains("city"));
    EXPECT_FALSE(manifest["parameters"]["output"]["city_mesh"].get<bool>());
    // The rest is unchanged: the same tiles.
    EXPECT_EQ(manifest["tiles"].size(), manifest_["tiles"].size());
}

TEST(CityMeshCli, NeedsTheTileMeshes)
{
    TempDir dir;
    const auto result =
        run_command(run_flags(dir / "out", 1) + " --city-mesh --set /output/tiles=false", dir);
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.err.find("/output/city_mesh: needs the tile meshes"), std::string::npos)
        << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out/manifest.json"));
}

}  // namespace
}  // namespace citylod
