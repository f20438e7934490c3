// `citylod run --formats obj,ply,glb,cityjson,cityjsonseq,3dtiles` on the bundled sample city:
// every output is checked with a real validator (the CityJSON 2.0 and 3D Tiles 1.1 JSON Schemas,
// the Khronos glTF Validator), holds every building of the manifest once, and comes out
// byte-identical for one and two threads and after a resumed run.

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_cities.h"
#include "cli_runner.h"
#include "npm_package.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::quoted;
using testing::read_text;
using testing::run_command;
using testing::TempDir;

using testing::kSampleCity;
using testing::kSourceDir;

const std::filesystem::path kSchemas = kSourceDir / "tests/data/schemas";

std::string every_format_run_flags(const std::filesystem::path& out, int threads)
{
    return testing::sample_city_run_flags(out, threads, "obj,ply,glb,cityjson,cityjsonseq,3dtiles");
}

// Every file below \p folder that does not hold timings (relative path -> bytes).
std::map<std::string, std::string> outputs_without_timing(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const std::string name = std::filesystem::relative(item.path(), folder).string();
        if (item.is_regular_file() && name != "manifest.json" && name != "report_files/timing.js" &&
            name.rfind("journal", 0) != 0)
        {
            files[name] = read_text(item.path());
        }
    }
    return files;
}

// Summed size of the .glb files below \p folder, and how many there are.
std::pair<std::uintmax_t, std::size_t> glb_bytes(const std::filesystem::path& folder)
{
    std::uintmax_t bytes = 0;
    std::size_t count = 0;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        if (item.path().extension() == ".glb")
        {
            bytes += item.file_size();
            ++count;
        }
    }
    return {bytes, count};
}

class SampleCityOutputs : public ::testing::Test
{
protected:
    static void SetUpTestSuite()
    {
        scratch_ = new TempDir;
        if (!std::filesystem::exists(kSampleCity / "footprints.gpkg"))
        {
            return;
        }
        const auto result = run_command(every_format_run_flags(*scratch_ / "two", 2), *scratch_);
        run_exit_ = result.exit_code;
        run_error_ = result.err;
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
        ASSERT_EQ(run_exit_, 0) << run_error_;
        std::ifstream in(out() / "manifest.json");
        manifest_ = json::parse(in);
        for (const auto& building : manifest_["buildings"])
        {
            if (building["status"] == "ok")
            {
                ok_ids_.insert(building["id"].get<std::string>());
            }
        }
        ASSERT_GT(ok_ids_.size(), 1U);
    }
    static std::filesystem::path out() { return *scratch_ / "two"; }

    static TempDir* scratch_;
    static int run_exit_;
    static std::string run_error_;
    json manifest_;
    std::set<std::string> ok_ids_;
};

TempDir* SampleCityOutputs::scratch_ = nullptr;
int SampleCityOutputs::run_exit_ = -1;
std::string SampleCityOutputs::run_error_;

TEST_F(SampleCityOutputs, ManifestListsTheCityFilesAndTheyExist)
{
    const json& outputs = manifest_["outputs"];
    EXPECT_EQ(outputs["cityjson"], "city.city.json");
    EXPECT_EQ(outputs["cityjsonseq"], "city.city.jsonl");
    EXPECT_EQ(outputs["tileset"], "tiles/tileset.json");
    EXPECT_EQ(outputs["report"], "report.html");
    std::vector<std::string> files{"city.city.json", "city.city.jsonl", "report.html"};
    for (const char* key : {"tiles", "report_files"})
    {
        for (const auto& file : outputs[key])
        {
            files.push_back(file.get<std::string>());
        }
    }
    for (const auto& building : manifest_["buildings"])
    {
        for (const auto& lod : building["lods"])
        {
            std::set<std::string> extensions;
            for (const auto& file : lod["files"])
            {
                files.push_back(file.get<std::string>());
                extensions.insert(
                    std::filesystem::path(file.get<std::string>()).extension().string());
            }
            EXPECT_EQ(extensions, (std::set<std::string>{".obj", ".ply", ".glb"}));
        }
        if (building["status"] == "ok")
        {
            files.push_back(building["surfaces"].get<std::string>());
            files.push_back(building["input_view"].get<std::string>());
        }
    }
    for (const std::string& file : files)
    {
        EXPECT_TRUE(std::filesystem::is_regular_file(out() / file)) << file;
    }
    const auto check = testing::shell("python3 " + quoted(kSchemas / "validate_json.py") + " " +
                                      quoted(kSourceDir / "docs/manifest.schema.json") + " " +
                                      quoted(out() / "manifest.json"));
    EXPECT_EQ(check.exit_code, 0) << check.out;
}

TEST_F(SampleCityOutputs, CityJsonIsSchemaValidWithEveryBuildingOnce)
{
    const auto check = testing::shell("python3 " + quoted(kSchemas / "validate_json.py") + " " +
                                      quoted(kSchemas / "cityjson-2.0/cityjson.schema.json") + " " +
                                      quoted(out() / "city.city.json"));
    EXPECT_EQ(check.exit_code, 0) << check.out;
    std::ifstream in(out() / "city.city.json");
    const json city = json::parse(in);
    std::set<std::string> ids;
    for (const auto& [id, object] : city["CityObjects"].items())
    {
        EXPECT_EQ(object["type"], "Building") << id;
        EXPECT_FALSE(object["geometry"].empty()) << id;
        ids.insert(id);
    }
    EXPECT_EQ(ids, ok_ids_);
    EXPECT_EQ(city["CityObjects"].size(), ok_ids_.size());
    EXPECT_EQ(city["metadata"]["referenceSystem"],
              "https://www.opengis.net/def/crs/EPSG/0/" +
                  std::to_string(manifest_["crs"]["epsg"].get<int>()));
}

TEST_F(SampleCityOutputs, CityJsonSeqHeaderAndFeaturesAreSchemaValid)
{
    std::istringstream lines(read_text(out() / "city.city.jsonl"));
    std::string line;
    std::getline(lines, line);
    testing::write_text(*scratch_ / "header.json", line);
    std::string features;
    std::multiset<std::string> ids;
    for (int n = 0; std::getline(lines, line); ++n)
    {
        const auto file = *scratch_ / ("feature" + std::to_string(n) + ".json");
        testing::write_text(file, line);
        features += " " + quoted(file);
        ids.insert(json::parse(line)["id"].get<std::string>());
    }
    EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()), ok_ids_);
    EXPECT_EQ(ids.size(), ok_ids_.size());
    const std::string validate = "python3 " + quoted(kSchemas / "validate_json.py") + " ";
    auto check = testing::shell(validate + quoted(kSchemas / "cityjson-2.0/cityjson.schema.json") +
                                " " + quoted(*scratch_ / "header.json"));
    EXPECT_EQ(check.exit_code, 0) << check.out;
    check = testing::shell(
        validate + quoted(kSchemas / "cityjson-2.0/cityjsonfeature.schema.json") + features);
    EXPECT_EQ(check.exit_code, 0) << check.out;
}

TEST_F(SampleCityOutputs, TilesetIsValidAndHoldsEveryBuildingOnce)
{
    const auto check = testing::shell("python3 " + quoted(kSchemas / "validate_tileset.py") +
                                      " --strict " + quoted(out() / "tiles/tileset.json"));
    EXPECT_EQ(check.exit_code, 0) << check.out;
    std::ifstream in(out() / "tiles/tileset.json");
    const json tileset = json::parse(in);
    EXPECT_EQ(tileset["asset"]["version"], "1.1");
    EXPECT_EQ(tileset["root"]["transform"].size(), 16U) << "georeferenced: ENU -> ECEF";
    std::multiset<std::string> ids;
    for (const auto& child : tileset["root"]["children"])
    {
        ids.insert(child["extras"]["id"].get<std::string>());
    }
    EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()), ok_ids_);
    EXPECT_EQ(ids.size(), ok_ids_.size());
}

TEST_F(SampleCityOutputs, GltfValidatorAcceptsEveryGlb)
{
    const std::filesystem::path validator = testing::npm_package_dir(
        "gltf-validator", "GLTF_VALIDATOR_DIR", "install-gltf-validator.sh");
    ASSERT_FALSE(validator.empty())
        << "the Khronos glTF Validator could not be installed (scripts/install-gltf-validator.sh "
           "needs node and npm)";
    std::string files;
    std::size_t count = 0;
    for (const auto& item : std::filesystem::recursive_directory_iterator(out()))
    {
        if (item.path().extension() == ".glb")
        {
            files += " " + quoted(item.path());
            ++count;
        }
    }
    // Per building and LOD once under buildings/ and once as a tile, plus the reassembled tiles.
    std::size_t lods = 0;
    for (const auto& building : manifest_["buildings"])
    {
        lods += building["lods"].size();
    }
    EXPECT_GE(count, 2 * lods);
    const auto check = testing::shell("GLTF_VALIDATOR_DIR=" + quoted(validator) + " node " +
                                      quoted(kSchemas / "validate_gltf.cjs") + files);
    EXPECT_EQ(check.exit_code, 0) << check.out;
}

// output.glb_compression on the same city: every meshopt .glb decodes (reference decoder, npm
// meshoptimizer) to the bytes of its quantised twin and passes the glTF Validator. The setting is
// part of the run id, so a meshopt run in the folder of a quantised run rebuilds every building
// instead of reusing the quantised files.
TEST_F(SampleCityOutputs, MeshoptGlbsDecodeToTheQuantisedBytesAndValidate)
{
    const std::filesystem::path decoder = testing::npm_package_dir(
        "meshoptimizer", "MESHOPT_DECODER_DIR", "install-meshopt-decoder.sh");
    ASSERT_FALSE(decoder.empty()) << "the reference meshopt decoder could not be installed "
                                     "(scripts/install-meshopt-decoder.sh needs node and npm)";
    const std::filesystem::path validator = testing::npm_package_dir(
        "gltf-validator", "GLTF_VALIDATOR_DIR", "install-gltf-validator.sh");
    ASSERT_FALSE(validator.empty()) << "the Khronos glTF Validator could not be installed";
    const auto quantised = *scratch_ / "quantize";
    const auto packed = *scratch_ / "meshopt";
    auto result = run_command(every_format_run_flags(quantised, 2) + " --glb-compression quantize",
                              *scratch_);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    std::filesystem::copy(quantised, packed, std::filesystem::copy_options::recursive);
    result =
        run_command(every_format_run_flags(packed, 2) + " --glb-compression meshopt", *scratch_);
    ASSERT_EQ(result.exit_code, 0) << result.err;

    std::ifstream quantised_in(quantised / "manifest.json");
    std::ifstream packed_in(packed / "manifest.json");
    const json quantised_manifest = json::parse(quantised_in);
    const json packed_manifest = json::parse(packed_in);
    EXPECT_NE(packed_manifest["run_id"], quantised_manifest["run_id"]);
    EXPECT_NE(quantised_manifest["run_id"], manifest_["run_id"]);
    EXPECT_EQ(packed_manifest["parameters"]["output"]["glb_compression"], "meshopt");

    std::string pairs;
    std::string files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(packed))
    {
        if (item.path().extension() != ".glb")
        {
            continue;
        }
        const auto twin = quantised / std::filesystem::relative(item.path(), packed);
        EXPECT_TRUE(std::filesystem::exists(twin)) << twin;
        EXPECT_NE(read_text(item.path()).find("EXT_meshopt_compression"), std::string::npos)
            << item.path() << ": a file of the quantised run was kept";
        pairs += " " + quoted(item.path()) + " " + quoted(twin);
        files += " " + quoted(item.path());
    }
    const auto decoded =
        testing::shell("MESHOPT_DECODER_DIR=" + quoted(decoder) + " node " +
                       quoted(kSourceDir / "tests/data/gltf/check_meshopt.cjs") + pairs);
    EXPECT_EQ(decoded.exit_code, 0) << decoded.out;
    const auto validated = testing::shell("GLTF_VALIDATOR_DIR=" + quoted(validator) + " node " +
                                          quoted(kSchemas / "validate_gltf.cjs") + files);
    EXPECT_EQ(validated.exit_code, 0) << validated.out;

    // docs/outputs.md quotes these figures.
    const auto [none_bytes, none_count] = glb_bytes(out());
    const auto [quantised_bytes, quantised_count] = glb_bytes(quantised);
    const auto [packed_bytes, packed_count] = glb_bytes(packed);
    EXPECT_EQ(quantised_count, none_count);
    EXPECT_EQ(packed_count, none_count);
    EXPECT_LT(quantised_bytes, none_bytes);
    EXPECT_LT(packed_bytes, quantised_bytes);
    RecordProperty("glb_files", static_cast<int>(none_count));
    RecordProperty("glb_bytes_none", std::to_string(none_bytes));
    RecordProperty("glb_bytes_quantize", std::to_string(quantised_bytes));
    RecordProperty("glb_bytes_meshopt", std::to_string(packed_bytes));
}

TEST_F(SampleCityOutputs, OneThreadAndAResumedRunGiveTheSameBytes)
{
    const auto one = *scratch_ / "one";
    const auto result = run_command(every_format_run_flags(one, 1), *scratch_);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto reference = outputs_without_timing(out());
    EXPECT_EQ(outputs_without_timing(one), reference);

    // Resume: the city files and one building's files are gone; the journal has the rest.
    for (const char* file :
         {"city.city.json", "city.city.jsonl", "tiles/tileset.json", "report.html"})
    {
        std::filesystem::remove(one / file);
    }
    const std::filesystem::path first = manifest_["buildings"][0]["surfaces"].get<std::string>();
    ASSERT_EQ(first.parent_path().parent_path(), "buildings");
    std::filesystem::remove_all(one / first.parent_path());
    const auto resumed = run_command(every_format_run_flags(one, 2), *scratch_);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(outputs_without_timing(one), reference);
}

}  // namespace
}  // namespace citylod
