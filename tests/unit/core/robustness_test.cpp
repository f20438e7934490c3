// Geometry robustness of the three stages, checked after each one: no NaN, no degenerate face, no
// non-manifold vertex or edge, and no flipped face. Every synthetic shape at several noise levels
// and seeds (the other tests use one noise level and seed per shape and check the final mesh only),
// and the real reconstructions of the shared data set.
//
// A face is flipped when it turned by more than 90 degrees against the reference surface around it:
// for filter and segment, which keep the connectivity, the same face of the clean truth (synthetic)
// or the face's vertex neighbourhood in the input (real meshes); for the collapse, the reference
// faces closest to the face's centroid.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/collapse.h"
#include "citylod/core/filter.h"
#include "citylod/core/io.h"
#include "citylod/core/segment.h"
#include "citylod/synth/building.h"

#include "mesh_checks.h"

namespace citylod
{
namespace
{

using synth::Shape;

Vec3d geometric_normal(const Mesh& mesh, FaceHandle f)
{
    auto fv = mesh.cfv_iter(f);
    const Vec3d a = mesh.point(*fv);
    const Vec3d b = mesh.point(*++fv);
    const Vec3d c = mesh.point(*++fv);
    const Vec3d n = OpenMesh::cross(b - a, c - a);
    const double length = n.norm();
    return length > 0.0 ? n / length : n;
}

// validity_problem plus what it does not see: an edge used twice in the same direction (two faces
// on one side of it, or an inconsistent orientation) and deleted leftovers.
std::string stage_problem(const Mesh& mesh)
{
    std::string problem = testing::validity_problem(mesh);
    if (!problem.empty())
    {
        return problem;
    }
    if (mesh.n_vertices() == 0 || mesh.n_faces() == 0)
    {
        return "empty mesh";
    }
    std::map<std::pair<int, int>, int> directed;
    for (auto f : mesh.faces())
    {
        std::vector<int> corners;
        for (auto v : mesh.fv_range(f))
        {
            corners.push_back(v.idx());
        }
        if (corners.size() != 3)
        {
            return "face " + std::to_string(f.idx()) + " is not a triangle";
        }
        for (std::size_t i = 0; i < 3; ++i)
        {
            if (!directed.emplace(std::pair{corners[i], corners[(i + 1) % 3]}, f.idx()).second)
            {
                return "edge " + std::to_string(corners[i]) + "-" +
                       std::to_string(corners[(i + 1) % 3]) + " is non-manifold";
            }
        }
    }
    return {};
}

// Same connectivity: faces whose normal turned by more than 90 degrees from the reference's.
std::size_t flipped_against_same_faces(const Mesh& mesh, const Mesh& reference)
{
    std::size_t flipped = 0;
    for (auto f : mesh.faces())
    {
        const double d = OpenMesh::dot(geometric_normal(mesh, f), geometric_normal(reference, f));
        flipped += d < 0.0 ? 1U : 0U;
        if (d < 0.0) std::printf("DBG same: dot %.3f area %.2e ref area %.2e boundary %d\n", d, mesh.calc_face_area(f), reference.calc_face_area(f), int(mesh.is_boundary(f)));
    }
    return flipped;
}

// Same connectivity: faces whose normal turned by more than 90 degrees from the area-weighted
// normal of their region in the reference (the faces sharing a vertex with them), so that a noise
// spike the filter smooths away does not count as a flip.
std::size_t flipped_against_regions(const Mesh& mesh, const Mesh& reference)
{
    std::size_t flipped = 0;
    for (auto f : mesh.faces())
    {
        Vec3d region(0.0, 0.0, 0.0);
        for (auto v : reference.fv_range(FaceHandle(f.idx())))
        {
            for (auto g : reference.vf_range(v))
            {
                auto gv = reference.cfv_iter(g);
                const Vec3d a = reference.point(*gv);
                const Vec3d b = reference.point(*++gv);
                const Vec3d c = reference.point(*++gv);
                region += OpenMesh::cross(b - a, c - a);
            }
        }
        flipped += OpenMesh::dot(geometric_normal(mesh, f), region) < 0.0 ? 1U : 0U;
    }
    return flipped;
}

// New connectivity: faces that no reference face near their centroid (within the closest distance
// plus \p slack) agrees with to within 90 degrees. Both meshes must share their origin.
std::size_t flipped_against_nearest(const Mesh& mesh, const Mesh& reference, double slack)
{
    struct Triangle
    {
        Vec3d a, b, c, normal;
    };
    std::vector<Triangle> triangles;
    for (auto f : reference.faces())
    {
        auto fv = reference.cfv_iter(f);
        const Vec3d a = reference.point(*fv);
        const Vec3d b = reference.point(*++fv);
        const Vec3d c = reference.point(*++fv);
        triangles.push_back({a, b, c, geometric_normal(reference, f)});
    }
    std::vector<double> distance(triangles.size());
    std::size_t flipped = 0;
    for (auto f : mesh.faces())
    {
        const Vec3d centroid = mesh.calc_face_centroid(f);
        const Vec3d normal = geometric_normal(mesh, f);
        double closest = std::numeric_limits<double>::max();
        for (std::size_t t = 0; t < triangles.size(); ++t)
        {
            distance[t] = testing::point_triangle_distance(centroid, triangles[t].a,
                                                           triangles[t].b, triangles[t].c);
            closest = std::min(closest, distance[t]);
        }
        double best = -1.0;
        for (std::size_t t = 0; t < triangles.size(); ++t)
        {
            if (distance[t] <= closest + slack)
            {
                best = std::max(best, OpenMesh::dot(normal, triangles[t].normal));
            }
        }
        flipped += best < 0.0 ? 1U : 0U;
        if (best < 0.0) std::printf("DBG nearest: best dot %.3f closest %.4f area %.2e\n", best, closest, mesh.calc_face_area(f));
    }
    return flipped;
}

// Collapse targets of the other simplify tests: the paper's 2 x planes, a ratio where there are no
// planes to count, 4 x planes for the block (more corners than 2 x planes vertices can hold).
CollapseParams collapse_params_for(Shape shape, std::size_t planes)
{
    CollapseParams params;
    if (shape == Shape::torus || shape == Shape::dome || shape == Shape::tower)
    {
        params.target_ratio = 0.1;
    }
    else if (shape == Shape::block)
    {
        params.target_vertices = 4 * planes;
    }
    return params;
}

using ShapeCase = std::tuple<Shape, double, std::uint64_t>;

class StagesOnSyntheticShapes : public ::testing::TestWithParam<ShapeCase>
{
};

TEST_P(StagesOnSyntheticShapes, EveryStageKeepsAValidUnflippedMesh)
{
    const auto [shape, noise, seed] = GetParam();
    const auto b = synth::make_building(
        {.shape = shape, .edge_length_m = 0.7, .noise_ratio = noise, .seed = seed});
    Mesh mesh = b.noisy;
    ASSERT_EQ(stage_problem(mesh), "") << "input";

    auto filtered = filter(mesh);
    ASSERT_TRUE(filtered.ok()) << filtered.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after filter";
    EXPECT_EQ(flipped_against_same_faces(mesh, b.clean), 0U) << "after filter";

    auto structure = segment(mesh, filtered->face_normals);
    ASSERT_TRUE(structure.ok()) << structure.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after segment";
    EXPECT_EQ(flipped_against_same_faces(mesh, b.clean), 0U) << "after segment";

    CollapseParams cp = collapse_params_for(shape, b.planes.size());
    if (std::getenv("NOSNAP")) cp.snap_to_planes = false;
    std::printf("DBG faces in %zu\n", mesh.n_faces());
    auto collapsed = collapse(mesh, *structure, cp);
    std::printf("DBG faces out %zu\n", mesh.n_faces());
    ASSERT_TRUE(collapsed.ok()) << collapsed.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after collapse";
    EXPECT_LT(mesh.n_vertices(), b.noisy.n_vertices());
    EXPECT_EQ(flipped_against_nearest(mesh, b.clean, 0.5 * b.mean_edge_length_m), 0U)
        << "after collapse";
}

INSTANTIATE_TEST_SUITE_P(
    ShapesNoisesSeeds, StagesOnSyntheticShapes,
    ::testing::Combine(::testing::Values(Shape::plane, Shape::flat, Shape::gable, Shape::hip,
                                         Shape::l_shape, Shape::dormers, Shape::tower, Shape::dome,
                                         Shape::block, Shape::torus),
                       ::testing::Values(0.0, 0.15, 0.3),
                       ::testing::Values(std::uint64_t{1}, std::uint64_t{7})),
    [](const auto& param_info)
    {
        // std::get, not a structured binding: its commas would split the macro's arguments.
        return std::string(synth::to_string(std::get<0>(param_info.param))) + "_noise" +
               std::to_string(static_cast<int>(std::get<1>(param_info.param) * 100)) + "_seed" +
               std::to_string(std::get<2>(param_info.param));
    });

class StagesOnRealMeshes : public ::testing::TestWithParam<const char*>
{
};

// Reconstructions have clutter, holes, slivers and many components. Filter and segment must not
// turn a face over against its input neighbourhood; the collapse (to a tenth of the vertices) must leave no face
// that disagrees with every input face near it.
TEST_P(StagesOnRealMeshes, EveryStageKeepsAValidUnflippedMesh)
{
    const std::filesystem::path path = std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / GetParam();
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << path << " not present";
    }
    auto loaded = read_mesh(path);
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const Mesh input = loaded->mesh;
    Mesh mesh = loaded->mesh;

    auto filtered = filter(mesh);
    ASSERT_TRUE(filtered.ok()) << filtered.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after filter";
    EXPECT_EQ(flipped_against_regions(mesh, input), 0U) << "after filter";

    const Mesh before_segment = mesh;
    auto structure = segment(mesh, filtered->face_normals);
    ASSERT_TRUE(structure.ok()) << structure.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after segment";
    EXPECT_EQ(flipped_against_regions(mesh, before_segment), 0U) << "after segment";

    CollapseParams params;
    params.target_ratio = 0.1;
    auto collapsed = collapse(mesh, *structure, params);
    ASSERT_TRUE(collapsed.ok()) << collapsed.status.detail;
    EXPECT_EQ(stage_problem(mesh), "") << "after collapse";
    EXPECT_EQ(flipped_against_nearest(mesh, input, 0.5 * mean_edge_length(input)), 0U)
        << "after collapse";
}

INSTANTIATE_TEST_SUITE_P(SharedData, StagesOnRealMeshes,
                         ::testing::Values("a_real_meshes/easy3d/building.off",
                                           "a_real_meshes/cgal/b9_mesh.off",
                                           "a_real_meshes/sum_helsinki/tiny_test_c.ply"),
                         [](const auto& param_info)
                         {
                             const std::string name =
                                 std::filesystem::path(param_info.param).stem().string();
                             std::string id;
                             for (char c : name)
                             {
                                 id += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                             }
                             return id;
                         });

}  // namespace
}  // namespace citylod
