#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_cities.h"
#include "cli_runner.h"

namespace citylod
{
namespace
{

using testing::quoted;
using testing::run_command;
using testing::TempDir;

TEST(Cli, VersionAndHelp)
{
    TempDir dir;
    const auto version = run_command("--version", dir);
    EXPECT_EQ(version.exit_code, 0);
    EXPECT_NE(version.out.find("citylod "), std::string::npos);
    for (const char* sub : {"info", "convert", "simplify"})
    {
        const auto help = run_command(std::string(sub) + " --help", dir);
        EXPECT_EQ(help.exit_code, 0) << sub;
        EXPECT_NE(help.out.find("--threads"), std::string::npos) << sub;
    }
}

TEST(Cli, WrongCommandLineExitsWithUsageCode)
{
    TempDir dir;
    EXPECT_EQ(run_command("", dir).exit_code, 2);
    EXPECT_EQ(run_command("no-such-command", dir).exit_code, 2);
    EXPECT_EQ(run_command("simplify only-one-argument.obj", dir).exit_code, 2);
    EXPECT_EQ(run_command("simplify a.obj b.obj --vertices 10 --ratio 0.5", dir).exit_code, 2);
    EXPECT_EQ(run_command("info x.obj --threads 0", dir).exit_code, 2);
}

struct BadInput
{
    const char* name;
    const char* content;
    const char* expected;  // a word the one-line message must contain
};

class CliBadInput : public ::testing::TestWithParam<BadInput>
{
};

TEST_P(CliBadInput, OneLineErrorNamingTheFileAndNoOutput)
{
    const BadInput c = GetParam();
    TempDir dir;
    const auto input = dir / c.name;
    testing::write_text(input, c.content);
    const auto output = dir / "out.ply";
    for (const std::string command : {"convert", "simplify"})
    {
        const auto result = run_command(command + " " + quoted(input) + " " + quoted(output), dir);
        EXPECT_EQ(result.exit_code, 1) << command << ": " << result.err;
        EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
        EXPECT_NE(result.err.find(c.name), std::string::npos) << result.err;
        EXPECT_NE(result.err.find(c.expected), std::string::npos) << result.err;
        EXPECT_FALSE(std::filesystem::exists(output));
    }
    // Nothing else appeared in the folder either (no temporary left behind).
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path()))
    {
        ++files;
    }
    EXPECT_EQ(files, 1U);
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, CliBadInput,
    ::testing::Values(BadInput{"empty.obj", "", "empty"},
                      BadInput{"nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", "finite"},
                      BadInput{"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "range"},
                      BadInput{"short.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "3"},
                      BadInput{"garbage.ply", "\x7f\x45\x4c\x46\x02\x01\x01\x00 garbage", "ply"},
                      BadInput{"truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n", "truncated"},
                      BadInput{"mesh.xyz", "1 2 3\n", "format"}),
    [](const auto& param_info)
    {
        std::string name = param_info.param.name;
        return name.substr(0, name.find('.'));
    });

TEST(Cli, MissingInputAndUnwritableOutput)
{
    TempDir dir;
    const auto missing = run_command("info " + quoted(dir / "missing.obj"), dir);
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("missing.obj"), std::string::npos);

    auto house = synth::make_building({.shape = synth::Shape::flat, .edge_length_m = 1.0});
    const auto input = dir / "house.ply";
    ASSERT_TRUE(write_mesh(house.clean, input).ok());
    const auto unwritable =
        run_command("convert " + quoted(input) + " " + quoted(dir / "no/such/dir/out.obj"), dir);
    EXPECT_EQ(unwritable.exit_code, 1);
    EXPECT_EQ(testing::line_count(unwritable.err), 1U) << unwritable.err;
    EXPECT_NE(unwritable.err.find("out.obj"), std::string::npos);
}

TEST(Cli, SimplifyMeetsTheVertexTargetAndKeepsTheOrigin)
{
    TempDir dir;
    auto house = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.2});
    // Georeferenced like an RD New building: the output must come back in the same place.
    const Vec3d offset(85000.0, 447500.0, 2.0);
    for (auto v : house.noisy.vertices())
    {
        house.noisy.set_point(v, house.noisy.point(v) + offset);
    }
    const auto input = dir / "house.obj";
    ASSERT_TRUE(write_mesh(house.noisy, input).ok());
    const auto output = dir / "house_lod.ply";
    const auto report_path = dir / "report.json";
    const auto result = run_command("-q simplify " + quoted(input) + " " + quoted(output) +
                                        " --vertices 40 --report " + quoted(report_path),
                                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    auto simplified = read_mesh(output);
    ASSERT_TRUE(simplified.ok()) << simplified.status.detail;
    EXPECT_LE(simplified->mesh.n_vertices(), 40U);
    const BoundingBox box = bounding_box(simplified->mesh);
    const Vec3d origin = mesh_origin(simplified->mesh);
    EXPECT_NEAR(box.min[0] + origin[0], offset[0], 0.5);
    EXPECT_NEAR(box.max[1] + origin[1], offset[1] + 8.0, 0.5);

    const auto report = nlohmann::json::parse(testing::read_text(report_path));
    EXPECT_EQ(report["input"]["vertices"].get<std::size_t>(), house.noisy.n_vertices());
    EXPECT_EQ(report["planes"].get<std::size_t>(), house.planes.size());
    EXPECT_LE(report["outputs"][0]["vertices"].get<std::size_t>(), 40U);
    for (const char* stage : {"load_s", "filter_s", "segment_s", "collapse_s", "save_s"})
    {
        EXPECT_TRUE(report["timing"].contains(stage)) << stage;
    }
}

// Plane regularization is on by default and --no-regularize turns it off, in both commands that
// segment; the dormer house at 20 % noise has small walls that only regularization makes vertical.
TEST(Cli, NoRegularizeKeepsTheLeastSquaresPlanes)
{
    TempDir dir;
    const auto house = synth::make_building(
        {.shape = synth::Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 5});
    const auto input = dir / "dormers.ply";
    ASSERT_TRUE(write_mesh(house.noisy, input).ok());
    const auto vertical_planes = [&](const std::string& flags)
    {
        const auto planes = dir / "planes.json";
        const auto result =
            run_command("-q segment " + quoted(input) + " " + quoted(dir / "regions.ply") +
                            " --planes " + quoted(planes) + flags,
                        dir);
        EXPECT_EQ(result.exit_code, 0) << result.err;
        const auto written = nlohmann::json::parse(testing::read_text(planes));
        std::size_t vertical = 0;
        for (const auto& plane : written["planes"])
        {
            vertical += plane["normal"][2].get<double>() == 0.0 ? 1 : 0;
        }
        return vertical;
    };
    EXPECT_GE(vertical_planes(""), 10U);
    EXPECT_EQ(vertical_planes(" --no-regularize"), 0U);

    for (const std::string flags : {"", " --no-regularize"})
    {
        const auto report_path = dir / "report.json";
        const auto result =
            run_command("-q simplify " + quoted(input) + " " + quoted(dir / "out.obj") +
                            " --report " + quoted(report_path) + flags,
                        dir);
        ASSERT_EQ(result.exit_code, 0) << result.err;
        const auto report = nlohmann::json::parse(testing::read_text(report_path));
        const auto& regularized = report["regularized"];
        EXPECT_EQ(regularized["enabled"].get<bool>(), flags.empty());
        EXPECT_EQ(regularized["vertical"].get<std::size_t>() > 0, flags.empty());
        EXPECT_EQ(regularized["position_noise_m"].get<double>() > 0.0, flags.empty());
    }
}

TEST(Cli, LodChainWritesOneFilePerLevel)
{
    TempDir dir;
    auto house = synth::make_building(
        {.shape = synth::Shape::hip, .edge_length_m = 0.5, .noise_ratio = 0.1});
    const auto input = dir / "hip.ply";
    ASSERT_TRUE(write_mesh(house.noisy, input).ok());
    const auto result = run_command(
        "-q simplify " + quoted(input) + " " + quoted(dir / "hip.obj") + " --lods 0.5,0.1,auto",
        dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    std::size_t previous = house.noisy.n_vertices() + 1;
    for (int k = 0; k < 3; ++k)
    {
        const auto path = dir / ("hip_lod" + std::to_string(k) + ".obj");
        auto lod = read_mesh(path);
        ASSERT_TRUE(lod.ok()) << path;
        EXPECT_LT(lod->mesh.n_vertices(), previous);
        previous = lod->mesh.n_vertices();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "hip.obj"));
}

TEST(Cli, InfoJsonDescribesTheMesh)
{
    TempDir dir;
    auto house = synth::make_building({.shape = synth::Shape::flat, .edge_length_m = 1.0});
    const auto input = dir / "box.off";
    ASSERT_TRUE(write_mesh(house.clean, input).ok());
    const auto result = run_command("info --json " + quoted(input), dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto info = nlohmann::json::parse(result.out);
    EXPECT_EQ(info["vertices"].get<std::size_t>(), house.clean.n_vertices());
    EXPECT_EQ(info["faces"].get<std::size_t>(), house.clean.n_faces());
    EXPECT_EQ(info["components"].get<int>(), 1);
    EXPECT_EQ(info["boundary_edges"].get<std::size_t>(), 0U);
}

}  // namespace
}  // namespace citylod
