// The exact clipping of triangles against footprint cells: pieces partition each triangle, lie
// inside their owner, and neighbouring triangles get the same cut points (no crack inside a
// building).

#include "../../../tiler/src/detail/overlay.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "../../../tiler/src/detail/building_soup.h"
#include "../../../tiler/src/detail/cells.h"
#include "city_fixture.h"

namespace citylod::tiler
{
namespace
{

using detail::Cell;
using detail::CellIndex;
using detail::Piece;
using detail::Ring;
using testing::Polygon2;

Ring ring_of(const Polygon2& polygon)
{
    Ring ring;
    for (const auto& p : polygon)
    {
        ring.points.push_back({p[0], p[1]});
    }
    return ring;
}

// Two touching rectangles (shared edge), an L shape, a rotated square with a square hole.
struct OverlayScene
{
    std::vector<std::vector<Polygon2>> polygons;  // per building: outer ring then holes
    CellIndex cells;
};

OverlayScene make_overlay_scene(double margin)
{
    OverlayScene scene;
    scene.polygons.push_back({testing::rectangle(2, 2, 8, 7)});
    scene.polygons.push_back({testing::rectangle(8, 2, 13, 7)});
    scene.polygons.push_back(
        {Polygon2{{2, 10}, {9, 10}, {9, 12.5}, {4.5, 12.5}, {4.5, 17}, {2, 17}}});
    scene.polygons.push_back({testing::rotated_rectangle(16, 14, 7, 7, 27.0),
                              testing::rotated_rectangle(16, 14, 2.5, 2.5, 27.0)});
    std::vector<Cell> cells;
    for (std::size_t b = 0; b < scene.polygons.size(); ++b)
    {
        Cell cell;
        cell.building = static_cast<std::int32_t>(b);
        for (const Polygon2& polygon : scene.polygons[b])
        {
            cell.rings.push_back(ring_of(polygon));
        }
        cells.push_back(cell);
    }
    if (margin > 0.0)
    {
        // A crude buffer for the test: the bbox grown by the margin (priority 1).
        for (std::size_t b = 0; b < scene.polygons.size(); ++b)
        {
            double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
            for (const auto& p : scene.polygons[b][0])
            {
                x0 = std::min(x0, p[0]);
                y0 = std::min(y0, p[1]);
                x1 = std::max(x1, p[0]);
                y1 = std::max(y1, p[1]);
            }
            Cell cell;
            cell.building = static_cast<std::int32_t>(b);
            cell.priority = 1;
            cell.rings.push_back(
                ring_of(testing::rectangle(x0 - margin, y0 - margin, x1 + margin, y1 + margin)));
            cells.push_back(cell);
        }
    }
    scene.cells = CellIndex(std::move(cells));
    return scene;
}

// Even-odd inside over all rings (outer and holes).
bool inside(const std::vector<Polygon2>& rings, double x, double y)
{
    bool in = false;
    for (const Polygon2& ring : rings)
    {
        const std::size_t n = ring.size();
        for (std::size_t k = 0, prev = n - 1; k < n; prev = k++)
        {
            const auto& p = ring[k];
            const auto& q = ring[prev];
            if ((p[1] > y) != (q[1] > y) && x < p[0] + (y - p[1]) * (q[0] - p[0]) / (q[1] - p[1]))
            {
                in = !in;
            }
        }
    }
    return in;
}

double outline_distance(const std::vector<Polygon2>& rings, double x, double y)
{
    double best = 1e300;
    for (const Polygon2& ring : rings)
    {
        for (std::size_t k = 0; k < ring.size(); ++k)
        {
            const auto& a = ring[k];
            const auto& b = ring[(k + 1) % ring.size()];
            const double dx = b[0] - a[0];
            const double dy = b[1] - a[1];
            const double t =
                std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
            best = std::min(best, std::hypot(a[0] + t * dx - x, a[1] + t * dy - y));
        }
    }
    return best;
}

double polygon_area(const std::vector<Vec3d>& polygon)
{
    Vec3d sum(0, 0, 0);
    for (std::size_t i = 1; i + 1 < polygon.size(); ++i)
    {
        sum += OpenMesh::cross(polygon[i] - polygon[0], polygon[i + 1] - polygon[0]);
    }
    return 0.5 * sum.norm();
}

TEST(Overlay, PiecesPartitionTheTriangleAndLieInsideTheirOwner)
{
    const OverlayScene scene = make_overlay_scene(0.0);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> coord(0.0, 20.0);
    std::uniform_real_distribution<double> height(0.0, 6.0);
    std::vector<Piece> pieces;
    int cut_triangles = 0;
    for (int trial = 0; trial < 3000; ++trial)
    {
        Vec3d a(coord(rng), coord(rng), height(rng));
        Vec3d b(coord(rng), coord(rng), height(rng));
        Vec3d c(coord(rng), coord(rng), height(rng));
        if (trial % 3 == 0)
        {
            // A facade: vertical, projecting to a segment.
            c = Vec3d(a[0] + 0.37 * (b[0] - a[0]), a[1] + 0.37 * (b[1] - a[1]), height(rng) + 3.0);
        }
        const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
        if (area < 1e-3)
        {
            continue;
        }
        pieces.clear();
        detail::overlay_triangle(a, b, c, scene.cells, pieces);
        cut_triangles += pieces.size() > 1 ? 1 : 0;
        double sum = 0.0;
        const Vec3d normal = OpenMesh::cross(b - a, c - a).normalized();
        for (const Piece& piece : pieces)
        {
            sum += polygon_area(piece.polygon);
            for (const Vec3d& p : piece.polygon)
            {
                ASSERT_NEAR(OpenMesh::dot(p - a, normal), 0.0, 1e-9) << "off the triangle's plane";
                if (piece.owner >= 0)
                {
                    const auto& rings = scene.polygons[static_cast<std::size_t>(piece.owner)];
                    EXPECT_TRUE(inside(rings, p[0], p[1]) ||
                                outline_distance(rings, p[0], p[1]) <= 1e-3)
                        << "piece corner outside its owner " << piece.owner;
                }
                else
                {
                    for (const auto& rings : scene.polygons)
                    {
                        // Remainder pieces reach outlines, never the inside of a footprint.
                        EXPECT_FALSE(inside(rings, p[0], p[1]) &&
                                     outline_distance(rings, p[0], p[1]) > 1e-6);
                    }
                }
            }
        }
        ASSERT_NEAR(sum, area, 1e-9 * area) << "trial " << trial;
    }
    EXPECT_GT(cut_triangles, 500);  // the scene really cuts
}

// A terrain-like surface (a bumpy grid with a vertical step) overlaid triangle by triangle: each
// owner's pieces weld into a mesh whose borders lie on the outlines only, so neighbouring
// triangles agreed on every cut point.
TEST(Overlay, NeighbouringTrianglesShareTheirCutPoints)
{
    for (const double margin : {0.0, 0.6})
    {
        const OverlayScene scene = make_overlay_scene(margin);
        testing::TriList surface;
        const int n = 40;
        const double size = 21.0;
        const auto z = [](double x, double y) { return 0.3 * std::sin(x) * std::cos(0.7 * y); };
        for (int j = 0; j < n; ++j)
        {
            for (int i = 0; i < n; ++i)
            {
                const double x0 = -0.5 + size * i / n;
                const double x1 = -0.5 + size * (i + 1) / n;
                const double y0 = -0.5 + size * j / n;
                const double y1 = -0.5 + size * (j + 1) / n;
                const Vec3d p00(x0, y0, z(x0, y0));
                const Vec3d p10(x1, y0, z(x1, y0));
                const Vec3d p11(x1, y1, z(x1, y1));
                const Vec3d p01(x0, y1, z(x0, y1));
                surface.push_back({p00, p10, p11});
                surface.push_back({p00, p11, p01});
            }
        }
        // A vertical wall across the scene (crossing outlines and the shared edge at x = 8).
        testing::add_grid(surface, Vec3d(1.3, 4.4, 0.5), Vec3d(15.0, 1.1, 0.0), Vec3d(0, 0, 4.0),
                          30, 8);

        const std::size_t owners = scene.polygons.size() + 1;
        std::vector<detail::BuildingSoup> soups(owners);
        std::vector<Piece> pieces;
        std::vector<std::array<Vec3d, 3>> triangles;
        double total = 0.0;
        double split = 0.0;
        for (const auto& t : surface)
        {
            total += 0.5 * OpenMesh::cross(t[1] - t[0], t[2] - t[0]).norm();
            pieces.clear();
            detail::overlay_triangle(t[0], t[1], t[2], scene.cells, pieces);
            for (const Piece& piece : pieces)
            {
                triangles.clear();
                detail::triangulate_piece(piece.polygon, triangles);
                for (const auto& q : triangles)
                {
                    soups[static_cast<std::size_t>(piece.owner + 1)].add_triangle(q[0], q[1], q[2]);
                    split += 0.5 * OpenMesh::cross(q[1] - q[0], q[2] - q[0]).norm();
                }
            }
        }
        EXPECT_NEAR(split, total, 1e-9 * total);
        for (std::size_t o = 1; o < owners; ++o)
        {
            Result<BuildingMesh> built = soups[o].finish("owner", {0, 0, 0}, false);
            ASSERT_TRUE(built) << built.status.detail;
            const Mesh& mesh = built->mesh;
            const auto& rings = scene.polygons[o - 1];
            for (auto v : mesh.vertices())
            {
                if (!mesh.is_boundary(v))
                {
                    continue;
                }
                const Vec3d p = mesh.point(v) + mesh_origin(mesh);
                const bool on_outline = outline_distance(rings, p[0], p[1]) <= 1e-3;
                // With a margin the building reaches out to its buffer (a box here).
                const bool on_wall_edge =
                    std::abs(p[2] - 0.5) < 1e-9 || std::abs(p[2] - 4.5) < 1e-9;
                const bool on_terrain_edge =
                    std::abs(p[0] + 0.5) < 1e-9 || std::abs(p[0] - 20.5) < 1e-9 ||
                    std::abs(p[1] + 0.5) < 1e-9 || std::abs(p[1] - 20.5) < 1e-9;
                if (margin == 0.0)
                {
                    EXPECT_TRUE(on_outline || on_wall_edge || on_terrain_edge)
                        << "crack inside building " << (o - 1) << " at " << p[0] << "," << p[1]
                        << "," << p[2];
                }
            }
        }
    }
}

}  // namespace
}  // namespace citylod::tiler
