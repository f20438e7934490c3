// Geometry robustness of the three stages, checked after each one on every synthetic shape at
// several noise levels and seeds (the other tests use one noise level and seed per shape and check
// the final mesh only) and on the real reconstructions of the shared data set:
// - EveryStageKeepsAValidMesh: no NaN, no degenerate face, no non-manifold vertex or edge;
// - OutputTurnsNoFaceOverBeyondTheKnownFolds: the core's output (simplify's mesh and its LOD
//   snapshots; the mesh collapse leaves on the real meshes) has no face turned by more than 90
//   degrees against the reference surface around it, except the folds of a table of known cases,
//   which may not grow: the collapse removes the faces still turned over when it ends
//   (CollapseParams::remove_turned_faces, core/src/collapse_engine_repair.cpp), within its largest
//   quadric error or, for folds, by the collapse or edge flip that moves the surface least (by
//   half a mean edge at most). Left: 2 faces in the final outputs of 2 cases (the tower at 30%
//   noise and b9_mesh) and 2 in the half-way LODs of 2 cases, whose every removal would move the
//   surface further, turn or flatten another face, or fail the link condition, or which lean less
//   than the limit off their region's plane;
// - FinalOutputsAtTheBenchmarkBudgets: the same count on simplify's output at the peer benchmark's
//   resolution and budgets (2 and 4 x planes): none;
// - DISABLED_FilterAndSegmentTurnNoFaceOver: the same for the intermediate meshes of filter and
//   segment. Not guaranteed: the filter's fold guard keeps eq. (5) from turning a face over
//   against the input's surface in one step, but faces where creases meet (dormers, the tower's
//   rim, the block's party walls) still end turned over against the truth from 15% noise on, and
//   segment keeps some of them; the collapse removes most of them.
// Counts per case in docs/reliability.md. Run the disabled one with
// --gtest_also_run_disabled_tests.
//
// The flip reference: for filter and segment, which keep the connectivity, the same face of the
// clean truth (synthetic) or the face's vertex neighbourhood in the input (real meshes, where a
// noise spike smoothed away is no flip); for the collapse, the reference faces closest to the
// face's centroid.

#include <algorithm>
#include <array>
#include <cmath>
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
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

#include "../../../core/src/detail/triangle_bvh.h"
#include "mesh_checks.h"
#include "real_meshes.h"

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
        flipped += OpenMesh::dot(geometric_normal(mesh, f), geometric_normal(reference, f)) < 0.0
                       ? 1U
                       : 0U;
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
    const auto triangles = testing::triangles_of(reference);
    const detail::TriangleBvh bvh(triangles);
    std::size_t flipped = 0;
    for (auto f : mesh.faces())
    {
        const Vec3d centroid = mesh.calc_face_centroid(f);
        const Vec3d normal = geometric_normal(mesh, f);
        const double closest = std::sqrt(bvh.closest(centroid).distance_squared);
        double best = -1.0;
        for (std::uint32_t t : bvh.within(centroid, closest + slack))
        {
            // Only the sign counts, so the reference face's normal needs no normalising.
            const auto& [a, b, c] = triangles[t];
            best = std::max(best, OpenMesh::dot(normal, OpenMesh::cross(b - a, c - a)));
        }
        flipped += best < 0.0 ? 1U : 0U;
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

// The test name suffix, e.g. tower_noise30_seed1.
std::string case_name(const ShapeCase& c)
{
    return std::string(synth::to_string(std::get<0>(c))) + "_noise" +
           std::to_string(static_cast<int>(std::get<1>(c) * 100)) + "_seed" +
           std::to_string(std::get<2>(c));
}

class StagesOnSyntheticShapes : public ::testing::TestWithParam<ShapeCase>
{
};

// The stages run one after the other on one mesh, with a callback after each.
template <class AfterStage>
void run_stages(const synth::SyntheticBuilding& b, Shape shape, AfterStage&& after_stage)
{
    Mesh mesh = b.noisy;
    auto filtered = filter(mesh);
    ASSERT_TRUE(filtered.ok()) << filtered.status.detail;
    after_stage("filter", mesh);
    auto structure = segment(mesh, filtered->face_normals);
    ASSERT_TRUE(structure.ok()) << structure.status.detail;
    after_stage("segment", mesh);
    auto collapsed = collapse(mesh, *structure, collapse_params_for(shape, b.planes.size()));
    ASSERT_TRUE(collapsed.ok()) << collapsed.status.detail;
    EXPECT_LT(mesh.n_vertices(), b.noisy.n_vertices());
    after_stage("collapse", mesh);
}

synth::SyntheticBuilding building_for(const ShapeCase& c)
{
    return synth::make_building({.shape = std::get<0>(c),
                                 .edge_length_m = 0.8,
                                 .noise_ratio = std::get<1>(c),
                                 .seed = std::get<2>(c)});
}

TEST_P(StagesOnSyntheticShapes, EveryStageKeepsAValidMesh)
{
    const auto b = building_for(GetParam());
    ASSERT_EQ(stage_problem(b.noisy), "") << "input";
    run_stages(b, std::get<0>(GetParam()),
               [](const char* stage, const Mesh& mesh)
               { EXPECT_EQ(stage_problem(mesh), "") << "after " << stage; });
}

// The intermediate meshes: not guaranteed (see the top of the file).
TEST_P(StagesOnSyntheticShapes, DISABLED_FilterAndSegmentTurnNoFaceOver)
{
    const auto b = building_for(GetParam());
    run_stages(b, std::get<0>(GetParam()),
               [&b](const std::string& stage, const Mesh& mesh)
               {
                   if (stage != "collapse")
                   {
                       EXPECT_EQ(flipped_against_same_faces(mesh, b.clean), 0U)
                           << "after " << stage << " (" << mesh.n_faces() << " faces)";
                   }
               });
}

// Folds the collapse cannot remove yet (see the top of the file), per case: faces turned over in
// the final output and in the half-way LOD, as counted with GCC 12 -O2. Any other case must have
// none, and these no more.
struct KnownTurned
{
    std::size_t final_output = 0;
    std::size_t half_way = 0;
};

const std::map<std::string, KnownTurned>& known_turned_faces()
{
    static const std::map<std::string, KnownTurned> known = {{"dormers_noise30_seed7", {0, 1}},
                                                             {"tower_noise30_seed1", {1, 1}}};
    return known;
}

// Through simplify with an LOD half-way to the target: its mesh is the collapse's output, and the
// snapshots are outputs too.
TEST_P(StagesOnSyntheticShapes, OutputTurnsNoFaceOverBeyondTheKnownFolds)
{
    const auto b = building_for(GetParam());
    const double slack = 0.5 * b.mean_edge_length_m;
    const Shape shape = std::get<0>(GetParam());
    SimplifyParams params;
    params.collapse = collapse_params_for(shape, b.planes.size());
    const LodTarget last = params.collapse.target_ratio > 0.0
                               ? LodTarget{LodTarget::Kind::ratio, params.collapse.target_ratio}
                           : params.collapse.target_vertices > 0
                               ? LodTarget{LodTarget::Kind::vertices,
                                           static_cast<double>(params.collapse.target_vertices)}
                               : LodTarget{LodTarget::Kind::automatic, 0.0};
    const LodTarget lods[] = {{LodTarget::Kind::ratio, 0.5}, last};
    Mesh mesh = b.noisy;
    auto simplified = simplify(mesh, params, lods);
    ASSERT_TRUE(simplified.ok()) << simplified.status.detail;
    ASSERT_EQ(simplified->collapse.lods.size(), 2U);
    const auto known = known_turned_faces().find(case_name(GetParam()));
    const KnownTurned allowed = known == known_turned_faces().end() ? KnownTurned{} : known->second;
    const std::size_t final_output = flipped_against_nearest(mesh, b.clean, slack);
    EXPECT_LE(final_output, allowed.final_output) << "output (" << mesh.n_faces() << " faces)";
    EXPECT_EQ(flipped_against_nearest(simplified->collapse.lods[1].mesh, b.clean, slack),
              final_output)
        << "the LOD at the target is the output";
    const Mesh& half_way = simplified->collapse.lods[0].mesh;
    EXPECT_LE(flipped_against_nearest(half_way, b.clean, slack), allowed.half_way)
        << "half-way LOD (" << half_way.n_faces() << " faces)";
}

INSTANTIATE_TEST_SUITE_P(
    ShapesNoisesSeeds, StagesOnSyntheticShapes,
    ::testing::Combine(::testing::Values(Shape::plane, Shape::flat, Shape::gable, Shape::hip,
                                         Shape::l_shape, Shape::dormers, Shape::tower, Shape::dome,
                                         Shape::block, Shape::torus),
                       ::testing::Values(0.0, 0.15, 0.3),
                       ::testing::Values(std::uint64_t{1}, std::uint64_t{7})),
    [](const auto& param_info) { return case_name(param_info.param); });

// The peer benchmark's and the shape survey's resolution (0.4 m edges, the generator's default) at
// its budgets, 2 and 4 x the true planes: the budget the paper's default targets, where faces are
// metres wide. The 0.8 m edges above do not make the folds these do (docs/reliability.md).
using BudgetCase = std::tuple<Shape, double, std::uint64_t, std::size_t>;

std::string budget_case_name(const BudgetCase& c)
{
    return case_name({std::get<0>(c), std::get<1>(c), std::get<2>(c)}) + "_x" +
           std::to_string(std::get<3>(c));
}

class FinalOutputsAtTheBenchmarkBudgets : public ::testing::TestWithParam<BudgetCase>
{
};

TEST_P(FinalOutputsAtTheBenchmarkBudgets, TurnNoFaceOver)
{
    const auto& [shape, noise, seed, times] = GetParam();
    const auto b = synth::make_building({.shape = shape, .noise_ratio = noise, .seed = seed});
    SimplifyParams params;
    params.collapse.target_vertices = std::max<std::size_t>(times * b.planes.size(), 8);
    Mesh mesh = b.noisy;
    auto simplified = simplify(mesh, params);
    ASSERT_TRUE(simplified.ok()) << simplified.status.detail;
    ASSERT_EQ(stage_problem(mesh), "");
    EXPECT_EQ(flipped_against_nearest(mesh, b.clean, 0.5 * b.mean_edge_length_m), 0U)
        << mesh.n_vertices() << " vertices, " << mesh.n_faces() << " faces";
}

INSTANTIATE_TEST_SUITE_P(
    ShapesNoisesSeedsBudgets, FinalOutputsAtTheBenchmarkBudgets,
    ::testing::Combine(::testing::Values(Shape::flat, Shape::gable, Shape::hip, Shape::l_shape,
                                         Shape::dormers, Shape::tower, Shape::dome, Shape::block),
                       ::testing::Values(0.1, 0.2, 0.3),
                       ::testing::Values(std::uint64_t{1}, std::uint64_t{7}),
                       ::testing::Values(std::size_t{2}, std::size_t{4})),
    [](const auto& param_info) { return budget_case_name(param_info.param); });

class StagesOnRealMeshes : public ::testing::TestWithParam<const char*>
{
};

// Reconstructions have clutter, holes, slivers and many components; the collapse goes down to a
// tenth of the vertices.
template <class AfterStage>
void run_stages_on_file(const char* file, AfterStage&& after_stage)
{
    const std::filesystem::path path = std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / file;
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
    after_stage("filter", input, mesh);
    const Mesh filtered_mesh = mesh;
    auto structure = segment(mesh, filtered->face_normals);
    ASSERT_TRUE(structure.ok()) << structure.status.detail;
    after_stage("segment", filtered_mesh, mesh);
    CollapseParams params;
    params.target_ratio = 0.1;
    auto collapsed = collapse(mesh, *structure, params);
    ASSERT_TRUE(collapsed.ok()) << collapsed.status.detail;
    after_stage("collapse", input, mesh);
}

TEST_P(StagesOnRealMeshes, EveryStageKeepsAValidMesh)
{
    run_stages_on_file(GetParam(), [](const char* stage, const Mesh& /*before*/, const Mesh& mesh)
                       { EXPECT_EQ(stage_problem(mesh), "") << "after " << stage; });
}

// The collapse must leave no face that disagrees with every input face near it, beyond the folds
// it cannot remove yet (see the top of the file): no more than their known count.
TEST_P(StagesOnRealMeshes, OutputTurnsNoFaceOverBeyondTheKnownFolds)
{
    static const std::map<std::string, std::size_t> known = {{"b9_mesh", 1}};
    const std::string stem = std::filesystem::path(GetParam()).stem().string();
    const std::size_t allowed = known.contains(stem) ? known.at(stem) : 0U;
    run_stages_on_file(
        GetParam(),
        [allowed](const std::string& stage, const Mesh& before, const Mesh& mesh)
        {
            if (stage == "collapse")
            {
                EXPECT_LE(flipped_against_nearest(mesh, before, 0.5 * mean_edge_length(before)),
                          allowed)
                    << "after collapse (" << mesh.n_faces() << " faces)";
            }
        });
}

// Filter and segment should not turn a face over against its neighbourhood before the stage: not
// guaranteed (see the top of the file).
TEST_P(StagesOnRealMeshes, DISABLED_FilterAndSegmentTurnNoFaceOver)
{
    run_stages_on_file(GetParam(),
                       [](const std::string& stage, const Mesh& before, const Mesh& mesh)
                       {
                           if (stage != "collapse")
                           {
                               EXPECT_EQ(flipped_against_regions(mesh, before), 0U)
                                   << "after " << stage << " (" << mesh.n_faces() << " faces)";
                           }
                       });
}

INSTANTIATE_TEST_SUITE_P(SharedData, StagesOnRealMeshes, ::testing::ValuesIn(testing::kRealMeshes),
                         [](const auto& param_info)
                         { return testing::real_mesh_test_name(param_info.param); });

}  // namespace
}  // namespace citylod
