// read_soup against read_mesh: the same vertices, faces (corner order), boundary, origin, report
// and errors, on the fixtures and on inputs that exercise every repair (the tiler relies on this
// to give byte-identical cities whichever reader it uses).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

void expect_same_report(const LoadReport& a, const LoadReport& b)
{
    EXPECT_EQ(a.format, b.format);
    EXPECT_EQ(a.input_vertices, b.input_vertices);
    EXPECT_EQ(a.input_faces, b.input_faces);
    EXPECT_EQ(a.welded_vertices, b.welded_vertices);
    EXPECT_EQ(a.polygons_triangulated, b.polygons_triangulated);
    EXPECT_EQ(a.repeated_corners_removed, b.repeated_corners_removed);
    EXPECT_EQ(a.degenerate_faces, b.degenerate_faces);
    EXPECT_EQ(a.duplicate_faces, b.duplicate_faces);
    EXPECT_EQ(a.faces_flipped, b.faces_flipped);
    EXPECT_EQ(a.non_manifold_edges, b.non_manifold_edges);
    EXPECT_EQ(a.non_orientable_edges, b.non_orientable_edges);
    EXPECT_EQ(a.non_manifold_vertices, b.non_manifold_vertices);
    EXPECT_EQ(a.vertices_added_by_split, b.vertices_added_by_split);
    EXPECT_EQ(a.unreferenced_vertices, b.unreferenced_vertices);
    EXPECT_EQ(a.faces_detached, b.faces_detached);
    EXPECT_EQ(a.materials, b.materials);
    EXPECT_EQ(a.groups, b.groups);
    EXPECT_EQ(a.ignored_statements, b.ignored_statements);
    EXPECT_EQ(a.ignored_elements, b.ignored_elements);
    EXPECT_EQ(a.had_texcoords, b.had_texcoords);
    EXPECT_EQ(a.had_normals, b.had_normals);
}

// Both readers on one file; returns whether they succeeded, so callers can assert which they
// expected.
bool expect_same_reading(const std::filesystem::path& path, const ReadOptions& options = {})
{
    SCOPED_TRACE(path.string());
    const Result<LoadedMesh> mesh = read_mesh(path, options);
    const Result<LoadedSoup> soup = read_soup(path, options);
    EXPECT_EQ(mesh.ok(), soup.ok());
    EXPECT_EQ(mesh.status.code, soup.status.code);
    EXPECT_EQ(mesh.status.detail, soup.status.detail);
    if (!mesh.ok() || !soup.ok())
    {
        return false;
    }
    const Mesh& m = mesh->mesh;
    const Vec3d origin = mesh_origin(m);
    for (int k = 0; k < 3; ++k)
    {
        EXPECT_EQ(soup->origin[k], origin[k]);
    }
    EXPECT_EQ(soup->points.size(), m.n_vertices());
    EXPECT_EQ(soup->triangles.size(), m.n_faces());
    if (soup->points.size() != m.n_vertices() || soup->triangles.size() != m.n_faces())
    {
        return true;
    }
    std::vector<std::uint32_t> boundary;
    for (auto v : m.vertices())
    {
        const Vec3d& p = m.point(v);
        const Vec3d& q = soup->points[static_cast<std::size_t>(v.idx())];
        EXPECT_TRUE(p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) << "vertex " << v.idx();
        if (m.is_boundary(v))
        {
            boundary.push_back(static_cast<std::uint32_t>(v.idx()));
        }
    }
    EXPECT_EQ(soup->boundary_vertices, boundary);
    for (auto f : m.faces())
    {
        std::array<std::uint32_t, 3> corners{};
        std::size_t k = 0;
        for (auto v : m.fv_range(f))
        {
            corners[k++] = static_cast<std::uint32_t>(v.idx());
        }
        EXPECT_EQ(soup->triangles[static_cast<std::size_t>(f.idx())], corners)
            << "face " << f.idx();
    }
    expect_same_report(mesh->report, soup->report);
    return true;
}

std::string obj_of(const std::vector<Vec3d>& points,
                   const std::vector<std::vector<std::uint32_t>>& faces)
{
    std::string text;
    char line[128];
    for (const Vec3d& p : points)
    {
        std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
        text += line;
    }
    for (const auto& face : faces)
    {
        text += "f";
        for (std::uint32_t v : face)
        {
            text += " " + std::to_string(v + 1);
        }
        text += "\n";
    }
    return text;
}

// An n x n grid of quads at UTM-like coordinates with a hole, some faces flipped and a fin: open
// borders (outer and hole), orientation repair, polygon triangulation and a non-manifold edge.
std::string awkward_grid(int n)
{
    std::vector<Vec3d> points;
    for (int j = 0; j <= n; ++j)
    {
        for (int i = 0; i <= n; ++i)
        {
            points.emplace_back(500000.0 + 0.3 * i, 5700000.0 + 0.3 * j,
                                40.0 + 0.01 * ((i * j) % 7));
        }
    }
    const auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
    std::vector<std::vector<std::uint32_t>> faces;
    for (int j = 0; j < n; ++j)
    {
        for (int i = 0; i < n; ++i)
        {
            if (i == n / 2 && j == n / 2)
            {
                continue;  // the hole
            }
            std::vector<std::uint32_t> quad{at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
            if ((i + 2 * j) % 5 == 0)
            {
                std::reverse(quad.begin(), quad.end());
            }
            faces.push_back(quad);
        }
    }
    points.emplace_back(500000.45, 5700000.3, 45.0);  // a fin on an inner edge
    faces.push_back({at(1, 1), at(2, 1), static_cast<std::uint32_t>(points.size() - 1)});
    return obj_of(points, faces);
}

TEST(ReadSoup, GivesReadMeshsTrianglesOnTheFixtures)
{
    const std::filesystem::path data = std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "io";
    EXPECT_TRUE(expect_same_reading(data / "cube_forms.obj"));
    EXPECT_TRUE(expect_same_reading(data / "house_comments.off"));
    EXPECT_TRUE(expect_same_reading(data / "cube_forms.obj", {.recentre = false}));
}

TEST(ReadSoup, GivesReadMeshsTrianglesOnAnOpenRepairedGrid)
{
    const io_test::ScratchDir dir;
    const auto path = dir.write("grid.obj", awkward_grid(12));
    ASSERT_TRUE(expect_same_reading(path));
    const Result<LoadedSoup> soup = read_soup(path);
    ASSERT_TRUE(soup.ok());
    // The inputs this test is for: every repair happened and there is a boundary to report.
    EXPECT_GT(soup->report.faces_flipped, 0U);
    EXPECT_GT(soup->report.polygons_triangulated, 0U);
    EXPECT_EQ(soup->report.non_manifold_edges, 1U);
    EXPECT_FALSE(soup->boundary_vertices.empty());
    EXPECT_LT(soup->boundary_vertices.size(), soup->points.size());
    EXPECT_NE(soup->origin[0], 0.0);
    EXPECT_TRUE(expect_same_reading(path, {.weld_tolerance_m = 0.05}));
}

TEST(ReadSoup, GivesReadMeshsTrianglesOnAClosedCleanMesh)
{
    const io_test::ScratchDir dir;
    // A tetrahedron: no boundary at all, and the direct path (no cut edge) is taken.
    const auto path = dir.write("tet.obj", obj_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                                  {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}));
    ASSERT_TRUE(expect_same_reading(path));
    const Result<LoadedSoup> soup = read_soup(path);
    ASSERT_TRUE(soup.ok());
    EXPECT_TRUE(soup->boundary_vertices.empty());
    EXPECT_EQ(soup->triangles.size(), 4U);
}

TEST(ReadSoup, GivesReadMeshsTrianglesOnBowtiesAndAMoebiusStrip)
{
    const io_test::ScratchDir dir;
    const auto bowtie = dir.write(
        "bowtie.obj",
        obj_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, -1, 0}},
               {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 6}}));
    EXPECT_TRUE(expect_same_reading(bowtie));
    std::vector<Vec3d> points;
    std::vector<std::vector<std::uint32_t>> faces;
    constexpr int kSegments = 10;
    for (int i = 0; i < kSegments; ++i)
    {
        const double t = 2.0 * M_PI * i / kSegments;
        const Vec3d centre(5.0 * std::cos(t), 5.0 * std::sin(t), 0.0);
        const Vec3d offset = Vec3d(std::cos(t), std::sin(t), 0.0) * std::cos(t / 2) +
                             Vec3d(0, 0, 1) * std::sin(t / 2);
        points.push_back(centre + offset);
        points.push_back(centre - offset);
    }
    for (std::uint32_t i = 0; i < kSegments; ++i)
    {
        const bool last = i + 1 == kSegments;
        const std::uint32_t c = last ? 1U : 2 * (i + 1);
        const std::uint32_t d = last ? 0U : 2 * (i + 1) + 1;
        faces.push_back({2 * i, c, d});
        faces.push_back({2 * i, d, 2 * i + 1});
    }
    const auto strip = dir.write("moebius.obj", obj_of(points, faces));
    ASSERT_TRUE(expect_same_reading(strip));
    EXPECT_GE(read_soup(strip)->report.non_orientable_edges, 1U);
}

TEST(ReadSoup, FailsLikeReadMeshWithOneLineNamingTheFile)
{
    const io_test::ScratchDir dir;
    const std::vector<std::filesystem::path> bad = {
        dir.write("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"),
        dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
        dir.write("huge.obj", "v 0 0 0\nv 1e16 0 0\nv 0 1 0\nf 1 2 3\n"),
        dir.write("empty.obj", "\n\n"),
        dir.write("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
        dir.write("two_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
        dir.write("mesh.xyz", "v 0 0 0\n"),
        dir / "missing.obj",
        dir.path(),
    };
    for (const auto& path : bad)
    {
        EXPECT_FALSE(expect_same_reading(path));
        const Result<LoadedSoup> soup = read_soup(path);
        EXPECT_FALSE(soup.ok()) << path;
        EXPECT_EQ(soup.status.detail.rfind(path.string() + ":", 0), 0U) << soup.status.detail;
        EXPECT_EQ(soup.status.detail.find('\n'), std::string::npos) << soup.status.detail;
    }
    const Result<LoadedSoup> bad_options = read_soup(
        dir.write("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), {.weld_tolerance_m = -1.0});
    EXPECT_EQ(bad_options.status.code, Errc::bad_params);
}

}  // namespace
}  // namespace citylod
