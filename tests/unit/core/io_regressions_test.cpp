// Inputs the fuzzers (fuzz/) once crashed on or broke an invariant with. Reader fixtures
// (<name>.<format>) are replayed through read_mesh, each with the outcome it has since its fix;
// pipeline fixtures (<name>.pipeline, the layout of tests/support/fuzz_pipeline_case.h) through
// read -> simplify with the options they encode.

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"

#include "fuzz_pipeline_case.h"
#include "io_test_util.h"
#include "mesh_checks.h"

namespace citylod
{
namespace
{

const std::filesystem::path kRegressions =
    std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "io" / "regressions";

bool is_pipeline_case(const std::filesystem::path& path)
{
    return path.extension() == ".pipeline";
}

// Fixtures of the other fuzz targets (config parser: tests/unit/config) share the folder.
bool is_other_target_case(const std::filesystem::path& path)
{
    return path.extension() == ".config" || path.extension() == ".metadata_xml";
}

// File name -> expected code. Every reader fixture in the folder must be listed here, so that a new
// one comes with a decision on what the reader should answer.
const std::map<std::string, Errc>& expected_outcomes()
{
    static const std::map<std::string, Errc> outcomes = {
        // Finite coordinates whose differences overflow gave a NaN face normal.
        {"huge_coordinates_nan_normal.obj", Errc::invalid_geometry},
    };
    return outcomes;
}

TEST(ReadMeshRegressions, EveryFixtureHasItsExpectedOutcome)
{
    std::size_t replayed = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kRegressions))
    {
        if (is_pipeline_case(entry.path()) || is_other_target_case(entry.path()) ||
            entry.is_directory())
        {
            continue;
        }
        const std::string file = entry.path().filename().string();
        const auto expected = expected_outcomes().find(file);
        ASSERT_NE(expected, expected_outcomes().end()) << file << " has no expected outcome";
        const auto result = read_mesh(entry.path());
        EXPECT_EQ(result.status.code, expected->second)
            << file << ": " << to_string(result.status.code) << " " << result.status.detail;
        if (result.ok())
        {
            io_test::expect_manifold(result->mesh);
            io_test::expect_face_normals(result->mesh);
        }
        else
        {
            EXPECT_EQ(result.status.detail.rfind(entry.path().string() + ":", 0), 0U)
                << result.status.detail;
            EXPECT_EQ(result.status.detail.find('\n'), std::string::npos) << result.status.detail;
        }
        ++replayed;
    }
    EXPECT_EQ(replayed, expected_outcomes().size()) << "a listed fixture is missing";
}

// Faces with the same three corners as an earlier face (validity_problem does not see a pair of
// back-to-back faces: each of their vertices still has one fan).
std::size_t duplicate_faces(const Mesh& mesh)
{
    std::set<std::array<int, 3>> seen;
    std::size_t duplicates = 0;
    for (auto f : mesh.faces())
    {
        std::array<int, 3> corners{};
        std::size_t i = 0;
        for (auto v : mesh.fv_range(f))
        {
            corners[i++ % 3] = v.idx();
        }
        std::sort(corners.begin(), corners.end());
        duplicates += seen.insert(corners).second ? 0U : 1U;
    }
    return duplicates;
}

// Replays the pipeline fixtures of \p folder: each loads, and simplify gives a valid mesh.
std::size_t replay_pipeline_cases(const std::filesystem::path& folder)
{
    std::size_t replayed = 0;
    for (const auto& entry : std::filesystem::directory_iterator(folder))
    {
        if (!is_pipeline_case(entry.path()))
        {
            continue;
        }
        const std::string bytes = io_test::read_all(entry.path());
        testing::PipelineCase input;
        EXPECT_TRUE(testing::decode_pipeline_case(bytes, input)) << entry.path();
        auto loaded = read_mesh_from_memory(input.file, input.format, "case", input.read);
        EXPECT_TRUE(loaded.ok()) << entry.path() << ": " << loaded.status.detail;
        if (!loaded.ok())
        {
            continue;
        }
        Mesh& mesh = loaded->mesh;
        const auto report = simplify(mesh, input.simplify);
        EXPECT_TRUE(report.ok()) << entry.path() << ": " << report.status.detail;
        if (report.ok())
        {
            EXPECT_EQ(testing::validity_problem(mesh, 0.0), "") << entry.path();
            EXPECT_EQ(duplicate_faces(mesh), 0U) << entry.path();
            EXPECT_EQ(report->collapse.vertices_out, mesh.n_vertices()) << entry.path();
        }
        ++replayed;
    }
    return replayed;
}

TEST(PipelineRegressions, SimplifyGivesAValidMesh)
{
    EXPECT_GT(replay_pipeline_cases(kRegressions), 0U);
}

TEST(ReadMeshRegressions, CoordinatesBeyondTheLimitAreRejectedAndUtmSizedOnesKept)
{
    const auto obj_at = [](const std::string& x)
    { return "v " + x + " 0 0\nv " + x + " 1 0\nv " + x + " 0 1\nf 1 2 3\n"; };
    EXPECT_TRUE(read_mesh_from_memory(obj_at("1e7"), MeshFormat::obj, "utm").ok());
    EXPECT_TRUE(read_mesh_from_memory(obj_at("-1e15"), MeshFormat::obj, "edge").ok());
    const auto beyond = read_mesh_from_memory(obj_at("1.5e15"), MeshFormat::obj, "far");
    EXPECT_EQ(beyond.status.code, Errc::invalid_geometry);
    EXPECT_EQ(beyond.status.detail,
              "far: vertex 0: coordinate 1.5e+15 is beyond 1e15 in magnitude");
}

}  // namespace
}  // namespace citylod
