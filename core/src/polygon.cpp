#include "citylod/core/polygon.h"

#include <cmath>
#include <numeric>

namespace citylod
{
namespace
{

using Vec2 = std::array<double, 2>;

double cross2(const Vec2& o, const Vec2& a, const Vec2& b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

bool inside_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c)
{
    // Points on the ear's boundary count as inside: a reflex vertex touching the diagonal blocks
    // the ear, which keeps polygons with collinear runs from producing overlapping triangles.
    return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

}  // namespace

Vec3d newell_normal(std::span<const Vec3d> loop)
{
    Vec3d n(0.0, 0.0, 0.0);
    const std::size_t count = loop.size();
    for (std::size_t i = 0; i < count; ++i)
    {
        const Vec3d& a = loop[i];
        const Vec3d& b = loop[(i + 1) % count];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return n;
}

std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(std::span<const Vec3d> loop)
{
    std::vector<std::array<std::uint32_t, 3>> triangles;
    const std::size_t count = loop.size();
    if (count < 3)
    {
        return triangles;
    }
    triangles.reserve(count - 2);
    if (count == 3)
    {
        triangles.push_back({0, 1, 2});
        return triangles;
    }

    // Project onto the plane orthogonal to the dominant axis of the Newell normal, flipping so the
    // loop is counter-clockwise in 2D; the output keeps the input orientation.
    const Vec3d normal = newell_normal(loop);
    int axis = 2;
    if (std::abs(normal[0]) >= std::abs(normal[1]) && std::abs(normal[0]) >= std::abs(normal[2]))
    {
        axis = 0;
    }
    else if (std::abs(normal[1]) >= std::abs(normal[2]))
    {
        axis = 1;
    }
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    const double sign = normal[axis] >= 0.0 ? 1.0 : -1.0;
    std::vector<Vec2> points(count);
    for (std::size_t i = 0; i < count; ++i)
    {
        points[i] = {loop[i][u], sign * loop[i][v]};
    }

    std::vector<std::uint32_t> remaining(count);
    std::iota(remaining.begin(), remaining.end(), 0U);
    std::size_t guard = 0;
    std::size_t i = 0;
    while (remaining.size() > 3 && guard < remaining.size())
    {
        const std::size_t n = remaining.size();
        const std::uint32_t ia = remaining[(i + n - 1) % n];
        const std::uint32_t ib = remaining[i % n];
        const std::uint32_t ic = remaining[(i + 1) % n];
        bool is_ear = cross2(points[ia], points[ib], points[ic]) > 0.0;
        for (std::size_t k = 0; is_ear && k < n; ++k)
        {
            const std::uint32_t ip = remaining[k];
            if (ip == ia || ip == ib || ip == ic)
            {
                continue;
            }
            if (inside_triangle(points[ip], points[ia], points[ib], points[ic]))
            {
                is_ear = false;
            }
        }
        if (is_ear)
        {
            triangles.push_back({ia, ib, ic});
            remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(i % n));
            guard = 0;
            if (i >= remaining.size())
            {
                i = 0;
            }
        }
        else
        {
            i = (i + 1) % n;
            ++guard;
        }
    }
    // Degenerate or self-intersecting remainder: fan it so the face count stays loop.size() - 2.
    for (std::size_t k = 1; k + 1 < remaining.size(); ++k)
    {
        triangles.push_back({remaining[0], remaining[k], remaining[k + 1]});
    }
    return triangles;
}

}  // namespace citylod
