#include <filesystem>

#include <gtest/gtest.h>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"

#include "mesh_checks.h"
#include "real_meshes.h"

namespace citylod
{
namespace
{

class SimplifyRealMesh : public ::testing::TestWithParam<const char*>
{
};

// Real reconstructions (photogrammetry / MVS: holes, clutter, many components) must come out valid:
// no degenerate face, no non-manifold vertex, no NaN, borders kept as borders, and smaller.
TEST_P(SimplifyRealMesh, OutputIsValid)
{
    const std::filesystem::path path = std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / GetParam();
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << path << " not present";
    }
    auto loaded = read_mesh(path);
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    Mesh& mesh = loaded->mesh;
    const std::size_t vertices_in = mesh.n_vertices();
    const std::size_t loops_in = testing::boundary_loop_count(mesh);
    for (const double ratio : {0.2, 0.05})
    {
        Mesh work = mesh;
        SimplifyParams params;
        params.collapse.target_ratio = ratio;
        const auto report = simplify(work, params);
        ASSERT_TRUE(report.ok()) << report.status.detail;
        EXPECT_EQ(testing::validity_problem(work), "") << GetParam() << " at ratio " << ratio;
        EXPECT_LT(work.n_vertices(), vertices_in / 3);
        // Holes and outer borders may shrink but are never closed or torn open.
        EXPECT_EQ(testing::boundary_loop_count(work), loops_in)
            << GetParam() << " at ratio " << ratio;
    }
}

INSTANTIATE_TEST_SUITE_P(SharedData, SimplifyRealMesh, ::testing::ValuesIn(testing::kRealMeshes),
                         [](const auto& param_info)
                         { return testing::real_mesh_test_name(param_info.param); });

}  // namespace
}  // namespace citylod
