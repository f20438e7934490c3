#pragma once
// Symmetric 3x3 eigen-decomposition by cyclic Jacobi rotations.
//
// Plane fitting needs the eigenvector of the smallest eigenvalue of an area-weighted covariance
// matrix, and contour projection needs the rank of a sum of normal outer products. Both matrices
// are symmetric positive semi-definite and often nearly singular (a flat region has one eigenvalue
// many orders of magnitude below the others). Jacobi rotations are the robust choice here: each
// rotation is orthogonal, so the eigenvectors stay orthonormal to machine precision and small
// eigenvalues are computed with small absolute error, unlike the closed-form cubic solution, which
// loses the smallest eigenvalue to cancellation.
//
// Reference: W. H. Press et al., Numerical Recipes, 3rd ed., section 11.1 (the rotation formulas,
// including the tau = s / (1 + c) form that limits round-off).

#include <algorithm>
#include <array>
#include <cmath>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

using Matrix3 = std::array<std::array<double, 3>, 3>;

struct Eigen3
{
    std::array<double, 3> values{};  // ascending
    std::array<Vec3d, 3> vectors{};  // unit, vectors[k] belongs to values[k]; right-handed basis
};

// \pre a is symmetric (only the upper triangle is read).
[[nodiscard]] inline Eigen3 symmetric_eigen(const Matrix3& input)
{
    Matrix3 a = input;
    for (std::size_t i = 0; i < 3; ++i)
    {
        for (std::size_t j = 0; j < i; ++j)
        {
            a[i][j] = a[j][i];
        }
    }
    Matrix3 v{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
    constexpr int kMaxSweeps = 64;  // converges quadratically; 5-8 sweeps are typical
    constexpr std::array<std::array<std::size_t, 2>, 3> kPairs{{{0, 1}, {0, 2}, {1, 2}}};
    for (int sweep = 0; sweep < kMaxSweeps; ++sweep)
    {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        // Stop when the off-diagonal part is negligible relative to the whole matrix: the
        // eigenvalues are then exact to round-off.
        if (off == 0.0 || off <= 1e-36 * (diag + off))
        {
            break;
        }
        for (const auto& pair : kPairs)
        {
            const std::size_t p = pair[0];
            const std::size_t q = pair[1];
            const double apq = a[p][q];
            if (apq == 0.0)
            {
                continue;
            }
            const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            // t = tan(phi), the smaller root of t^2 + 2 t theta - 1 = 0; for huge theta, t^2
            // would overflow, and 1 / (2 theta) is the limit.
            double t = 0.0;
            if (std::abs(theta) > 1e150)
            {
                t = 0.5 / theta;
            }
            else
            {
                t = 1.0 / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                if (theta < 0.0)
                {
                    t = -t;
                }
            }
            const double c = 1.0 / std::sqrt(t * t + 1.0);
            const double s = t * c;
            const double tau = s / (1.0 + c);
            a[p][p] -= t * apq;
            a[q][q] += t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            const std::size_t r = 3 - p - q;  // the third index
            const double arp = a[r][p];
            const double arq = a[r][q];
            a[r][p] = a[p][r] = arp - s * (arq + tau * arp);
            a[r][q] = a[q][r] = arq + s * (arp - tau * arq);
            for (std::size_t k = 0; k < 3; ++k)
            {
                const double vkp = v[k][p];
                const double vkq = v[k][q];
                v[k][p] = vkp - s * (vkq + tau * vkp);
                v[k][q] = vkq + s * (vkp - tau * vkq);
            }
        }
    }
    std::array<std::size_t, 3> order{0, 1, 2};
    // Ties keep the column order, so equal eigenvalues give a reproducible basis.
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t i, std::size_t j) { return a[i][i] < a[j][j]; });
    Eigen3 result;
    for (std::size_t k = 0; k < 3; ++k)
    {
        const std::size_t column = order[k];
        result.values[k] = a[column][column];
        result.vectors[k] = Vec3d(v[0][column], v[1][column], v[2][column]);
    }
    if (OpenMesh::dot(OpenMesh::cross(result.vectors[0], result.vectors[1]), result.vectors[2]) <
        0.0)
    {
        result.vectors[2] = -result.vectors[2];
    }
    return result;
}

}  // namespace citylod::detail
