#pragma once
// Fixed-size vector arithmetic for the collapse engine's hot loop. Written out because OpenMesh's
// generic VectorT operators (std::transform/accumulate underneath) are not inlined at -O2 and
// dominated the profile. Same operation order as OpenMesh's, so results are bit-identical.

#include <cmath>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

// Planes closer than this to parallel have no usable intersection (about 3 degrees).
inline constexpr double kMinSinAngle = 0.05;
// Below this quality a triangle counts as degenerate (its area is lost in rounding at city scale).
inline constexpr double kMinQuality = 1e-4;

// No default member initialisers: arrays of candidates stay uninitialised until written.
struct V3
{
    double x;
    double y;
    double z;
};

inline V3 load(const Vec3d& p)
{
    return {p[0], p[1], p[2]};
}
inline Vec3d to_vec(const V3& v)
{
    return Vec3d(v.x, v.y, v.z);
}
inline V3 operator-(const V3& a, const V3& b)
{
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V3 operator+(const V3& a, const V3& b)
{
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline V3 operator*(const V3& a, double s)
{
    return {a.x * s, a.y * s, a.z * s};
}
inline double dot(const V3& a, const V3& b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline double sqrnorm(const V3& a)
{
    return a.x * a.x + a.y * a.y + a.z * a.z;
}
inline V3 cross(const V3& a, const V3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

//! Triangle quality 4 sqrt(3) A / (sum of squared edges): 1 for an equilateral triangle, 0 for a
//! degenerate one.
inline double triangle_quality(const V3& a, const V3& b, const V3& c)
{
    const double edges = sqrnorm(b - a) + sqrnorm(c - b) + sqrnorm(a - c);
    if (!(edges > 0.0))
    {
        return 0.0;
    }
    return 2.0 * std::sqrt(3.0) * std::sqrt(sqrnorm(cross(b - a, c - a))) / edges;
}

//! The square of triangle_quality() without its square roots, for comparisons in the hot loop:
//! 12 |(b - a) x (c - a)|^2 / (sum of squared edges)^2.
inline double squared_quality(const V3& a, const V3& b, const V3& c)
{
    const double edges = sqrnorm(b - a) + sqrnorm(c - b) + sqrnorm(a - c);
    if (!(edges > 0.0))
    {
        return 0.0;
    }
    return 12.0 * sqrnorm(cross(b - a, c - a)) / (edges * edges);
}

// The angle at corner \p at of the triangle (at, u, v), in radians; stable near 0 and pi.
inline double corner_angle(const V3& at, const V3& u, const V3& v)
{
    return std::atan2(std::sqrt(sqrnorm(cross(u - at, v - at))), dot(u - at, v - at));
}

}  // namespace citylod::detail
