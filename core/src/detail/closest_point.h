#pragma once
// The closest point of a triangle to a query point, by the Voronoi regions of the triangle's
// vertices, edges and face (C. Ericson, Real-Time Collision Detection, 2005, section 5.1.5): a few
// dot products and no square root, the inner loop of every distance query of the metrics.

#include <cstdint>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

//! Which feature of the triangle the closest point lies on.
enum class TriangleRegion : std::uint8_t
{
    vertex_a,
    vertex_b,
    vertex_c,
    edge_ab,
    edge_ac,
    edge_bc,
    face,
};

struct ClosestPoint
{
    Vec3d point;
    TriangleRegion region = TriangleRegion::face;
};

[[nodiscard]] inline Vec3d closest_point_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b)
{
    const Vec3d ab = b - a;
    const double length2 = OpenMesh::dot(ab, ab);
    if (!(length2 > 0.0))
    {
        return a;
    }
    double t = OpenMesh::dot(p - a, ab) / length2;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return a + ab * t;
}

[[nodiscard]] inline ClosestPoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a,
                                                            const Vec3d& b, const Vec3d& c)
{
    const Vec3d ab = b - a;
    const Vec3d ac = c - a;
    const Vec3d ap = p - a;
    const double d1 = OpenMesh::dot(ab, ap);
    const double d2 = OpenMesh::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0)
    {
        return {a, TriangleRegion::vertex_a};
    }
    const Vec3d bp = p - b;
    const double d3 = OpenMesh::dot(ab, bp);
    const double d4 = OpenMesh::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3)
    {
        return {b, TriangleRegion::vertex_b};
    }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    {
        return {a + ab * (d1 / (d1 - d3)), TriangleRegion::edge_ab};
    }
    const Vec3d cp = p - c;
    const double d5 = OpenMesh::dot(ab, cp);
    const double d6 = OpenMesh::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6)
    {
        return {c, TriangleRegion::vertex_c};
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    {
        return {a + ac * (d2 / (d2 - d6)), TriangleRegion::edge_ac};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    {
        return {b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), TriangleRegion::edge_bc};
    }
    const double sum = va + vb + vc;
    if (!(sum > 0.0))
    {
        // A degenerate (collinear) triangle whose tests above fell through by rounding: its
        // surface is its longest edge, and the closest point is on one of the three segments.
        const Vec3d candidates[3] = {closest_point_on_segment(p, a, b),
                                     closest_point_on_segment(p, a, c),
                                     closest_point_on_segment(p, b, c)};
        const TriangleRegion regions[3] = {TriangleRegion::edge_ab, TriangleRegion::edge_ac,
                                           TriangleRegion::edge_bc};
        int best = 0;
        double best_d2 = (p - candidates[0]).sqrnorm();
        for (int k = 1; k < 3; ++k)
        {
            const double d2k = (p - candidates[k]).sqrnorm();
            if (d2k < best_d2)
            {
                best = k;
                best_d2 = d2k;
            }
        }
        return {candidates[best], regions[best]};
    }
    const double inverse = 1.0 / sum;
    return {a + ab * (vb * inverse) + ac * (vc * inverse), TriangleRegion::face};
}

}  // namespace citylod::detail
