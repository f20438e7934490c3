// `citylod eval` and the error section of `citylod simplify --report`, end to end.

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

// Planes in the format `citylod segment --planes` writes, world coordinates.
std::string planes_file_text(const synth::SyntheticBuilding& building, const Vec3d& offset)
{
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& truth : building.planes)
    {
        const Vec3d& n = truth.plane.normal;
        planes.push_back({{"normal", {n[0], n[1], n[2]}},
                          {"d", truth.plane.d - OpenMesh::dot(n, offset)},
                          {"area", truth.area_m2},
                          {"faces", 1}});
    }
    return nlohmann::json{{"planes", planes}, {"ungrouped_faces", 0}}.dump(2);
}

struct Files
{
    std::filesystem::path clean;
    std::filesystem::path noisy;
    std::filesystem::path planes;
    synth::SyntheticBuilding building;
};

// A gable house georeferenced like an RD New building, as the clean truth (OBJ), the noisy mesh
// (PLY) and the truth planes.
Files write_house(const TempDir& dir)
{
    Files files;
    files.building = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.6, .noise_ratio = 0.2});
    const Vec3d offset(85000.0, 447500.0, 2.0);
    for (Mesh* mesh : {&files.building.clean, &files.building.noisy})
    {
        for (auto v : mesh->vertices())
        {
            mesh->set_point(v, mesh->point(v) + offset);
        }
    }
    files.clean = dir / "clean.obj";
    files.noisy = dir / "noisy.ply";
    files.planes = dir / "planes.json";
    EXPECT_TRUE(write_mesh(files.building.clean, files.clean).ok());
    EXPECT_TRUE(write_mesh(files.building.noisy, files.noisy).ok());
    testing::write_text(files.planes, planes_file_text(files.building, offset));
    return files;
}

TEST(CliEval, JsonReportsBothDirectionsAndPlanes)
{
    TempDir dir;
    const Files files = write_house(dir);
    const auto result =
        run_command("eval " + quoted(files.clean) + " " + quoted(files.noisy) + " --planes " +
                        quoted(files.planes) + " --json --samples 20000 --threads 2",
                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto metrics = nlohmann::json::parse(result.out);
    const double diagonal = metrics["bbox_diagonal_m"].get<double>();
    EXPECT_NEAR(diagonal, std::sqrt(10.0 * 10.0 + 8.0 * 8.0 + 8.0 * 8.0), 1e-6);
    const double sigma = 0.2 * files.building.mean_edge_length_m;
    for (const char* direction : {"reference_to_result", "result_to_reference",
                                  "reference_samples_to_result", "result_vertices_to_reference"})
    {
        const auto& s = metrics[direction];
        const double mean = s["mean_m"].get<double>();
        EXPECT_GT(mean, 0.1 * sigma) << direction;
        EXPECT_LT(mean, 2.0 * sigma) << direction;
        EXPECT_GE(s["rms_m"].get<double>(), mean) << direction;
        EXPECT_GE(s["max_m"].get<double>(), s["rms_m"].get<double>()) << direction;
        EXPECT_NEAR(s["mean_pct"].get<double>(), 100.0 * mean / diagonal, 1e-9) << direction;
        EXPECT_LE(s["max_m"].get<double>(), metrics["hausdorff_m"].get<double>()) << direction;
    }
    EXPECT_EQ(metrics["reference_to_result"]["points"].get<std::size_t>(),
              files.building.clean.n_vertices());
    EXPECT_EQ(metrics["result_to_reference"]["points"].get<std::size_t>(), 20000U);
    EXPECT_EQ(metrics["planes"]["true_planes"].get<std::size_t>(), files.building.planes.size());
    EXPECT_EQ(metrics["planes"]["per_plane"].size(), files.building.planes.size());

    // The truth against itself keeps every plane, at no distance.
    const auto self =
        run_command("eval " + quoted(files.clean) + " " + quoted(files.clean) + " --planes " +
                        quoted(files.planes) + " --json --samples 5000",
                    dir);
    ASSERT_EQ(self.exit_code, 0) << self.err;
    const auto same = nlohmann::json::parse(self.out);
    EXPECT_LT(same["hausdorff_m"].get<double>(), 1e-6);
    EXPECT_EQ(same["planes"]["planes_present"].get<std::size_t>(), files.building.planes.size());
    EXPECT_DOUBLE_EQ(same["planes"]["share_present"].get<double>(), 1.0);
}

TEST(CliEval, SameOutputOnOneAndTwoThreads)
{
    TempDir dir;
    const Files files = write_house(dir);
    const std::string args = "eval " + quoted(files.clean) + " " + quoted(files.noisy) +
                             " --planes " + quoted(files.planes) + " --json --samples 20000";
    const auto one = run_command(args + " --threads 1", dir);
    const auto two = run_command(args + " --threads 2", dir);
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_EQ(one.out, two.out);
}

TEST(CliEval, HumanTableNamesEveryFigure)
{
    TempDir dir;
    const Files files = write_house(dir);
    const auto result = run_command("eval " + quoted(files.clean) + " " + quoted(files.noisy) +
                                        " --planes " + quoted(files.planes) + " --samples 5000",
                                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    for (const char* label : {"reference vertices -> result", "result samples -> reference",
                              "hausdorff", "mean error (symmetric)", "planes", "present", "mean %"})
    {
        EXPECT_NE(result.out.find(label), std::string::npos) << label << "\n" << result.out;
    }
}

TEST(CliEval, BadInputIsOneLineNamingTheFile)
{
    TempDir dir;
    const Files files = write_house(dir);
    struct Case
    {
        std::string planes_text;
        const char* expected;
    };
    const Case cases[] = {
        {"not json", "JSON"},
        {R"({"planes": 3})", "array"},
        {R"({"planes": [{"normal": [0, 0], "d": 0, "area": 1}]})", "normal"},
        {R"({"planes": [{"normal": [0, 0, 1], "area": 1}]})", "\"d\""},
        {R"({"planes": [{"normal": [0, 0, 1], "d": 0, "area": -2}]})", "area"},
        {R"({"planes": [{"normal": [0, 0, 0], "d": 0, "area": 1}]})", "normal"},
    };
    const auto planes = dir / "bad_planes.json";
    for (const Case& c : cases)
    {
        testing::write_text(planes, c.planes_text);
        const auto result = run_command("eval " + quoted(files.clean) + " " + quoted(files.noisy) +
                                            " --planes " + quoted(planes),
                                        dir);
        EXPECT_EQ(result.exit_code, 1) << c.planes_text;
        EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
        EXPECT_NE(result.err.find("bad_planes.json"), std::string::npos) << result.err;
        EXPECT_NE(result.err.find(c.expected), std::string::npos) << result.err;
        EXPECT_TRUE(result.out.empty()) << result.out;
    }
    const auto missing =
        run_command("eval " + quoted(files.clean) + " " + quoted(dir / "missing.ply"), dir);
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_EQ(testing::line_count(missing.err), 1U) << missing.err;
    EXPECT_NE(missing.err.find("missing.ply"), std::string::npos) << missing.err;
    const auto no_planes = run_command("eval " + quoted(files.clean) + " " + quoted(files.noisy) +
                                           " --planes " + quoted(dir / "none.json"),
                                       dir);
    EXPECT_EQ(no_planes.exit_code, 1);
    EXPECT_NE(no_planes.err.find("none.json"), std::string::npos) << no_planes.err;
    EXPECT_EQ(run_command("eval " + quoted(files.clean), dir).exit_code, 2);
}

TEST(CliEval, SimplifyReportHoldsTheErrorOfEachLod)
{
    TempDir dir;
    const Files files = write_house(dir);
    const auto report_path = dir / "report.json";
    const auto result =
        run_command("-q simplify " + quoted(files.noisy) + " " + quoted(dir / "lod.ply") +
                        " --lods 0.5,auto --report " + quoted(report_path),
                    dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto report = nlohmann::json::parse(testing::read_text(report_path));
    ASSERT_EQ(report["outputs"].size(), 2U);
    double previous_mean = 0.0;
    for (const auto& output : report["outputs"])
    {
        const auto& error = output["error"];
        const double mean = error["mean_m"].get<double>();
        EXPECT_GT(mean, 0.0);
        EXPECT_GE(error["rms_m"].get<double>(), mean);
        EXPECT_GE(error["hausdorff_m"].get<double>(), error["rms_m"].get<double>());
        EXPECT_NEAR(error["mean_pct"].get<double>(),
                    100.0 * mean / error["bbox_diagonal_m"].get<double>(), 1e-9);
        // A coarser LOD is not closer to the input.
        EXPECT_GE(mean, 0.5 * previous_mean);
        previous_mean = mean;
    }
    EXPECT_TRUE(report["timing"].contains("error_s"));

    // The report's figure is the one `citylod eval` gives for the same files.
    const auto eval = run_command(
        "eval " + quoted(files.noisy) + " " +
            quoted(std::filesystem::path(report["outputs"][1]["file"].get<std::string>())) +
            " --json",
        dir);
    ASSERT_EQ(eval.exit_code, 0) << eval.err;
    const auto metrics = nlohmann::json::parse(eval.out);
    EXPECT_NEAR(metrics["reference_to_result"]["mean_m"].get<double>(),
                report["outputs"][1]["error"]["mean_m"].get<double>(), 1e-9);
    EXPECT_NEAR(metrics["hausdorff_m"].get<double>(),
                report["outputs"][1]["error"]["hausdorff_m"].get<double>(), 1e-9);
}

}  // namespace
}  // namespace citylod
