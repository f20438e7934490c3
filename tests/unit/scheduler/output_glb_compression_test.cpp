// GLB compression (GlbOptions::quantize, ::meshopt; docs/outputs.md "Compression"): quantised
// positions within half a quantisation step of the mesh, the EXT_meshopt_compression layout, and
// (integration) every compressed view decoded by the reference decoder (npm meshoptimizer) back to
// the exact bytes of the quantised file, with the Khronos glTF Validator accepting the files.
#include <cmath>

#include <gtest/gtest.h>

#include "citylod/scheduler/output_3dtiles.h"

#include "npm_package.h"
#include "output_test_support.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;
using testing::SimplifiedBuilding;

GlbOptions compression(bool quantize, bool meshopt)
{
    GlbOptions options;
    options.quantize = quantize;
    options.meshopt = meshopt;
    return options;
}

TEST(GlbCompression, QuantisedPositionsAreWithinHalfAStepOfTheMesh)
{
    const SimplifiedBuilding house =
        testing::make_simplified("q", synth::Shape::dormers, 31, {0.0, 0.0, 0.0});
    const Mesh& mesh = house.meshes.front();
    const auto dir = testing::temp_dir("glb_quantised");
    ASSERT_TRUE(
        write_glb(mesh, house.regions.front(), dir / "q.glb", compression(true, false)).ok());
    const testing::GlbContents glb = testing::read_glb(dir / "q.glb");
    ASSERT_TRUE(glb.error.empty()) << glb.error;
    ASSERT_EQ(glb.positions.size(), mesh.n_vertices());
    EXPECT_EQ(glb.triangles, mesh.n_faces());
    EXPECT_EQ(glb.json["extensionsRequired"], json::array({"KHR_mesh_quantization"}));
    const auto scale = glb.json["nodes"][0]["scale"].get<std::array<double, 3>>();
    // A step is scale / 32767 per axis; rounding to the nearest step is off by half of one.
    double worst_steps = 0.0;
    for (const auto& g : glb.positions)
    {
        double best = INFINITY;
        std::array<double, 3> off{};
        for (const auto v : mesh.vertices())
        {
            const Vec3d& p = mesh.point(v);
            const std::array<double, 3> d{g[0] - p[0], g[1] - p[2], g[2] + p[1]};
            const double distance = std::hypot(d[0], d[1], d[2]);
            if (distance < best)
            {
                best = distance;
                off = d;
            }
        }
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            worst_steps = std::max(worst_steps, std::abs(off[axis]) / (scale[axis] / 32767.0));
        }
    }
    EXPECT_LE(worst_steps, 0.5 + 1e-6);
    EXPECT_GT(worst_steps, 0.0) << "the positions went through 16 bits";
    testing::cleanup(dir);
}

TEST(GlbCompression, MeshoptViewsPointAtARequiredPlaceholderAndShrinkTheFile)
{
    const SimplifiedBuilding house =
        testing::make_simplified("m", synth::Shape::l_shape, 32, {0.0, 0.0, 0.0});
    const auto dir = testing::temp_dir("glb_meshopt");
    const Mesh& mesh = house.meshes.front();
    ASSERT_TRUE(
        write_glb(mesh, house.regions.front(), dir / "q.glb", compression(true, false)).ok());
    ASSERT_TRUE(
        write_glb(mesh, house.regions.front(), dir / "m.glb", compression(true, true)).ok());
    // The JSON alone: read_glb decodes positions, which a meshopt file does not hold.
    const json quantised = testing::read_glb_chunks(dir / "q.glb").json;
    const json packed = testing::read_glb_chunks(dir / "m.glb").json;
    ASSERT_FALSE(packed.is_discarded() || packed.is_null());
    for (const char* list : {"extensionsUsed", "extensionsRequired"})
    {
        EXPECT_EQ(packed[list], json::array({"KHR_mesh_quantization", "EXT_meshopt_compression"}))
            << list;
    }
    ASSERT_EQ(packed["buffers"].size(), 2u);
    const json& placeholder = packed["buffers"][1];
    EXPECT_FALSE(placeholder.contains("uri"));
    EXPECT_EQ(placeholder["extensions"]["EXT_meshopt_compression"]["fallback"], true);
    EXPECT_EQ(placeholder["byteLength"], quantised["buffers"][0]["byteLength"]);
    const std::size_t packed_bytes = packed["buffers"][0]["byteLength"].get<std::size_t>();
    ASSERT_EQ(packed["bufferViews"].size(), quantised["bufferViews"].size());
    std::size_t end = 0;
    for (std::size_t i = 0; i < packed["bufferViews"].size(); ++i)
    {
        const json& view = packed["bufferViews"][i];
        const json& ext = view["extensions"]["EXT_meshopt_compression"];
        EXPECT_EQ(view["buffer"], 1) << i;
        EXPECT_EQ(view["byteLength"], quantised["bufferViews"][i]["byteLength"]) << i;
        EXPECT_EQ(ext["buffer"], 0) << i;
        EXPECT_EQ(ext["byteStride"].get<std::size_t>() * ext["count"].get<std::size_t>(),
                  view["byteLength"].get<std::size_t>())
            << i;
        const bool indices = view.value("target", 0) == 34963;
        EXPECT_EQ(ext["mode"], indices ? "TRIANGLES" : "ATTRIBUTES") << i;
        EXPECT_EQ(ext["byteStride"], indices ? 4 : 8) << i;
        const std::size_t offset = ext.value("byteOffset", std::size_t{0});
        EXPECT_GE(offset, end) << "compressed streams do not overlap";
        end = offset + ext["byteLength"].get<std::size_t>();
    }
    EXPECT_LE(end, packed_bytes);
    EXPECT_LT(std::filesystem::file_size(dir / "m.glb"), std::filesystem::file_size(dir / "q.glb"));
    EXPECT_EQ(packed["accessors"], quantised["accessors"]);
    testing::cleanup(dir);
}

// Labelled integration (integration_labels.cmake): runs node and two npm packages.
TEST(GlbCompressionIntegration, ReferenceDecoderRestoresTheQuantisedBytesAndValidatorAccepts)
{
    ASSERT_EQ(testing::shell("node --version").exit_code, 0) << "node is missing";
    const auto decoder = testing::npm_package_dir("meshoptimizer", "MESHOPT_DECODER_DIR",
                                                  "install-meshopt-decoder.sh");
    ASSERT_FALSE(decoder.empty()) << "the npm package meshoptimizer could not be installed "
                                     "(scripts/install-meshopt-decoder.sh needs npm)";
    const auto validator = testing::npm_package_dir("gltf-validator", "GLTF_VALIDATOR_DIR",
                                                    "install-gltf-validator.sh");
    ASSERT_FALSE(validator.empty()) << "the npm package gltf-validator could not be installed "
                                       "(scripts/install-gltf-validator.sh needs npm)";

    const std::vector<SimplifiedBuilding> sources{
        testing::make_simplified("a", synth::Shape::dormers, 41, {0.0, 0.0, 0.0}),
        testing::make_simplified("b", synth::Shape::hip, 42, {40.0, 10.0, 0.0})};
    std::vector<BuildingOutput> buildings;
    for (const auto& source : sources)
    {
        buildings.push_back(source.output());
    }
    const auto dir = testing::temp_dir("glb_meshopt_decode");
    tiler::GeoReference georef = testing::rd_georef();
    Tiles3dOptions options;
    options.glb = compression(true, false);
    ASSERT_TRUE(write_3dtiles(dir / "q", buildings, georef, options).ok());
    options.glb = compression(true, true);
    ASSERT_TRUE(write_3dtiles(dir / "m", buildings, georef, options).ok());
    for (std::size_t k = 0; k < sources[0].meshes.size(); ++k)
    {
        const std::string name = "lod" + std::to_string(k) + ".glb";
        ASSERT_TRUE(write_glb(sources[0].meshes[k], sources[0].regions[k], dir / "q" / name,
                              compression(true, false))
                        .ok());
        ASSERT_TRUE(write_glb(sources[0].meshes[k], sources[0].regions[k], dir / "m" / name,
                              compression(true, true))
                        .ok());
    }

    std::string pairs;
    std::string packed;
    std::size_t count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir / "m"))
    {
        if (entry.path().extension() == ".glb")
        {
            pairs += " " + testing::quoted(entry.path()) + " " +
                     testing::quoted(dir / "q" / entry.path().filename());
            packed += " " + testing::quoted(entry.path());
            ++count;
        }
    }
    EXPECT_EQ(count, 4u + sources[0].meshes.size());
    const testing::CommandResult decoded =
        testing::shell("MESHOPT_DECODER_DIR=" + testing::quoted(decoder) + " node " +
                       testing::quoted(std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "gltf" /
                                       "check_meshopt.cjs") +
                       pairs);
    EXPECT_EQ(decoded.exit_code, 0) << decoded.out;
    const testing::CommandResult validated =
        testing::shell("GLTF_VALIDATOR_DIR=" + testing::quoted(validator) + " node " +
                       testing::quoted(testing::schema_dir() / "validate_gltf.cjs") +
                       " --warnings-as-errors" + packed);
    EXPECT_EQ(validated.exit_code, 0) << validated.out;
    testing::cleanup(dir);
}

}  // namespace
}  // namespace citylod::scheduler
