#pragma once
// Intersections of region planes: the contour line of two planes and the corner point of three or
// more, used to place contour vertices exactly on the building's creases.

#include <cmath>
#include <optional>
#include <span>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

struct Line
{
    Vec3d origin;
    Vec3d direction;  // unit

    [[nodiscard]] Vec3d project(const Vec3d& p) const
    {
        return origin + direction * OpenMesh::dot(p - origin, direction);
    }
};

//! The intersection line of two planes, or nothing when they are within min_angle of parallel.
[[nodiscard]] inline std::optional<Line> intersect(const Plane& a, const Plane& b,
                                                   double min_sin_angle)
{
    const Vec3d direction = OpenMesh::cross(a.normal, b.normal);
    const double sin_angle = direction.norm();
    if (sin_angle < min_sin_angle)
    {
        return std::nullopt;
    }
    // The point of the line closest to the origin: solves n_a.p = -d_a, n_b.p = -d_b, dir.p = 0.
    const Vec3d origin = (OpenMesh::cross(b.normal, direction) * (-a.d) +
                          OpenMesh::cross(direction, a.normal) * (-b.d)) /
                         (sin_angle * sin_angle);
    return Line{origin, direction / sin_angle};
}

//! The least-squares point of three or more planes (minimises the summed squared distances), or
//! nothing when the planes do not pin a point down (their normals span less than 3D, checked via
//! the smallest pivot relative to min_sin_angle^2).
[[nodiscard]] inline std::optional<Vec3d> corner_point(std::span<const Plane> planes,
                                                       double min_sin_angle)
{
    double a[3][3] = {};
    double rhs[3] = {};
    for (const Plane& plane : planes)
    {
        for (int r = 0; r < 3; ++r)
        {
            for (int c = 0; c < 3; ++c)
            {
                a[r][c] += plane.normal[r] * plane.normal[c];
            }
            rhs[r] -= plane.normal[r] * plane.d;
        }
    }
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    const double scale = static_cast<double>(planes.size());
    // Three unit normals pairwise at angle alpha give det ~ sin^2 alpha ... sin^4; be conservative.
    if (!(std::abs(det) > std::pow(min_sin_angle, 4) * scale * scale * scale))
    {
        return std::nullopt;
    }
    Vec3d p;
    for (int k = 0; k < 3; ++k)
    {
        double m[3][3];
        for (int r = 0; r < 3; ++r)
        {
            for (int c = 0; c < 3; ++c)
            {
                m[r][c] = c == k ? rhs[r] : a[r][c];
            }
        }
        p[k] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
               det;
    }
    return p;
}

}  // namespace citylod::detail
