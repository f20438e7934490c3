#include <gtest/gtest.h>

#include "citylod/synth/building.h"

namespace citylod::synth
{
namespace
{

struct ShapeCase
{
    Shape shape;
    std::size_t planes;
    bool closed;
};

class SynthShape : public ::testing::TestWithParam<ShapeCase>
{
};

TEST_P(SynthShape, CleanMeshLiesExactlyOnItsTruthPlanes)
{
    const ShapeCase c = GetParam();
    const SyntheticBuilding b =
        make_building({.shape = c.shape, .edge_length_m = 0.6, .noise_ratio = 0.2, .seed = 7});
    EXPECT_EQ(b.planes.size(), c.planes);
    ASSERT_EQ(b.face_plane.size(), b.clean.n_faces());
    ASSERT_EQ(b.noisy.n_vertices(), b.clean.n_vertices());
    EXPECT_GT(b.clean.n_faces(), 500U);
    EXPECT_LE(b.mean_edge_length_m, 0.6);

    std::size_t boundary_edges = 0;
    for (auto e : b.clean.edges())
    {
        boundary_edges += b.clean.is_boundary(e) ? 1U : 0U;
    }
    EXPECT_EQ(boundary_edges == 0, c.closed);

    std::vector<double> area(b.planes.size(), 0.0);
    for (auto f : b.clean.faces())
    {
        const int plane = b.face_plane[static_cast<std::size_t>(f.idx())];
        if (plane < 0)
        {
            continue;
        }
        const TruthPlane& truth = b.planes[static_cast<std::size_t>(plane)];
        for (auto v : b.clean.fv_range(f))
        {
            EXPECT_NEAR(truth.plane.signed_distance(b.clean.point(v)), 0.0, 1e-9);
        }
        // Faces are oriented like their truth plane: the triangulation kept the outward
        // orientation.
        EXPECT_GT(OpenMesh::dot(b.clean.calc_face_normal(f), truth.plane.normal), 0.999);
        area[static_cast<std::size_t>(plane)] += b.clean.calc_face_area(f);
    }
    for (std::size_t p = 0; p < b.planes.size(); ++p)
    {
        EXPECT_GT(area[p], 0.0) << "plane " << p << " has no face";
    }
}

TEST_P(SynthShape, SameSeedSameMeshOtherSeedOtherNoise)
{
    const ShapeCase c = GetParam();
    const BuildingSpec spec{.shape = c.shape, .edge_length_m = 0.8, .noise_ratio = 0.3, .seed = 3};
    const SyntheticBuilding a = make_building(spec);
    const SyntheticBuilding b = make_building(spec);
    BuildingSpec other = spec;
    other.seed = 4;
    const SyntheticBuilding d = make_building(other);
    ASSERT_EQ(a.noisy.n_vertices(), b.noisy.n_vertices());
    bool any_difference = false;
    for (auto v : a.noisy.vertices())
    {
        EXPECT_EQ(a.noisy.point(v), b.noisy.point(v));
        any_difference = any_difference || a.noisy.point(v) != d.noisy.point(v);
    }
    EXPECT_TRUE(any_difference);
}

INSTANTIATE_TEST_SUITE_P(
    AllShapes, SynthShape,
    ::testing::Values(ShapeCase{Shape::plane, 1, false}, ShapeCase{Shape::flat, 6, true},
                      ShapeCase{Shape::gable, 7, true}, ShapeCase{Shape::hip, 9, true},
                      ShapeCase{Shape::l_shape, 9, true}, ShapeCase{Shape::dormers, 18, true},
                      ShapeCase{Shape::tower, 2, true}, ShapeCase{Shape::dome, 1, true},
                      ShapeCase{Shape::block, 12, false}, ShapeCase{Shape::torus, 0, true}),
    [](const auto& param_info) { return std::string(to_string(param_info.param.shape)); });

TEST(SynthNoise, NoiseHasTheRequestedSpreadAlongTheNormal)
{
    const SyntheticBuilding b =
        make_building({.shape = Shape::plane, .edge_length_m = 0.3, .noise_ratio = 0.3});
    double sum2 = 0.0;
    for (auto v : b.noisy.vertices())
    {
        const double dz = b.noisy.point(v)[2] - b.clean.point(v)[2];
        sum2 += dz * dz;
        EXPECT_NEAR(b.noisy.point(v)[0], b.clean.point(v)[0], 1e-12);
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(b.noisy.n_vertices()));
    EXPECT_NEAR(rms, 0.3 * b.mean_edge_length_m, 0.05 * 0.3 * b.mean_edge_length_m);
}

}  // namespace
}  // namespace citylod::synth
