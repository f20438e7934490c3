// The symmetric 3x3 eigen-solver and the area-moment plane fit behind segment().

#include "../../../core/src/detail/segment_eigen.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "../../../core/src/detail/segment_moments.h"

namespace citylod::detail
{
namespace
{

// A small deterministic generator (xorshift), so the test needs no seeded std engine.
class Sequence
{
public:
    explicit Sequence(std::uint64_t seed) : state_(seed) {}
    double next()  // in [-1, 1)
    {
        state_ ^= state_ << 13;
        state_ ^= state_ >> 7;
        state_ ^= state_ << 17;
        return static_cast<double>(state_ >> 11) / 4503599627370496.0 - 1.0;
    }

private:
    std::uint64_t state_;
};

Matrix3 from_eigen(const std::array<double, 3>& values, const std::array<Vec3d, 3>& vectors)
{
    Matrix3 m{};
    for (std::size_t k = 0; k < 3; ++k)
    {
        for (std::size_t i = 0; i < 3; ++i)
        {
            for (std::size_t j = 0; j < 3; ++j)
            {
                m[i][j] += values[k] * vectors[k][i] * vectors[k][j];
            }
        }
    }
    return m;
}

std::array<Vec3d, 3> random_rotation(Sequence& s)
{
    Vec3d a(s.next(), s.next(), s.next());
    Vec3d b(s.next(), s.next(), s.next());
    a.normalize();
    b = (b - a * OpenMesh::dot(a, b)).normalized();
    return {a, b, OpenMesh::cross(a, b)};
}

void expect_orthonormal(const Eigen3& e)
{
    for (std::size_t i = 0; i < 3; ++i)
    {
        EXPECT_NEAR(e.vectors[i].norm(), 1.0, 1e-14);
        for (std::size_t j = i + 1; j < 3; ++j)
        {
            EXPECT_NEAR(OpenMesh::dot(e.vectors[i], e.vectors[j]), 0.0, 1e-14);
        }
    }
    EXPECT_GT(OpenMesh::dot(OpenMesh::cross(e.vectors[0], e.vectors[1]), e.vectors[2]), 0.0);
}

TEST(SymmetricEigen, ReconstructsRandomMatrices)
{
    Sequence s(12345);
    for (int trial = 0; trial < 200; ++trial)
    {
        Matrix3 a{};
        for (std::size_t i = 0; i < 3; ++i)
        {
            for (std::size_t j = i; j < 3; ++j)
            {
                a[i][j] = a[j][i] = 10.0 * s.next();
            }
        }
        const Eigen3 e = symmetric_eigen(a);
        expect_orthonormal(e);
        EXPECT_LE(e.values[0], e.values[1]);
        EXPECT_LE(e.values[1], e.values[2]);
        const Matrix3 back = from_eigen(e.values, e.vectors);
        for (std::size_t i = 0; i < 3; ++i)
        {
            for (std::size_t j = 0; j < 3; ++j)
            {
                EXPECT_NEAR(back[i][j], a[i][j], 1e-12);
            }
        }
    }
}

TEST(SymmetricEigen, SmallEigenvalueOfAFlatCovarianceIsAccurate)
{
    // A plane-like covariance: spread of 10 m in the plane, 1 mm across it, rotated arbitrarily.
    // The closed-form cubic loses the small eigenvalue to cancellation; rotations keep it.
    Sequence s(99);
    for (int trial = 0; trial < 50; ++trial)
    {
        const std::array<Vec3d, 3> basis = random_rotation(s);
        const std::array<double, 3> values{1e-6, 100.0, 30.0};
        const Eigen3 e = symmetric_eigen(from_eigen(values, basis));
        expect_orthonormal(e);
        EXPECT_NEAR(e.values[0], 1e-6, 1e-12);
        EXPECT_NEAR(std::abs(OpenMesh::dot(e.vectors[0], basis[0])), 1.0, 1e-12);
        EXPECT_NEAR(e.values[1], 30.0, 1e-10);
        EXPECT_NEAR(e.values[2], 100.0, 1e-10);
    }
}

TEST(SymmetricEigen, DegenerateInputs)
{
    const Eigen3 zero = symmetric_eigen(Matrix3{});
    expect_orthonormal(zero);
    for (const double v : zero.values)
    {
        EXPECT_EQ(v, 0.0);
    }
    // Repeated eigenvalues: any orthonormal basis of the eigenspace is right; the result must
    // still be orthonormal and reconstruct the matrix.
    Sequence s(7);
    const std::array<Vec3d, 3> basis = random_rotation(s);
    const Matrix3 a = from_eigen({2.0, 2.0, 5.0}, basis);
    const Eigen3 e = symmetric_eigen(a);
    expect_orthonormal(e);
    EXPECT_NEAR(e.values[0], 2.0, 1e-13);
    EXPECT_NEAR(e.values[1], 2.0, 1e-13);
    EXPECT_NEAR(e.values[2], 5.0, 1e-13);
    EXPECT_NEAR(std::abs(OpenMesh::dot(e.vectors[2], basis[2])), 1.0, 1e-13);
    // Already diagonal, unsorted.
    const Eigen3 d = symmetric_eigen(Matrix3{{{3.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, 2.0}}});
    EXPECT_EQ(d.values[0], -1.0);
    EXPECT_EQ(d.values[1], 2.0);
    EXPECT_EQ(d.values[2], 3.0);
    EXPECT_EQ(std::abs(d.vectors[0][1]), 1.0);
}

TEST(AreaMoments, FitRecoversATiltedPlaneAndItsOrientation)
{
    // A fan of triangles on the plane z = 0.3 x - 0.2 y + 4, far from the origin, with an uneven
    // triangulation: the fit must be exact whatever the triangle sizes.
    const Vec3d n_raw(-0.3, 0.2, 1.0);
    const Vec3d n = n_raw.normalized();
    const auto on_plane = [](double x, double y)
    { return Vec3d(x + 1000.0, y - 500.0, 0.3 * x - 0.2 * y + 4.0); };
    AreaMoments m;
    const Vec3d centre = on_plane(0.0, 0.0);
    for (int i = 0; i < 12; ++i)
    {
        const double a0 = 0.5 * i;
        const double a1 = 0.5 * (i + 1);
        const double r0 = 1.0 + 0.4 * i;
        const double r1 = 1.0 + 0.4 * (i + 1);
        m.add_triangle(centre, on_plane(r0 * std::cos(a0), r0 * std::sin(a0)),
                       on_plane(r1 * std::cos(a1), r1 * std::sin(a1)));
    }
    const PlaneFit fit = fit_plane(m);
    ASSERT_TRUE(fit.valid);
    EXPECT_NEAR(OpenMesh::dot(fit.plane.normal, n), 1.0, 1e-12);  // faces are counter-clockwise
    EXPECT_LT(fit.rms_m, 1e-9);
    EXPECT_NEAR(fit.plane.signed_distance(on_plane(3.0, -7.0)), 0.0, 1e-9);
    EXPECT_NEAR(m.mean_squared_distance(fit.plane), 0.0, 1e-12);
    // Moments are additive: the sum of two halves fits the same plane.
    AreaMoments half_a;
    AreaMoments half_b;
    half_a.add_triangle(on_plane(0, 0), on_plane(4, 0), on_plane(0, 4));
    half_b.add_triangle(on_plane(4, 0), on_plane(4, 4), on_plane(0, 4));
    AreaMoments both = half_a;
    both.add(half_b);
    EXPECT_NEAR(both.area, half_a.area * 2.0, 1e-9);
    EXPECT_NEAR(OpenMesh::dot(fit_plane(both).plane.normal, n), 1.0, 1e-12);
}

TEST(AreaMoments, MeanSquaredDistanceOfTwoOffsetSquares)
{
    // 10 m squares at z = 0 and z = 2: the LS plane is z = 1 with RMS distance 1 (the in-plane
    // variance, 100 / 12, is larger).
    AreaMoments m;
    for (const double z : {0.0, 2.0})
    {
        m.add_triangle(Vec3d(0, 0, z), Vec3d(10, 0, z), Vec3d(10, 10, z));
        m.add_triangle(Vec3d(0, 0, z), Vec3d(10, 10, z), Vec3d(0, 10, z));
    }
    const PlaneFit fit = fit_plane(m);
    ASSERT_TRUE(fit.valid);
    EXPECT_NEAR(std::abs(fit.plane.normal[2]), 1.0, 1e-12);
    EXPECT_NEAR(fit.rms_m, 1.0, 1e-12);
    EXPECT_NEAR(m.mean_squared_distance(Plane{Vec3d(0, 0, 1), 0.0}), 2.0, 1e-12);  // (0 + 4) / 2
}

}  // namespace
}  // namespace citylod::detail
