// Synthetic buildings as ground truth: exact planes, the requested noise, the paper's torus.

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "citylod/core/io.h"
#include "citylod/gen/truth_planes.h"
#include "citylod/synth/building.h"
#include "citylod/synth/model.h"

#include "cli_runner.h"

namespace citylod
{
namespace
{

using synth::Shape;

std::size_t boundary_edges(const Mesh& mesh)
{
    std::size_t count = 0;
    for (auto e : mesh.edges())
    {
        count += mesh.is_boundary(e) ? 1U : 0U;
    }
    return count;
}

class EveryShape : public ::testing::TestWithParam<Shape>
{
};

TEST_P(EveryShape, CleanFacesLieOnTheirTruthPlanes)
{
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = GetParam(), .edge_length_m = 0.7, .noise_ratio = 0.2, .seed = 5});
    const double scale = bounding_box(b.clean).diagonal();
    ASSERT_GT(scale, 1.0);
    ASSERT_EQ(b.face_plane.size(), b.clean.n_faces());
    std::vector<double> area(b.planes.size(), 0.0);
    for (auto f : b.clean.faces())
    {
        const int plane = b.face_plane[static_cast<std::size_t>(f.idx())];
        if (plane < 0)
        {
            continue;
        }
        for (auto v : b.clean.fv_range(f))
        {
            EXPECT_LE(std::abs(b.planes[static_cast<std::size_t>(plane)].plane.signed_distance(
                          b.clean.point(v))),
                      1e-9 * scale);
        }
        area[static_cast<std::size_t>(plane)] += b.clean.calc_face_area(f);
    }
    for (std::size_t p = 0; p < area.size(); ++p)
    {
        EXPECT_NEAR(area[p], b.planes[p].area_m2, 1e-9 * area[p]) << "plane " << p;
    }
}

INSTANTIATE_TEST_SUITE_P(Shapes, EveryShape,
                         ::testing::Values(Shape::flat, Shape::gable, Shape::hip, Shape::l_shape,
                                           Shape::dormers, Shape::tower, Shape::dome, Shape::block,
                                           Shape::faceted_torus),
                         [](const auto& test_case)
                         { return std::string(synth::to_string(test_case.param)); });

// The noise is Gaussian along the normal with sigma = k x mean edge: measured on the displacements.
TEST(SynthNoise, MeasuredLevelMatchesTheRequestedFractionOfTheMeanEdge)
{
    for (const double k : {0.1, 0.3})
    {
        for (const Shape shape : {Shape::gable, Shape::dormers, Shape::faceted_torus})
        {
            const synth::SyntheticBuilding b = synth::make_building(
                {.shape = shape, .edge_length_m = 0.5, .noise_ratio = k, .seed = 9});
            double sum2 = 0.0;
            for (auto v : b.clean.vertices())
            {
                sum2 += (b.noisy.point(v) - b.clean.point(v)).sqrnorm();
            }
            const double rms = std::sqrt(sum2 / static_cast<double>(b.clean.n_vertices()));
            const double sigma = k * b.mean_edge_length_m;
            ASSERT_GT(b.clean.n_vertices(), 1000U) << synth::to_string(shape);
            EXPECT_NEAR(rms / sigma, 1.0, 0.05) << synth::to_string(shape) << " k = " << k;
        }
    }
}

TEST(PaperTorus, HasTable3VertexCountNoiseAndSharpPlanes)
{
    const synth::BuildingSpec spec = synth::paper_torus_spec(3);
    const synth::SyntheticBuilding b = synth::make_building(spec);
    EXPECT_EQ(b.noisy.n_vertices(), 2686U);
    EXPECT_EQ(b.clean.n_vertices(), 2686U);
    EXPECT_EQ(b.noisy.n_faces(), 2U * 2686U);  // closed genus-1 triangle mesh: F = 2 V
    EXPECT_EQ(boundary_edges(b.clean), 0U);
    EXPECT_EQ(b.planes.size(), 26U);
    EXPECT_DOUBLE_EQ(spec.noise_ratio, 0.3);
    double sum2 = 0.0;
    for (auto v : b.clean.vertices())
    {
        sum2 += (b.noisy.point(v) - b.clean.point(v)).sqrnorm();
    }
    const double rms = std::sqrt(sum2 / 2686.0);
    EXPECT_NEAR(rms / (0.3 * b.mean_edge_length_m), 1.0, 0.08);
}

TEST(SynthVertexTarget, DensifiesAnyShapeToExactlyTheTarget)
{
    for (const Shape shape : {Shape::gable, Shape::torus, Shape::block})
    {
        const synth::SyntheticBuilding b =
            synth::make_building({.shape = shape, .seed = 2, .target_vertices = 3001});
        EXPECT_EQ(b.clean.n_vertices(), 3001U) << synth::to_string(shape);
    }
    EXPECT_THROW((void)synth::make_building({.shape = Shape::dormers, .target_vertices = 10}),
                 std::invalid_argument);
}

TEST(SynthOutliers, MovesExactlyTheRequestedVerticesFarOut)
{
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::hip, .edge_length_m = 0.5, .seed = 4, .outlier_count = 50});
    std::size_t moved = 0;
    for (auto v : b.clean.vertices())
    {
        const double d = (b.noisy.point(v) - b.clean.point(v)).norm();
        if (d > 0.0)
        {
            ++moved;
            EXPECT_NEAR(d, 3.0 * b.mean_edge_length_m, 1e-9);
        }
    }
    EXPECT_EQ(moved, 50U);
}

TEST(SynthConforming, AbsoluteToleranceClosesMillimetreTJunctions)
{
    synth::PolygonModel model;
    const int s = model.add_plane();
    // The second square's corner (1, 0.0008) is 0.8 mm off the first square's edge y = 0.
    model.add({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, s, Vec3d(0, 0, 1));
    model.add({{1, 0.0008, 0}, {1.5, -1, 0}, {2.5, -1, 0}}, s, Vec3d(0, 0, 1));
    synth::PolygonModel exact = model;
    synth::make_conforming(exact);
    EXPECT_EQ(exact.polygons[0].loop.size(), 4U);
    synth::make_conforming(model, 0.0, 0.002);
    EXPECT_EQ(model.polygons[0].loop.size(), 5U);
}

TEST(SynthDeterminism, SameSeedSameBytesOtherSeedOtherBytes)
{
    testing::TempDir dir;
    const auto write = [&](std::uint64_t seed, const std::string& name)
    {
        const synth::SyntheticBuilding b = synth::make_building(
            {.shape = Shape::dormers, .edge_length_m = 0.6, .noise_ratio = 0.2, .seed = seed});
        EXPECT_TRUE(write_mesh(b.noisy, dir / (name + ".obj")).ok());
        testing::write_text(dir / (name + ".json"), gen::truth_planes_json(b, mesh_origin(b.clean),
                                                                           {{"shape", "dormers"}}));
        return testing::read_text(dir / (name + ".obj")) +
               testing::read_text(dir / (name + ".json"));
    };
    const std::string a = write(7, "a");
    EXPECT_EQ(a, write(7, "b"));
    EXPECT_NE(a, write(8, "c"));
}

}  // namespace
}  // namespace citylod
