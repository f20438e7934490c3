#pragma once
// Symmetric 4x4 error quadric (Garland & Heckbert 1997) with its accumulated weight, so the cost
// can be reported as a distance in metres: error = sqrt(v^T Q v / weight).

#include <array>
#include <cmath>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

struct Quadric
{
    // Upper triangle of the symmetric 4x4 matrix, row by row: a00 a01 a02 a03 a11 a12 a13 a22 a23
    // a33.
    std::array<double, 10> q{};
    double weight = 0.0;

    static Quadric from_plane(const Vec3d& n, double d, double w)
    {
        Quadric result;
        const double a = n[0];
        const double b = n[1];
        const double c = n[2];
        result.q = {w * a * a, w * a * b, w * a * c, w * a * d, w * b * b,
                    w * b * c, w * b * d, w * c * c, w * c * d, w * d * d};
        result.weight = w;
        return result;
    }

    Quadric& operator+=(const Quadric& other)
    {
        for (std::size_t i = 0; i < q.size(); ++i)
        {
            q[i] += other.q[i];
        }
        weight += other.weight;
        return *this;
    }

    friend Quadric operator+(Quadric a, const Quadric& b)
    {
        a += b;
        return a;
    }

    //! v^T Q v for v = (p, 1): the weighted sum of squared plane distances.
    [[nodiscard]] double evaluate(const Vec3d& p) const { return evaluate(p[0], p[1], p[2]); }

    [[nodiscard]] double evaluate(double x, double y, double z) const
    {
        const double value = q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x +
                             q[4] * y * y + 2 * q[5] * y * z + 2 * q[6] * y + q[7] * z * z +
                             2 * q[8] * z + q[9];
        return value > 0.0 ? value : 0.0;  // rounding can make an exact fit slightly negative
    }

    //! Root-mean-square plane distance in metres at p.
    [[nodiscard]] double error_m(const Vec3d& p) const
    {
        return weight > 0.0 ? std::sqrt(evaluate(p) / weight) : 0.0;
    }

    //! Minimiser of eq. (12): solves the upper 3x3 block A p = -b. Returns false when A is singular
    //! or ill-conditioned relative to its scale (a vertex on one plane, or on two near-parallel
    //! planes), in which case the caller falls back to the endpoints and the midpoint, as the paper
    //! prescribes.
    [[nodiscard]] bool optimum(Vec3d& p) const
    {
        const double a00 = q[0], a01 = q[1], a02 = q[2], a11 = q[4], a12 = q[5], a22 = q[7];
        const double c00 = a11 * a22 - a12 * a12;
        const double c01 = a02 * a12 - a01 * a22;
        const double c02 = a01 * a12 - a02 * a11;
        const double det = a00 * c00 + a01 * c01 + a02 * c02;
        // det is the product of the eigenvalues; compare with the cube of the largest scale (the
        // trace) so the test does not depend on units or on the number of accumulated planes.
        const double trace = a00 + a11 + a22;
        if (!(trace > 0.0) || std::abs(det) <= 1e-9 * trace * trace * trace)
        {
            return false;
        }
        const double c11 = a00 * a22 - a02 * a02;
        const double c12 = a01 * a02 - a00 * a12;
        const double c22 = a00 * a11 - a01 * a01;
        const double bx = -q[3];
        const double by = -q[6];
        const double bz = -q[8];
        p = Vec3d((c00 * bx + c01 * by + c02 * bz) / det, (c01 * bx + c11 * by + c12 * bz) / det,
                  (c02 * bx + c12 * by + c22 * bz) / det);
        return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    }

    //! Minimiser on the line origin + t * direction (direction need not be unit length).
    [[nodiscard]] Vec3d optimum_on_line(const Vec3d& origin, const Vec3d& direction) const
    {
        // f(t) = (o + t d)^T A (o + t d) + 2 b^T (o + t d) + c; f'(t) = 0.
        const Vec3d ad = multiply(direction);
        const double denominator = OpenMesh::dot(direction, ad);
        if (!(denominator > 0.0))
        {
            return origin;
        }
        const Vec3d b(q[3], q[6], q[8]);
        const double t =
            -(OpenMesh::dot(direction, multiply(origin)) + OpenMesh::dot(b, direction)) /
            denominator;
        return origin + direction * t;
    }

private:
    [[nodiscard]] Vec3d multiply(const Vec3d& v) const
    {
        return Vec3d(q[0] * v[0] + q[1] * v[1] + q[2] * v[2],
                     q[1] * v[0] + q[4] * v[1] + q[5] * v[2],
                     q[2] * v[0] + q[5] * v[1] + q[7] * v[2]);
    }
};

}  // namespace citylod::detail
