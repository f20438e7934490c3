#include "citylod/core/collapse.h"

#include <array>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "citylod/core/metrics.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

#include "mesh_checks.h"
#include "synth_cases.h"

namespace citylod
{
namespace
{

using synth::Shape;
using testing::plane_with_hole;
using testing::SurfaceDistance;
using testing::truth_planes_present;

// Each true plane is still present when some output faces lie on it: their normals within 5 degrees
// and their centroids within half a mean edge of it, covering at least a quarter of its area.
std::size_t planes_present(const Mesh& mesh, const synth::SyntheticBuilding& truth)
{
    std::size_t present = 0;
    for (const auto& plane : truth.planes)
    {
        double area = 0.0;
        for (auto f : mesh.faces())
        {
            const Vec3d n = mesh.calc_face_normal(f);
            const Vec3d c = mesh.calc_face_centroid(f);
            if (OpenMesh::dot(n, plane.plane.normal) > std::cos(5.0 * std::numbers::pi / 180.0) &&
                std::abs(plane.plane.signed_distance(c)) < 0.5 * truth.mean_edge_length_m)
            {
                area += mesh.calc_face_area(f);
            }
        }
        present += area >= 0.25 * plane.area_m2 ? 1U : 0U;
    }
    return present;
}

double mean_symmetric_error(const Mesh& result, const Mesh& truth)
{
    const SurfaceDistance to_truth(truth);
    const SurfaceDistance to_result(result);
    double sum_a = 0.0;
    const auto samples_a = testing::surface_samples(result);
    for (const Vec3d& p : samples_a)
    {
        sum_a += to_truth(p);
    }
    double sum_b = 0.0;
    const auto samples_b = testing::surface_samples(truth, 1);
    for (const Vec3d& p : samples_b)
    {
        sum_b += to_result(p);
    }
    return 0.5 * (sum_a / static_cast<double>(samples_a.size()) +
                  sum_b / static_cast<double>(samples_b.size()));
}

TEST(Simplify, NoisyGableHouseToTwicePlanesKeepsEveryPlane)
{
    const auto house =
        synth::make_building({.shape = Shape::gable, .edge_length_m = 0.6, .noise_ratio = 0.2});
    Mesh mesh = house.noisy;
    const auto report = simplify(mesh);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->planes, house.planes.size());
    EXPECT_LE(mesh.n_vertices(), 2 * house.planes.size() + 8);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_EQ(planes_present(mesh, house), house.planes.size());
    const SurfaceDistance to_truth(house.clean);
    for (auto v : mesh.vertices())
    {
        EXPECT_LT(to_truth(mesh.point(v)), 0.5 * house.mean_edge_length_m) << "vertex " << v.idx();
    }
    EXPECT_GT(testing::signed_volume(mesh), 0.9 * testing::signed_volume(house.clean));
}

TEST(Simplify, HierarchicalQuadricBeatsGarlandHeckbert)
{
    // The paper's central claim (Table 3, Fig. 14) on its own engine: same filtering, same target.
    const auto house =
        synth::make_building({.shape = Shape::hip, .edge_length_m = 0.6, .noise_ratio = 0.2});
    Mesh ours = house.noisy;
    Mesh gh = house.noisy;
    const auto a = simplify(ours);
    ASSERT_TRUE(a.ok());
    SimplifyParams gh_params;
    gh_params.collapse.metric = QuadricMetric::garland_heckbert;
    gh_params.collapse.target_vertices = a->collapse.target_vertices;
    const auto b = simplify(gh, gh_params);
    ASSERT_TRUE(b.ok());
    EXPECT_LE(ours.n_vertices(), gh.n_vertices() + 2);
    const double error_ours = mean_symmetric_error(ours, house.clean);
    const double error_gh = mean_symmetric_error(gh, house.clean);
    EXPECT_LT(error_ours, error_gh) << "ours " << error_ours << " m, gh " << error_gh << " m";
}

TEST(Simplify, VertexTargetIsAnUpperBound)
{
    const auto house =
        synth::make_building({.shape = Shape::l_shape, .edge_length_m = 0.6, .noise_ratio = 0.1});
    for (std::size_t target : {400U, 120U, 40U})
    {
        Mesh mesh = house.noisy;
        SimplifyParams params;
        params.collapse.target_vertices = target;
        const auto report = simplify(mesh, params);
        ASSERT_TRUE(report.ok());
        EXPECT_LE(mesh.n_vertices(), target);
        EXPECT_EQ(testing::validity_problem(mesh), "");
    }
}

TEST(Simplify, LodChainIsTakenInOnePassFromFineToCoarse)
{
    const auto house =
        synth::make_building({.shape = Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.1});
    Mesh mesh = house.noisy;
    std::vector<LodTarget> lods;
    std::string error;
    ASSERT_TRUE(parse_lod_targets("0.5,0.1,auto", lods, error)) << error;
    const auto report = simplify(mesh, {}, lods);
    ASSERT_TRUE(report.ok());
    ASSERT_EQ(report->collapse.lods.size(), 3U);
    const std::size_t n = house.noisy.n_vertices();
    EXPECT_LE(report->collapse.lods[0].mesh.n_vertices(), (n + 1) / 2);
    EXPECT_LE(report->collapse.lods[1].mesh.n_vertices(), (n + 9) / 10);
    EXPECT_GT(report->collapse.lods[0].mesh.n_vertices(),
              report->collapse.lods[1].mesh.n_vertices());
    EXPECT_GE(report->collapse.lods[1].mesh.n_vertices(),
              report->collapse.lods[2].mesh.n_vertices());
    for (const auto& lod : report->collapse.lods)
    {
        EXPECT_TRUE(lod.reached);
        EXPECT_EQ(lod.face_region.size(), lod.mesh.n_faces());
        EXPECT_EQ(testing::validity_problem(lod.mesh), "");
    }
    EXPECT_EQ(mesh.n_vertices(), report->collapse.lods[2].mesh.n_vertices());
}

TEST(Simplify, ParseLodTargetsRejectsGarbage)
{
    std::vector<LodTarget> lods;
    std::string error;
    EXPECT_FALSE(parse_lod_targets("0.5,,auto", lods, error));
    EXPECT_FALSE(parse_lod_targets("-1", lods, error));
    EXPECT_FALSE(parse_lod_targets("12.5", lods, error));
    EXPECT_FALSE(parse_lod_targets("fine", lods, error));
    ASSERT_TRUE(parse_lod_targets("300,0.25", lods, error));
    EXPECT_EQ(lods[0].kind, LodTarget::Kind::vertices);
    EXPECT_EQ(lods[1].kind, LodTarget::Kind::ratio);
}

TEST(Collapse, HolesStayAndLockedBorderDoesNotMove)
{
    Mesh mesh = plane_with_hole(0.4);
    ASSERT_EQ(testing::boundary_loop_count(mesh), 2U);
    const std::vector<Vec3d> border_before = testing::sorted_border_points(mesh);
    SimplifyParams params;
    params.collapse.lock_boundary = true;
    params.collapse.target_ratio = 0.05;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok());
    EXPECT_EQ(testing::boundary_loop_count(mesh), 2U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_EQ(testing::border_moved(border_before, mesh, 1e-6), "");
    EXPECT_LT(mesh.n_vertices(), border_before.size() + 40);
}

TEST(Collapse, HoleKeepsItsShapeWithoutLocking)
{
    Mesh mesh = plane_with_hole(0.4);
    SimplifyParams params;
    params.collapse.target_ratio = 0.1;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok());
    EXPECT_EQ(testing::boundary_loop_count(mesh), 2U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    // Border quadrics keep the border vertices on the original outline.
    for (auto v : mesh.vertices())
    {
        if (!mesh.is_boundary(v))
        {
            continue;
        }
        const Vec3d p = mesh.point(v);
        const double to_square =
            std::min({std::abs(p[0]), std::abs(p[0] - 10), std::abs(p[1]), std::abs(p[1] - 10)});
        const double to_hole = std::abs((p - Vec3d(5, 5, 0)).norm() - 2.0);
        EXPECT_LT(std::min(to_square, to_hole), 0.3) << p;
    }
}

TEST(Collapse, ResultDoesNotDependOnThreadCount)
{
    const auto house =
        synth::make_building({.shape = Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.3});
    Mesh one = house.noisy;
    Mesh two = house.noisy;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        ASSERT_TRUE(simplify(one).ok());
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        ASSERT_TRUE(simplify(two).ok());
    }
    ASSERT_EQ(one.n_vertices(), two.n_vertices());
    ASSERT_EQ(one.n_faces(), two.n_faces());
    for (auto v : one.vertices())
    {
        EXPECT_EQ(one.point(v), two.point(v));
    }
}

// Every edge of a tetrahedron has the opposite edge in the links of both its ends: no collapse
// keeps it a manifold (each would leave two back-to-back faces), so it stays whole whatever the
// target.
TEST(Collapse, TetrahedronIsNotFlattenedIntoTwoBackToBackFaces)
{
    Mesh mesh;
    const std::array corners = {mesh.add_vertex(Vec3d(0, 0, 0)), mesh.add_vertex(Vec3d(4, 0, 0)),
                                mesh.add_vertex(Vec3d(0, 4, 0)), mesh.add_vertex(Vec3d(0, 0, 4))};
    mesh.add_face(corners[0], corners[2], corners[1]);
    mesh.add_face(corners[0], corners[1], corners[3]);
    mesh.add_face(corners[0], corners[3], corners[2]);
    mesh.add_face(corners[1], corners[2], corners[3]);
    mesh.update_normals();
    Structure structure;
    structure.face_region.assign(mesh.n_faces(), -1);
    CollapseParams params;
    params.target_vertices = 3;
    params.max_normal_change_deg = 180.0;
    params.min_triangle_quality = 0.0;
    const auto report = collapse(mesh, structure, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(mesh.n_vertices(), 4U);
    EXPECT_EQ(mesh.n_faces(), 4U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
}

TEST(Collapse, RejectsMismatchedStructureAndBadParams)
{
    Mesh mesh = synth::make_building({.shape = Shape::flat, .edge_length_m = 1.0}).clean;
    Structure structure;
    EXPECT_EQ(collapse(mesh, structure).status.code, Errc::bad_params);
    structure.face_region.assign(mesh.n_faces(), -1);
    CollapseParams params;
    params.target_ratio = 2.0;
    EXPECT_EQ(collapse(mesh, structure, params).status.code, Errc::bad_params);
    const std::vector<std::uint8_t> locks(3, 1);
    EXPECT_EQ(collapse(mesh, structure, {}, locks).status.code, Errc::bad_params);
}

class SimplifyShapes : public ::testing::TestWithParam<Shape>
{
};

// The truth of the block (four touching houses on a ground sheet with an open border) needs
// exactly 2 x planes vertices: at that budget every plane and every corner must stay.
void expect_block_keeps_its_corners_at_twice_the_planes(double noise, std::uint64_t seed)
{
    const auto b = synth::make_building(
        {.shape = Shape::block, .edge_length_m = 0.4, .noise_ratio = noise, .seed = seed});
    Mesh mesh = b.noisy;
    SimplifyParams params;
    params.collapse.target_vertices = 2 * b.planes.size();
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    const std::string label = "noise " + std::to_string(noise) + " seed " + std::to_string(seed);
    EXPECT_EQ(testing::validity_problem(mesh), "") << label;
    EXPECT_EQ(mesh.n_vertices(), 2 * b.planes.size()) << label;
    EXPECT_EQ(truth_planes_present(b, mesh), b.planes.size()) << label;
    const auto error = measure_surface_error(b.clean, mesh);
    ASSERT_TRUE(error.ok()) << error.status.detail;
    EXPECT_LT(error->hausdorff, 2.0 * b.mean_edge_length_m) << label;
    EXPECT_LT(error->mean_symmetric, 0.05 * b.mean_edge_length_m) << label;
}

// Refused edges that their neighbours' collapses made valid again used to wait for the heap to
// run dry while corner cuts of 3.5-4 m went first: three of the ground's four corners were lost
// (Hausdorff 7 m, 8-11 of 12 planes).
TEST(SimplifyBlock, TwiceThePlanesKeepsEveryPlaneAndTheGroundCorners)
{
    for (const std::uint64_t seed : {1U, 2U})
    {
        expect_block_keeps_its_corners_at_twice_the_planes(0.1, seed);
    }
}

// At 20% noise the collapse used to get stuck on thin fans at the walls' feet (a vertex whose
// removal would leave a straight triangle along the foot line) and ate ground corners instead:
// 5-11 of 12 planes, mean error 0.2-0.5 m. Flipping the fan's far edge inside the ground region
// unblocks it (CollapseEngine::flip_blocking_edge).
TEST(SimplifyBlock, AtTwentyPercentNoiseTheDefaultTargetKeepsEveryPlane)
{
    for (const std::uint64_t seed : {1U, 7U})
    {
        const auto b = synth::make_building(
            {.shape = Shape::block, .edge_length_m = 0.4, .noise_ratio = 0.2, .seed = seed});
        Mesh mesh = b.noisy;
        const auto report = simplify(mesh);
        ASSERT_TRUE(report.ok()) << report.status.detail;
        EXPECT_GT(report->collapse.blocking_flips, 0U) << "seed " << seed;
        EXPECT_EQ(testing::validity_problem(mesh), "");
        EXPECT_LE(mesh.n_vertices(), 2 * report->planes) << "seed " << seed;
        EXPECT_EQ(truth_planes_present(b, mesh), b.planes.size()) << "seed " << seed;
        EXPECT_LT(mean_symmetric_error(mesh, b.clean), 0.1 * b.mean_edge_length_m)
            << "seed " << seed;
    }
}

// The peer benchmark's block at 20% and 30% noise (seed 1) used to lose a ground corner at exactly
// 2 x planes (Hausdorff 7 m, ratios 5.1 and 7.4 to CGAL's Lindstrom-Turk). Two vertices were stuck:
// one in the middle of the ground's straight border, pinned by border planes taken across its
// noisy faces (now across its region's plane, CollapseEngine::accumulate_quadrics), and one on a
// wall's foot line fanned to a roof step's corners, where any slide along the line turned a face
// over (now unblocked by a flip inside the wall, CollapseEngine::flip_for_collapse).
TEST(SimplifyBlock, TwiceThePlanesKeepsTheGroundCornersUnderHeavyNoise)
{
    for (const double noise : {0.2, 0.3})
    {
        expect_block_keeps_its_corners_at_twice_the_planes(noise, 1);
    }
}

// A round tower is segmented into a dozen wall facets. Down to the bench's budget of 8 vertices
// (2 x its 2 true planes, floor 4) the loop used to run dry with vertices stuck on the facets'
// contour lines (caps along a line, corner clusters of folded faces): it ended at 51 vertices at
// 10% noise, and elsewhere spent the budget on them, 6.6-13.7% of the diagonal off and both planes
// lost (docs/collapse.md, "When the loop gets stuck").
void expect_tower_reaches_eight_vertices(double noise)
{
    const auto b = synth::make_building(
        {.shape = Shape::tower, .edge_length_m = 0.4, .noise_ratio = noise, .seed = 1});
    Mesh mesh = b.noisy;
    SimplifyParams params;
    params.collapse.target_vertices = 8;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_GT(report->collapse.unstuck_collapses, 0U) << "noise " << noise;
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_EQ(mesh.n_vertices(), 8U) << "noise " << noise;
    EXPECT_EQ(truth_planes_present(b, mesh), b.planes.size()) << "noise " << noise;
    const auto error = measure_surface_error(b.clean, mesh);
    ASSERT_TRUE(error.ok()) << error.status.detail;
    EXPECT_LT(error->mean_symmetric, 0.025 * error->bbox_diagonal) << "noise " << noise;
}

TEST(SimplifyTower, AnExplicitTargetIsReachedWithBothPlanes)
{
    expect_tower_reaches_eight_vertices(0.0);
}

TEST(SimplifyTower, AnExplicitTargetIsReachedWithBothPlanesUnderNoise)
{
    expect_tower_reaches_eight_vertices(0.1);
    expect_tower_reaches_eight_vertices(0.2);
}

TEST_P(SimplifyShapes, OutputIsValidAndCloseToTheTruth)
{
    const auto b =
        synth::make_building({.shape = GetParam(), .edge_length_m = 0.6, .noise_ratio = 0.2});
    Mesh mesh = b.noisy;
    SimplifyParams params;
    params.collapse.target_ratio =
        GetParam() == Shape::torus || GetParam() == Shape::dome ? 0.1 : 0.0;
    if (GetParam() == Shape::block)
    {
        // The block's truth needs exactly 2 x planes vertices, so at this coarse edge and 20% noise
        // one fold the filter leaves at a wall's foot costs a ground corner (docs/collapse.md);
        // 4 x planes leaves room for it.
        params.collapse.target_vertices = 4 * b.planes.size();
    }
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_LT(mesh.n_vertices(), b.noisy.n_vertices() / 5);
    const double error = mean_symmetric_error(mesh, b.clean);
    EXPECT_LT(error, 0.5 * b.mean_edge_length_m) << to_string(GetParam());
}

INSTANTIATE_TEST_SUITE_P(Shapes, SimplifyShapes,
                         ::testing::Values(Shape::flat, Shape::gable, Shape::hip, Shape::l_shape,
                                           Shape::dormers, Shape::tower, Shape::dome, Shape::block,
                                           Shape::torus),
                         [](const auto& param_info)
                         { return std::string(synth::to_string(param_info.param)); });

}  // namespace
}  // namespace citylod
