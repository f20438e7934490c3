#include "citylod/core/polygon.h"

#include <gtest/gtest.h>

namespace citylod
{
namespace
{

double triangle_area(const std::vector<Vec3d>& loop, const std::array<std::uint32_t, 3>& t)
{
    return 0.5 * OpenMesh::cross(loop[t[1]] - loop[t[0]], loop[t[2]] - loop[t[0]]).norm();
}

TEST(TriangulatePolygon, LShapedFootprintKeepsAreaAndOrientation)
{
    // An L-shaped (non-convex) wall, as a facade polygon in the x-z plane.
    const std::vector<Vec3d> loop = {{0, 0, 0}, {10, 0, 0}, {10, 0, 8},
                                     {4, 0, 8}, {4, 0, 5},  {0, 0, 5}};
    const auto triangles = triangulate_polygon(loop);
    ASSERT_EQ(triangles.size(), loop.size() - 2);
    double area = 0.0;
    const Vec3d polygon_normal = newell_normal(loop).normalized();
    for (const auto& t : triangles)
    {
        area += triangle_area(loop, t);
        const Vec3d n = OpenMesh::cross(loop[t[1]] - loop[t[0]], loop[t[2]] - loop[t[0]]);
        EXPECT_GT(OpenMesh::dot(n, polygon_normal), 0.0) << "triangle flipped";
    }
    EXPECT_NEAR(area, 10.0 * 5.0 + 6.0 * 3.0, 1e-9);
}

TEST(TriangulatePolygon, ClockwiseLoopKeepsItsOrientation)
{
    const std::vector<Vec3d> loop = {{0, 0, 0}, {0, 4, 0}, {2, 2, 0}, {4, 4, 0}, {4, 0, 0}};
    const auto triangles = triangulate_polygon(loop);
    ASSERT_EQ(triangles.size(), 3U);
    double area = 0.0;
    for (const auto& t : triangles)
    {
        const Vec3d n = OpenMesh::cross(loop[t[1]] - loop[t[0]], loop[t[2]] - loop[t[0]]);
        EXPECT_LT(n[2], 0.0);
        area += triangle_area(loop, t);
    }
    EXPECT_NEAR(area, 16.0 - 4.0, 1e-9);
}

TEST(TriangulatePolygon, CollinearRunProducesNoOverlap)
{
    // A rectangle with extra vertices along one side: the area must be exact (no overlapping fans).
    const std::vector<Vec3d> loop = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0},
                                     {3, 0, 0}, {3, 1, 0}, {0, 1, 0}};
    const auto triangles = triangulate_polygon(loop);
    ASSERT_EQ(triangles.size(), 4U);
    double area = 0.0;
    for (const auto& t : triangles)
    {
        area += triangle_area(loop, t);
    }
    EXPECT_NEAR(area, 3.0, 1e-12);
}

}  // namespace
}  // namespace citylod
