// CityJSON 2.0 / CityJSONSeq output: the official schemas (offline validator), and what a schema
// cannot check: planar polygons, closed Solid shells, no duplicate vertices, semantics.
#include "citylod/scheduler/output_cityjson.h"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "output_test_support.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::SimplifiedBuilding;

class CityJsonOutput : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        buildings_ = new std::vector<SimplifiedBuilding>();
        buildings_->push_back(
            testing::make_simplified("NL.IMBAG.Pand.1", synth::Shape::gable, 3, {12.0, 7.0, 1.5}));
        buildings_->push_back(testing::make_simplified("NL.IMBAG.Pand.2", synth::Shape::l_shape, 5,
                                                       {60.0, -20.0, 1.5}));
        buildings_->push_back(testing::make_simplified("NL.IMBAG.Pand.3", synth::Shape::dormers, 7,
                                                       {-40.0, 30.0, 2.0}));
    }
    static void TearDownTestSuite()
    {
        delete buildings_;
        buildings_ = nullptr;
    }

    static std::vector<BuildingOutput> outputs() { return testing::outputs_of(*buildings_); }

    static std::vector<SimplifiedBuilding>* buildings_;
};

std::vector<SimplifiedBuilding>* CityJsonOutput::buildings_ = nullptr;

using Point = std::array<double, 3>;

std::vector<Point> decode_vertices(const json& city, const json& vertices)
{
    const auto scale = city["transform"]["scale"].get<Point>();
    const auto translate = city["transform"]["translate"].get<Point>();
    std::vector<Point> points;
    for (const json& v : vertices)
    {
        points.push_back({translate[0] + scale[0] * v[0].get<double>(),
                          translate[1] + scale[1] * v[1].get<double>(),
                          translate[2] + scale[2] * v[2].get<double>()});
    }
    return points;
}

// Largest distance of a surface's vertices to its Newell plane through their centroid.
double planarity_error(const json& surface, const std::vector<Point>& points)
{
    std::array<double, 3> normal{0.0, 0.0, 0.0};
    std::array<double, 3> centre{0.0, 0.0, 0.0};
    std::size_t n = 0;
    for (const json& ring : surface)
    {
        for (std::size_t i = 0; i < ring.size(); ++i)
        {
            const Point& a = points[ring[i].get<std::size_t>()];
            const Point& b = points[ring[(i + 1) % ring.size()].get<std::size_t>()];
            normal[0] += (a[1] - b[1]) * (a[2] + b[2]);
            normal[1] += (a[2] - b[2]) * (a[0] + b[0]);
            normal[2] += (a[0] - b[0]) * (a[1] + b[1]);
            for (int k = 0; k < 3; ++k)
            {
                centre[static_cast<std::size_t>(k)] += a[static_cast<std::size_t>(k)];
            }
            ++n;
        }
    }
    const double length =
        std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(length > 0.0))
    {
        return INFINITY;
    }
    double worst = 0.0;
    for (const json& ring : surface)
    {
        for (const json& index : ring)
        {
            const Point& p = points[index.get<std::size_t>()];
            double d = 0.0;
            for (std::size_t k = 0; k < 3; ++k)
            {
                d += normal[k] / length * (p[k] - centre[k] / static_cast<double>(n));
            }
            worst = std::max(worst, std::abs(d));
        }
    }
    return worst;
}

// Every directed edge once and its reverse once: a closed, consistently oriented shell.
bool closed_shell(const json& shell, std::string& why)
{
    std::map<std::pair<std::size_t, std::size_t>, int> edges;
    for (const json& surface : shell)
    {
        for (const json& ring : surface)
        {
            for (std::size_t i = 0; i < ring.size(); ++i)
            {
                ++edges[{ring[i].get<std::size_t>(),
                         ring[(i + 1) % ring.size()].get<std::size_t>()}];
            }
        }
    }
    for (const auto& [edge, count] : edges)
    {
        const auto reverse = edges.find({edge.second, edge.first});
        if (count != 1 || reverse == edges.end() || reverse->second != 1)
        {
            why = "edge " + std::to_string(edge.first) + "-" + std::to_string(edge.second) +
                  " used " + std::to_string(count) + " times, reverse " +
                  std::to_string(reverse == edges.end() ? 0 : reverse->second);
            return false;
        }
    }
    return true;
}

struct GeometryCounts
{
    std::size_t surfaces = 0;
    std::size_t solids = 0;
    std::set<std::string> types;
};

// The checks a JSON schema cannot make, on every geometry of every CityObject of \p city
// (a CityJSON object or a CityJSONFeature, with \p header holding the transform).
GeometryCounts check_geometry(const json& header, const json& city, double tolerance)
{
    GeometryCounts counts;
    const std::vector<Point> points = decode_vertices(header, city["vertices"]);
    std::set<std::array<std::int64_t, 3>> distinct;
    for (const json& v : city["vertices"])
    {
        distinct.insert(v.get<std::array<std::int64_t, 3>>());
    }
    EXPECT_EQ(distinct.size(), city["vertices"].size()) << "duplicate vertices";
    for (const auto& [id, object] : city["CityObjects"].items())
    {
        for (const json& geometry : object["geometry"])
        {
            const bool solid = geometry["type"] == "Solid";
            const json surfaces = solid ? geometry["boundaries"][0] : geometry["boundaries"];
            const json values =
                solid ? geometry["semantics"]["values"][0] : geometry["semantics"]["values"];
            EXPECT_EQ(values.size(), surfaces.size()) << id;
            if (values.size() != surfaces.size())
            {
                continue;
            }
            for (std::size_t s = 0; s < surfaces.size(); ++s)
            {
                const json& surface = surfaces[s];
                for (const json& ring : surface)
                {
                    EXPECT_GE(ring.size(), 3u) << id;
                    std::set<std::size_t> corners;
                    for (const json& index : ring)
                    {
                        if (index.get<std::size_t>() >= points.size())
                        {
                            ADD_FAILURE() << id << ": vertex index out of range";
                            return counts;
                        }
                        corners.insert(index.get<std::size_t>());
                    }
                    EXPECT_EQ(corners.size(), ring.size()) << id << ": a ring repeats a vertex";
                }
                EXPECT_LE(planarity_error(surface, points), tolerance)
                    << id << " surface " << s << " is not planar";
                const json& semantic =
                    geometry["semantics"]["surfaces"][values[s].get<std::size_t>()];
                counts.types.insert(semantic["type"].get<std::string>());
            }
            counts.surfaces += surfaces.size();
            if (solid)
            {
                ++counts.solids;
                std::string why;
                EXPECT_TRUE(closed_shell(geometry["boundaries"][0], why)) << id << ": " << why;
            }
        }
    }
    return counts;
}

// Validation tolerance: the writer's planarity tolerance plus the quantisation (half a
// millimetre on each axis).
constexpr double kPlanarity = 0.01 + 0.0009;

TEST_F(CityJsonOutput, FileIsSchemaValidPlanarClosedAndWithoutDuplicateVertices)
{
    const auto dir = testing::temp_dir("cityjson");
    const auto path = dir / "city.city.json";
    const std::vector<BuildingOutput> buildings = outputs();
    Result<CityJsonReport> report = write_cityjson(path, buildings, testing::rd_georef());
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->buildings, 3u);
    EXPECT_EQ(report->geometries, 3u);
    EXPECT_GT(report->merged_polygons, 0u);

    const json city = json::parse(testing::read_text(path));
    EXPECT_EQ(city["type"], "CityJSON");
    EXPECT_EQ(city["version"], "2.0");
    EXPECT_EQ(city["metadata"]["referenceSystem"], "https://www.opengis.net/def/crs/EPSG/0/7415");
    EXPECT_EQ(city["transform"]["scale"], json::array({0.001, 0.001, 0.001}));
    ASSERT_EQ(city["CityObjects"].size(), 3u);
    const json& first = city["CityObjects"]["NL.IMBAG.Pand.1"];
    EXPECT_EQ(first["type"], "Building");
    EXPECT_EQ(first["attributes"]["bouwjaar"], "1931");
    EXPECT_EQ(first["geometry"][0]["lod"], "2.2");

    const GeometryCounts counts = check_geometry(city, city, kPlanarity);
    EXPECT_EQ(counts.solids, report->solids);
    EXPECT_GT(counts.solids, 0u) << "closed synthetic houses should give Solids";
    EXPECT_TRUE(counts.types.count("RoofSurface"));
    EXPECT_TRUE(counts.types.count("WallSurface"));
    EXPECT_TRUE(counts.types.count("GroundSurface"));
    // Regions were merged: far fewer surfaces than triangles.
    std::size_t triangles = 0;
    for (const auto& building : buildings)
    {
        triangles += building.lods.back().mesh->n_faces();
    }
    EXPECT_LT(counts.surfaces * 2, triangles);

    const std::string python = testing::python_with_jsonschema();
    if (python.empty())
    {
        GTEST_SKIP() << "no python3 with jsonschema (Debian: python3-jsonschema, installed by "
                        "scripts/bootstrap.sh): schema validation not run";
    }
    const auto schemas = testing::schema_dir();
    const testing::CommandResult result =
        testing::shell(python + " " + testing::quoted(schemas / "validate_json.py") + " " +
                       testing::quoted(schemas / "cityjson-2.0" / "cityjson.schema.json") + " " +
                       testing::quoted(path));
    EXPECT_EQ(result.exit_code, 0) << result.out;
    testing::cleanup(dir);
}

TEST_F(CityJsonOutput, SeqLinesAreSchemaValidHeaderAndFeatures)
{
    const auto dir = testing::temp_dir("cityjsonseq");
    const auto path = dir / "city.city.jsonl";
    const std::vector<BuildingOutput> buildings = outputs();
    Result<CityJsonReport> report = write_cityjson_seq(path, buildings, testing::rd_georef());
    ASSERT_TRUE(report.ok()) << report.status.detail;

    std::istringstream lines(testing::read_text(path));
    std::string line;
    std::vector<std::filesystem::path> features;
    std::getline(lines, line);
    const json header = json::parse(line);
    EXPECT_EQ(header["type"], "CityJSON");
    EXPECT_TRUE(header["CityObjects"].empty());
    EXPECT_TRUE(header["vertices"].empty());
    {
        std::ofstream(dir / "header.json") << line;
    }
    std::size_t count = 0;
    while (std::getline(lines, line))
    {
        const json feature = json::parse(line);
        EXPECT_EQ(feature["type"], "CityJSONFeature");
        EXPECT_EQ(feature["id"], buildings[count].id) << "features in building order";
        EXPECT_TRUE(feature["CityObjects"].contains(buildings[count].id));
        check_geometry(header, feature, kPlanarity);
        features.push_back(dir / ("feature" + std::to_string(count) + ".json"));
        std::ofstream(features.back()) << line;
        ++count;
    }
    EXPECT_EQ(count, buildings.size());

    const std::string python = testing::python_with_jsonschema();
    if (python.empty())
    {
        GTEST_SKIP() << "no python3 with jsonschema: schema validation not run";
    }
    const auto schemas = testing::schema_dir();
    const std::string validate = python + " " + testing::quoted(schemas / "validate_json.py") + " ";
    testing::CommandResult result = testing::shell(
        validate + testing::quoted(schemas / "cityjson-2.0" / "cityjson.schema.json") + " " +
        testing::quoted(dir / "header.json"));
    EXPECT_EQ(result.exit_code, 0) << result.out;
    std::string files;
    for (const auto& feature : features)
    {
        files += " " + testing::quoted(feature);
    }
    result = testing::shell(
        validate + testing::quoted(schemas / "cityjson-2.0" / "cityjsonfeature.schema.json") +
        files);
    EXPECT_EQ(result.exit_code, 0) << result.out;
    testing::cleanup(dir);
}

TEST_F(CityJsonOutput, VerticesDecodeToTheCrsPositionsOfTheMesh)
{
    const auto dir = testing::temp_dir("cityjson_coords");
    const auto path = dir / "one.city.json";
    const std::vector<BuildingOutput> buildings = outputs();
    const tiler::GeoReference georef = testing::rd_georef();
    ASSERT_TRUE(write_cityjson(path, std::span(buildings).first(1), georef).ok());
    const json city = json::parse(testing::read_text(path));
    const std::vector<Point> decoded = decode_vertices(city, city["vertices"]);
    const Mesh& mesh = *buildings[0].lods.back().mesh;
    const Vec3d origin = mesh_origin(mesh);
    ASSERT_EQ(decoded.size(), mesh.n_vertices());
    // Each mesh vertex is one decoded vertex within the quantisation step.
    for (const auto v : mesh.vertices())
    {
        const Vec3d p = mesh.point(v) + origin;
        double best = INFINITY;
        for (const Point& q : decoded)
        {
            best = std::min(
                best, std::hypot(q[0] - (georef.origin[0] + p[0]), q[1] - (georef.origin[1] + p[1]),
                                 q[2] - (georef.origin[2] + p[2])));
        }
        EXPECT_LE(best, 0.0009) << "vertex " << v.idx();
    }
    testing::cleanup(dir);
}

// A clean box whose regions are its six truth planes: six quads, classified by orientation.
TEST(CityJsonSemantics, BoxGivesOneRoofFourWallsOneGroundAsSolid)
{
    synth::BuildingSpec spec;
    spec.shape = synth::Shape::flat;
    spec.edge_length_m = 2.0;
    synth::SyntheticBuilding box = synth::make_building(spec);
    std::vector<std::int32_t> regions(box.face_plane.begin(), box.face_plane.end());
    BuildingOutput building;
    building.id = "box";
    building.lods.push_back(LodOutput{&box.clean, regions, {}, {}});

    const auto dir = testing::temp_dir("cityjson_box");
    const auto path = dir / "box.city.json";
    tiler::GeoReference georef = testing::rd_georef();
    Result<CityJsonReport> report = write_cityjson(path, std::span(&building, 1), georef);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->solids, 1u);
    EXPECT_EQ(report->polygons, box.planes.size());
    EXPECT_EQ(report->regions_split, 0u);

    const json city = json::parse(testing::read_text(path));
    const json& geometry = city["CityObjects"]["box"]["geometry"][0];
    ASSERT_EQ(geometry["type"], "Solid");
    std::map<std::string, int> types;
    for (const json& value : geometry["semantics"]["values"][0])
    {
        ++types[geometry["semantics"]["surfaces"][value.get<std::size_t>()]["type"]];
    }
    EXPECT_EQ(types["RoofSurface"], 1);
    EXPECT_EQ(types["WallSurface"], 4);
    EXPECT_EQ(types["GroundSurface"], 1);
    check_geometry(city, city, kPlanarity);

    // The same box standing on ground 1 m lower: its bottom is now the underside of an overhang.
    building.ground_z = georef.origin[2] + bounding_box(box.clean).min[2] - 1.0;
    ASSERT_TRUE(write_cityjson(path, std::span(&building, 1), georef).ok());
    const json raised = json::parse(testing::read_text(path));
    std::set<std::string> raised_types;
    for (const json& surface : raised["CityObjects"]["box"]["geometry"][0]["semantics"]["surfaces"])
    {
        raised_types.insert(surface["type"].get<std::string>());
    }
    EXPECT_TRUE(raised_types.count("OuterCeilingSurface"));
    EXPECT_FALSE(raised_types.count("GroundSurface"));

    // Without regions every triangle is its own surface, still one closed Solid.
    building.ground_z = NAN;
    building.lods[0].face_region = {};
    report = write_cityjson(path, std::span(&building, 1), georef);
    ASSERT_TRUE(report.ok());
    EXPECT_EQ(report->polygons, box.clean.n_faces());
    EXPECT_EQ(report->merged_polygons, 0u);
    check_geometry(city, json::parse(testing::read_text(path)), kPlanarity);
    testing::cleanup(dir);
}

// A "region" spanning the whole bent house cannot be one planar polygon: written as triangles.
TEST_F(CityJsonOutput, NonPlanarRegionIsWrittenAsItsTriangles)
{
    SimplifiedBuilding& house = (*buildings_)[0];
    std::vector<std::int32_t> one_region(house.meshes.back().n_faces(), 0);
    BuildingOutput building = house.output();
    building.lods.back().face_region = one_region;
    const auto dir = testing::temp_dir("cityjson_bent");
    Result<CityJsonReport> report =
        write_cityjson(dir / "bent.city.json", std::span(&building, 1), testing::rd_georef());
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->regions_split, 1u);
    EXPECT_EQ(report->merged_polygons, 0u);
    EXPECT_EQ(report->polygons, house.meshes.back().n_faces());
    const json city = json::parse(testing::read_text(dir / "bent.city.json"));
    check_geometry(city, city, kPlanarity);
    testing::cleanup(dir);
}

TEST_F(CityJsonOutput, StreamedFeaturesMergeToTheSameBytes)
{
    const auto dir = testing::temp_dir("cityjson_stream");
    const std::vector<BuildingOutput> buildings = outputs();
    const tiler::GeoReference georef = testing::rd_georef();
    CityJsonOptions options;
    options.translate = std::array<double, 3>{84900.0, 445900.0, -5.0};
    ASSERT_TRUE(write_cityjson(dir / "batch.city.json", buildings, georef, options).ok());
    ASSERT_TRUE(write_cityjson(dir / "again.city.json", buildings, georef, options).ok());

    CityJsonTransform transform;
    transform.translate = *options.translate;
    std::vector<std::string> lines;
    CityJsonReport report;
    for (const BuildingOutput& building : buildings)
    {
        Result<std::string> line =
            encode_cityjson_feature(building, georef, transform, options, &report);
        ASSERT_TRUE(line.ok()) << line.status.detail;
        EXPECT_EQ(line->find('\n'), std::string::npos);
        lines.push_back(*line);
    }
    EXPECT_EQ(report.buildings, buildings.size());
    const std::string header = encode_cityjson_seq_header(georef, transform, options);
    ASSERT_TRUE(write_cityjson_from_features(dir / "merged.city.json", header, lines).ok());

    const std::string batch = testing::read_text(dir / "batch.city.json");
    EXPECT_EQ(batch, testing::read_text(dir / "again.city.json"));
    EXPECT_EQ(batch, testing::read_text(dir / "merged.city.json"));
    testing::cleanup(dir);
}

TEST_F(CityJsonOutput, BadInputsFailWithoutWritingAFile)
{
    const auto dir = testing::temp_dir("cityjson_bad");
    const auto path = dir / "bad.city.json";
    std::vector<BuildingOutput> buildings = outputs();
    const tiler::GeoReference georef = testing::rd_georef();

    buildings[1].id = buildings[0].id;
    Result<CityJsonReport> report = write_cityjson(path, buildings, georef);
    EXPECT_EQ(report.status.code, Errc::bad_params);
    EXPECT_NE(report.status.detail.find("repeated"), std::string::npos) << report.status.detail;

    buildings = outputs();
    CityJsonOptions options;
    options.lods = {{-1, "2.5"}};
    report = write_cityjson(path, buildings, georef, options);
    EXPECT_EQ(report.status.code, Errc::bad_params);
    EXPECT_NE(report.status.detail.find("2.5"), std::string::npos);

    options.lods = {{7, "2.2"}};
    report = write_cityjson(path, buildings, georef, options);
    EXPECT_EQ(report.status.code, Errc::bad_params);

    std::vector<std::int32_t> short_regions(3, 0);
    buildings[2].lods.back().face_region = short_regions;
    report = write_cityjson(path, buildings, georef);
    EXPECT_EQ(report.status.code, Errc::bad_params);
    EXPECT_NE(report.status.detail.find("NL.IMBAG.Pand.3"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(path));

    buildings = outputs();
    report = write_cityjson(dir / "no_such_folder" / "x.city.json", buildings, georef);
    EXPECT_EQ(report.status.code, Errc::io_error);

    EXPECT_EQ(write_cityjson_from_features(path, "{\"type\":\"CityJSON\"}", {}).code,
              Errc::parse_error);
    const std::vector<std::string> garbage{"{not json"};
    EXPECT_EQ(write_cityjson_from_features(
                  path, encode_cityjson_seq_header(georef, CityJsonTransform{}, CityJsonOptions{}),
                  garbage)
                  .code,
              Errc::parse_error);
    EXPECT_FALSE(std::filesystem::exists(path));
    testing::cleanup(dir);
}

TEST(CityJsonReferenceSystem, UriOnlyForEpsgCodes)
{
    tiler::GeoReference georef;
    EXPECT_EQ(reference_system_uri(georef), "");
    georef.epsg = 7415;
    EXPECT_EQ(reference_system_uri(georef), "https://www.opengis.net/def/crs/EPSG/0/7415");
    georef.local = true;
    EXPECT_EQ(reference_system_uri(georef), "");
}

}  // namespace
}  // namespace citylod::scheduler
