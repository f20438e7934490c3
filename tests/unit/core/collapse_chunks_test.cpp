// The collapse of a large mesh in chunks (CollapseParams::chunk_faces), on meshes made large
// relative to a small chunk size so that the tests stay fast: the chunks join into a valid mesh
// that keeps its planes, borders, locks and LOD targets, as close to the truth as the collapse
// of the whole mesh, with the same result on any number of threads.

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "citylod/core/collapse.h"
#include "citylod/core/metrics.h"
#include "citylod/core/segment.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

#include "mesh_checks.h"
#include "synth_cases.h"

namespace citylod
{
namespace
{

using synth::Shape;
using testing::truth_planes_present;

constexpr std::size_t kChunkFaces = 4096;

// The block of touching houses at 0.5 m edges: 41,470 faces, cut into 10 chunks.
synth::SyntheticBuilding noisy_block(std::uint64_t seed)
{
    return synth::make_building(
        {.shape = Shape::block, .edge_length_m = 0.5, .noise_ratio = 0.1, .seed = seed});
}

TEST(CollapseChunks, TheJoinedMeshIsValidAndAsCloseToTheTruthAsTheWholeCollapse)
{
    for (const std::uint64_t seed : {1U, 2U})
    {
        const auto b = noisy_block(seed);
        SimplifyParams params;
        params.collapse.target_vertices = 4 * b.planes.size();
        params.collapse.chunk_faces = kChunkFaces;
        Mesh chunked = b.noisy;
        const auto report = simplify(chunked, params);
        ASSERT_TRUE(report.ok()) << report.status.detail;
        // Most of the work happens in the chunks.
        EXPECT_GE(report->collapse.chunks, 8U) << "seed " << seed;
        EXPECT_GT(report->collapse.chunk_collapses, report->collapse.collapses / 2)
            << "seed " << seed;
        EXPECT_EQ(testing::validity_problem(chunked), "") << "seed " << seed;
        EXPECT_LE(chunked.n_vertices(), params.collapse.target_vertices) << "seed " << seed;
        EXPECT_EQ(truth_planes_present(b, chunked), b.planes.size()) << "seed " << seed;

        params.collapse.chunk_faces = 0;
        Mesh whole = b.noisy;
        const auto whole_report = simplify(whole, params);
        ASSERT_TRUE(whole_report.ok()) << whole_report.status.detail;
        EXPECT_EQ(whole_report->collapse.chunks, 0U);
        const auto chunked_error = measure_surface_error(b.clean, chunked);
        const auto whole_error = measure_surface_error(b.clean, whole);
        ASSERT_TRUE(chunked_error.ok() && whole_error.ok());
        EXPECT_LT(chunked_error->mean_symmetric, 0.05 * b.mean_edge_length_m) << "seed " << seed;
        EXPECT_LT(chunked_error->hausdorff, 2.0 * b.mean_edge_length_m) << "seed " << seed;
        EXPECT_LT(chunked_error->mean_symmetric, 1.5 * whole_error->mean_symmetric)
            << "seed " << seed;
    }
}

TEST(CollapseChunks, SmallerMeshesAreCollapsedWhole)
{
    const auto b = synth::make_building({.shape = Shape::block, .edge_length_m = 1.0});
    SimplifyParams params;
    params.collapse.chunk_faces = b.noisy.n_faces() / 4 + 1;
    Mesh mesh = b.noisy;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->collapse.chunks, 0U);
    EXPECT_EQ(report->collapse.chunk_collapses, 0U);
}

// The cut depends on the mesh alone and each chunk is collapsed by one thread: the same bits on
// one thread and on two.
TEST(CollapseChunks, ResultDoesNotDependOnThreadCount)
{
    const auto b = noisy_block(3);
    SimplifyParams params;
    params.collapse.target_ratio = 0.01;
    params.collapse.chunk_faces = kChunkFaces;
    Mesh one = b.noisy;
    Mesh two = b.noisy;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        const auto report = simplify(one, params);
        ASSERT_TRUE(report.ok()) << report.status.detail;
        ASSERT_GT(report->collapse.chunks, 0U);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        ASSERT_TRUE(simplify(two, params).ok());
    }
    ASSERT_EQ(one.n_vertices(), two.n_vertices());
    ASSERT_EQ(one.n_faces(), two.n_faces());
    for (auto v : one.vertices())
    {
        EXPECT_EQ(one.point(v), two.point(v));
    }
    for (auto f : one.faces())
    {
        const auto a = one.fv_range(f).to_vector();
        const auto c = two.fv_range(FaceHandle(f.idx())).to_vector();
        EXPECT_EQ(a, c);
    }
}

// A plane of 65,536 faces with a hole, its border locked: the chunks' cuts cross the border and
// the hole, which keep every vertex where it was.
TEST(CollapseChunks, LockedBordersDoNotMoveAndTheHoleStays)
{
    Mesh mesh = testing::plane_with_hole(0.1);
    ASSERT_EQ(testing::boundary_loop_count(mesh), 2U);
    const std::vector<Vec3d> border_before = testing::sorted_border_points(mesh);
    SimplifyParams params;
    params.collapse.lock_boundary = true;
    params.collapse.target_ratio = 0.02;
    params.collapse.chunk_faces = kChunkFaces;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_GT(report->collapse.chunks, 0U);
    EXPECT_EQ(testing::boundary_loop_count(mesh), 2U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_EQ(testing::border_moved(border_before, mesh, 1e-6), "");
}

// The caller's locks inside the mesh (a line across it and a scatter of vertices), not on its
// border: each locked vertex stays where it was, whichever chunk or phase collapses next to it. A
// chunk used to keep a locked position under the handle of the vertex collapsed into it, and the
// join then lost the lock (267 of 613 moved); segment's contour projection moved 6 more, with or
// without chunks, before it left the locked vertices alone.
TEST(CollapseChunks, LockedVerticesInsideTheMeshDoNotMove)
{
    const auto b = synth::make_building({.shape = Shape::gable, .edge_length_m = 0.2});
    Mesh mesh = b.clean;
    std::vector<std::uint8_t> locks(mesh.n_vertices(), 0);
    std::vector<Vec3d> locked_points;
    for (auto v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (std::abs(p[0] - 4.0) < 0.08 || v.idx() % 97 == 0)
        {
            locks[static_cast<std::size_t>(v.idx())] = 1;
            locked_points.push_back(p);
        }
    }
    ASSERT_GT(locked_points.size(), 100U);
    SimplifyParams params;
    params.filter.iterations = 0;
    params.collapse.target_ratio = 0.05;
    params.collapse.chunk_faces = b.clean.n_faces() / 10;
    const auto report = simplify(mesh, params, {}, locks);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->collapse.chunks, 10U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    std::vector<Vec3d> kept;
    for (auto v : mesh.vertices())
    {
        kept.push_back(mesh.point(v));
    }
    std::sort(kept.begin(), kept.end(), testing::by_coordinates);
    std::size_t missing = 0;
    for (const Vec3d& p : locked_points)
    {
        missing +=
            std::binary_search(kept.begin(), kept.end(), p, testing::by_coordinates) ? 0U : 1U;
    }
    EXPECT_EQ(missing, 0U) << "of " << locked_points.size() << " locked vertices";
}

// A vertex without a face belongs to no chunk; the join keeps it, as the whole collapse does.
TEST(CollapseChunks, VerticesWithoutAFaceAreKeptAsByTheWholeCollapse)
{
    const auto b = synth::make_building({.shape = Shape::gable, .edge_length_m = 0.2});
    const std::vector<Vec3d> loose = {{-3.0, -3.0, 0.5}, {20.0, 1.0, 2.0}, {5.0, 30.0, -1.0}};
    Mesh input = b.clean;
    for (const Vec3d& p : loose)
    {
        input.add_vertex(p);
    }
    SimplifyParams params;
    params.filter.iterations = 0;
    params.collapse.target_ratio = 0.05;
    for (const std::size_t chunk_faces : {std::size_t{0}, b.clean.n_faces() / 10})
    {
        params.collapse.chunk_faces = chunk_faces;
        Mesh mesh = input;
        const auto report = simplify(mesh, params);
        ASSERT_TRUE(report.ok()) << report.status.detail;
        EXPECT_EQ(report->collapse.chunks, chunk_faces == 0 ? 0U : 10U);
        std::vector<Vec3d> isolated;
        for (auto v : mesh.vertices())
        {
            if (mesh.is_isolated(v))
            {
                isolated.push_back(mesh.point(v));
            }
        }
        std::sort(isolated.begin(), isolated.end(), testing::by_coordinates);
        std::vector<Vec3d> expected = loose;
        std::sort(expected.begin(), expected.end(), testing::by_coordinates);
        EXPECT_EQ(isolated, expected) << "chunk_faces " << chunk_faces;
        EXPECT_LT(mesh.n_vertices(), input.n_vertices() / 10) << "chunk_faces " << chunk_faces;
    }
}

// The chunks stop at their share of the finest LOD target, so every LOD is taken where the
// whole collapse takes it: at its target (less the few vertices of the faces the clean-up of each
// LOD removes), not below.
TEST(CollapseChunks, LodsAreTakenAtTheirTargets)
{
    const auto b = noisy_block(1);
    const std::size_t vertices = b.noisy.n_vertices();
    const LodTarget lods[] = {{LodTarget::Kind::ratio, 0.2},
                              {LodTarget::Kind::ratio, 0.02},
                              {LodTarget::Kind::vertices, 100.0}};
    const auto by_ratio = [&](double ratio)
    { return static_cast<std::size_t>(std::ceil(ratio * static_cast<double>(vertices))); };
    const std::size_t targets[] = {by_ratio(0.2), by_ratio(0.02), 100};
    SimplifyParams params;
    params.collapse.chunk_faces = kChunkFaces;
    Mesh chunked = b.noisy;
    const auto report = simplify(chunked, params, lods);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_GT(report->collapse.chunk_collapses, 0U);
    EXPECT_LE(report->collapse.chunk_collapses, vertices - targets[0]);
    params.collapse.chunk_faces = 0;
    Mesh whole = b.noisy;
    const auto whole_report = simplify(whole, params, lods);
    ASSERT_TRUE(whole_report.ok()) << whole_report.status.detail;
    ASSERT_EQ(report->collapse.lods.size(), 3U);
    ASSERT_EQ(whole_report->collapse.lods.size(), 3U);
    for (std::size_t k = 0; k < 3; ++k)
    {
        const Mesh& lod = report->collapse.lods[k].mesh;
        const Mesh& whole_lod = whole_report->collapse.lods[k].mesh;
        EXPECT_TRUE(report->collapse.lods[k].reached) << "LOD " << k;
        EXPECT_LE(lod.n_vertices(), targets[k]) << "LOD " << k;
        EXPECT_LE(std::max(lod.n_vertices(), whole_lod.n_vertices()) -
                      std::min(lod.n_vertices(), whole_lod.n_vertices()),
                  targets[k] / 100 + 3)
            << "LOD " << k << ": " << lod.n_vertices() << " vertices, " << whole_lod.n_vertices()
            << " in the whole collapse";
        EXPECT_EQ(testing::validity_problem(lod), "") << "LOD " << k;
    }
}

// The chunks report from their threads one at a time on one rising bar, which the joined collapse
// goes on filling; a cancellation from a chunk's report stops every chunk and leaves the mesh as
// it was.
TEST(CollapseChunks, ProgressRisesAndACancelStopsTheChunks)
{
    Mesh input = synth::make_building({.shape = Shape::block, .edge_length_m = 0.5}).clean;
    input.update_face_normals();
    const auto structure = segment(input, {}, {});
    ASSERT_TRUE(structure.ok()) << structure.status.detail;
    CollapseParams params;
    params.chunk_faces = kChunkFaces;

    std::vector<double> fractions;
    Progress watch{.report =
                       [&](std::string_view stage, double fraction)
                   {
                       EXPECT_EQ(stage, "collapse");
                       fractions.push_back(fraction);
                       return true;
                   },
                   .every_n_collapses = 500};
    Mesh mesh = input;
    const auto report = collapse(mesh, *structure, params, {}, {}, &watch);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    ASSERT_GT(report->chunk_collapses, 5000U);
    // The chunks report too, not only the joined collapse.
    ASSERT_GE(fractions.size(), report->collapses / 500 / 2);
    EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
    EXPECT_GE(fractions.front(), 0.0);
    EXPECT_LE(fractions.back(), 1.0);

    std::size_t calls = 0;
    Progress cancel{.report = [&](std::string_view, double) { return ++calls < 3; },
                    .every_n_collapses = 500};
    Mesh cancelled = input;
    const auto stopped = collapse(cancelled, *structure, params, {}, {}, &cancel);
    EXPECT_EQ(stopped.status.code, Errc::cancelled);
    EXPECT_EQ(calls, 3U) << "no report after the cancel";
    // Stopped in the chunks, before they were joined: the mesh is the input still.
    EXPECT_EQ(cancelled.n_faces(), input.n_faces());
    EXPECT_EQ(testing::validity_problem(cancelled), "");
}

// Every shape of the generator, noisy, cut into 10 chunks, so that seams run through every kind of
// geometry (creases, curved walls, the dome, the torus, borders): the joined mesh and its collapse
// stay valid and reach the vertex target.
class CollapseChunksOnShapes : public ::testing::TestWithParam<Shape>
{
};

TEST_P(CollapseChunksOnShapes, SmallChunksGiveAValidMeshAtTheTarget)
{
    const auto b = synth::make_building({.shape = GetParam(), .noise_ratio = 0.3});
    SimplifyParams params;
    params.collapse.chunk_faces = b.noisy.n_faces() / 10;
    params.collapse.target_vertices = std::max<std::size_t>(2 * b.planes.size(), 16);
    Mesh mesh = b.noisy;
    const auto report = simplify(mesh, params);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->collapse.chunks, 10U);
    EXPECT_GT(report->collapse.chunk_collapses, 0U);
    EXPECT_EQ(testing::validity_problem(mesh), "");
    EXPECT_LE(mesh.n_vertices(), params.collapse.target_vertices + 2);
}

INSTANTIATE_TEST_SUITE_P(Shapes, CollapseChunksOnShapes,
                         ::testing::Values(Shape::plane, Shape::flat, Shape::gable, Shape::hip,
                                           Shape::l_shape, Shape::dormers, Shape::tower,
                                           Shape::dome, Shape::block, Shape::torus),
                         [](const ::testing::TestParamInfo<Shape>& param_info)
                         { return std::string(synth::to_string(param_info.param)); });

}  // namespace
}  // namespace citylod
