#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"
#include "mesh_checks.h"

namespace citylod
{
namespace
{

PolygonSoup make_soup(std::vector<Vec3d> points,
                      const std::vector<std::vector<std::uint32_t>>& faces)
{
    PolygonSoup soup;
    soup.points = std::move(points);
    for (const auto& f : faces)
    {
        soup.add_face(f);
    }
    return soup;
}

Result<LoadedMesh> build(const PolygonSoup& soup, const ReadOptions& options = {})
{
    return build_mesh(soup, "soup", options);
}

std::vector<Vec3d> cube_points()
{
    return {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
}

std::vector<std::vector<std::uint32_t>> cube_triangle_indices()
{
    return {{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
            {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
}

// The faces around an edge between two input vertices, found by position in the output mesh.
int faces_on_edge_between(const Mesh& mesh, const Vec3d& a, const Vec3d& b)
{
    int count = 0;
    for (auto e : mesh.edges())
    {
        const Vec3d p = mesh.point(e.v0());
        const Vec3d q = mesh.point(e.v1());
        if ((p == a && q == b) || (p == b && q == a))
        {
            count += (e.h0().face().is_valid() ? 1 : 0) + (e.h1().face().is_valid() ? 1 : 0);
        }
    }
    return count;
}

TEST(BuildMesh, ExactWeldSharesEdgesAndTreatsSignedZerosAsEqual)
{
    const auto loaded =
        build(make_soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {-0.0, 1, 0}},
                        {{0, 1, 2}, {3, 4, 5}}),
              {.recentre = false});
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->report.welded_vertices, 2U);
    EXPECT_EQ(loaded->mesh.n_vertices(), 4U);
    EXPECT_EQ(loaded->mesh.n_faces(), 2U);
    EXPECT_EQ(loaded->mesh.n_edges(), 5U);
}

TEST(BuildMesh, NearWeldMergesChainsIntoTheLowestIndex)
{
    // Two triangles whose shared corners are 0.4 mm apart, and a third corner chain 0, 8, 9 spaced
    // 0.6 mm: with a 1 mm tolerance the whole chain merges into vertex 0 (lowest index wins).
    const std::vector<Vec3d> points = {
        {0, 0, 0}, {1, 0, 0}, {0, 1, 0},      {1.0004, 0, 0},   {1, 1, 0},   {0, 1.0004, 0},
        {2, 0, 0}, {2, 1, 0}, {0.0006, 0, 0}, {0.0012, 0, 0.0}, {0.5, -1, 0}};
    const PolygonSoup soup = make_soup(points, {{0, 1, 2}, {3, 4, 5}, {1, 6, 7, 4}, {9, 10, 3}});

    const auto exact = build(soup, {.recentre = false});
    ASSERT_TRUE(exact.ok()) << exact.status.detail;
    EXPECT_EQ(exact->report.welded_vertices, 0U);

    const auto loaded = build(soup, {.weld_tolerance_m = 1e-3, .recentre = false});
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->report.welded_vertices, 4U);  // 3 -> 1, 5 -> 2, 8 -> 0, 9 -> 0
    EXPECT_EQ(loaded->report.unreferenced_vertices, 0U);
    const Mesh& mesh = loaded->mesh;
    EXPECT_EQ(mesh.n_faces(), 5U);
    EXPECT_EQ(mesh.n_vertices(), 7U);  // 0 1 2 4 6 7 10
    io_test::expect_manifold(mesh);
    std::set<std::array<double, 3>> positions;
    for (auto v : mesh.vertices())
    {
        const Vec3d p = mesh.point(v);
        positions.insert({p[0], p[1], p[2]});
    }
    EXPECT_TRUE(positions.count({1.0, 0.0, 0.0}) == 1 && positions.count({0.0, 1.0, 0.0}) == 1 &&
                positions.count({0.0, 0.0, 0.0}) == 1)
        << "merged vertices keep the position of the lowest index";
    EXPECT_EQ(positions.count({1.0004, 0.0, 0.0}), 0U);
}

TEST(BuildMesh, RepeatedCornersAndDegenerateFacesAreCounted)
{
    const std::vector<Vec3d> points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0},
                                       {0, 1, 0}, {2, 0, 0}, {3, 0, 0}};
    const auto loaded =
        build(make_soup(points, {
                                    {0, 1, 1, 2, 3, 0},  // quad with a repeat and a closing corner
                                    {0, 0, 1},           // two distinct corners left
                                    {1, 4, 5},           // collinear: zero area
                                    {4, 5, 4},           // repeat with the wrap-around
                                }));
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const LoadReport& r = loaded->report;
    EXPECT_EQ(r.repeated_corners_removed, 4U);
    EXPECT_EQ(r.degenerate_faces, 3U);
    EXPECT_EQ(r.polygons_triangulated, 1U);
    EXPECT_EQ(r.unreferenced_vertices, 2U);  // 4 and 5 were only used by degenerate faces
    EXPECT_EQ(loaded->mesh.n_faces(), 2U);
    EXPECT_EQ(loaded->mesh.n_vertices(), 4U);
    EXPECT_NEAR(surface_area(loaded->mesh), 1.0, 1e-12);
}

TEST(BuildMesh, DuplicateFacesInEitherOrientationAreCounted)
{
    const std::vector<Vec3d> points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0},
                                       {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    const auto loaded = build(make_soup(points, {
                                                    {1, 4, 5, 2},
                                                    {0, 1, 2},
                                                    {2, 1, 0},     // reversed
                                                    {1, 2, 0},     // rotated
                                                    {5, 4, 1, 2},  // the quad, reversed and rotated
                                                    {0, 2, 3},
                                                    {0, 1, 2},  // plain repeat
                                                }));
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->report.duplicate_faces, 4U);
    EXPECT_EQ(loaded->mesh.n_faces(), 4U);
    EXPECT_NEAR(surface_area(loaded->mesh), 2.0, 1e-12);
    io_test::expect_manifold(loaded->mesh);
}

TEST(BuildMesh, InconsistentOrientationIsRepairedByFlippingTheMinority)
{
    auto faces = cube_triangle_indices();
    for (std::size_t f : {1U, 6U, 11U})
    {
        std::reverse(faces[f].begin(), faces[f].end());
    }
    const auto outward = build(make_soup(cube_points(), faces));
    ASSERT_TRUE(outward.ok()) << outward.status.detail;
    EXPECT_EQ(outward->report.faces_flipped, 3U);
    EXPECT_NEAR(testing::signed_volume(outward->mesh), 1.0, 1e-12);
    io_test::expect_face_normals(outward->mesh);

    // When most faces point inwards, that is the orientation kept: still only the minority flips.
    for (auto& f : faces)
    {
        std::reverse(f.begin(), f.end());
    }
    const auto inward = build(make_soup(cube_points(), faces));
    ASSERT_TRUE(inward.ok()) << inward.status.detail;
    EXPECT_EQ(inward->report.faces_flipped, 3U);
    EXPECT_NEAR(testing::signed_volume(inward->mesh), -1.0, 1e-12);
}

// Faces f0.. fk-1 around the edge a-b, each with its own apex; forward[i] says whether f_i runs
// a->b.
PolygonSoup fin_soup(const std::vector<bool>& forward)
{
    std::vector<Vec3d> points = {{0, 0, 0}, {1, 0, 0}};
    std::vector<std::vector<std::uint32_t>> faces;
    for (std::size_t i = 0; i < forward.size(); ++i)
    {
        const double angle =
            2.0 * M_PI * static_cast<double>(i) / static_cast<double>(forward.size());
        points.emplace_back(0.5, std::cos(angle), std::sin(angle));
        const auto apex = static_cast<std::uint32_t>(points.size() - 1);
        faces.push_back(forward[i] ? std::vector<std::uint32_t>{0, 1, apex}
                                   : std::vector<std::uint32_t>{1, 0, apex});
    }
    return make_soup(points, faces);
}

void expect_no_face_lost(const PolygonSoup& soup, const Result<LoadedMesh>& loaded)
{
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->mesh.n_faces(), soup.face_count());
    EXPECT_NEAR(surface_area(loaded->mesh), io_test::soup_area(soup), 1e-9);
    EXPECT_EQ(loaded->report.faces_detached, 0U);
    io_test::expect_manifold(loaded->mesh);
    io_test::expect_face_normals(loaded->mesh);
}

TEST(BuildMesh, EdgeSharedByThreeFacesIsSplitWithoutLosingFaces)
{
    const PolygonSoup soup = fin_soup({true, false, true});
    const auto loaded = build(soup, {.recentre = false});
    expect_no_face_lost(soup, loaded);
    EXPECT_EQ(loaded->report.non_manifold_edges, 1U);
    EXPECT_EQ(loaded->report.vertices_added_by_split, 2U);  // the cut-off face's copies of a and b
    EXPECT_EQ(loaded->report.non_manifold_vertices, 2U);
    EXPECT_EQ(faces_on_edge_between(loaded->mesh, {0, 0, 0}, {1, 0, 0}), 3);
}

TEST(BuildMesh, EdgeSharedByFourFacesIsSplitWithoutLosingFaces)
{
    const PolygonSoup soup = fin_soup({true, false, true, false});
    const auto loaded = build(soup, {.recentre = false});
    expect_no_face_lost(soup, loaded);
    EXPECT_EQ(loaded->report.non_manifold_edges, 1U);
    EXPECT_EQ(loaded->report.vertices_added_by_split, 4U);
}

TEST(BuildMesh, NonManifoldEdgeKeepsTheFirstConsistentPairConnected)
{
    // f0 and f1 run the same way along the edge, f2 the other way: the pair kept is (f0, f2).
    const PolygonSoup soup = fin_soup({true, true, false});
    const auto loaded = build(soup, {.recentre = false});
    expect_no_face_lost(soup, loaded);
    EXPECT_EQ(loaded->report.faces_flipped, 0U);
    const Mesh& mesh = loaded->mesh;
    const FaceHandle f0(0);
    const FaceHandle f2(2);
    bool adjacent = false;
    for (auto h : mesh.fh_range(f0))
    {
        adjacent = adjacent || mesh.face_handle(mesh.opposite_halfedge_handle(h)) == f2;
    }
    EXPECT_TRUE(adjacent);
}

TEST(BuildMesh, BowtieVertexGetsOneCopyPerFan)
{
    // Two fans of two triangles each meet only at vertex 0.
    const PolygonSoup soup =
        make_soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, -1, 0}},
                  {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 6}});
    const auto loaded = build(soup, {.recentre = false});
    expect_no_face_lost(soup, loaded);
    EXPECT_EQ(loaded->report.non_manifold_vertices, 1U);
    EXPECT_EQ(loaded->report.vertices_added_by_split, 1U);
    EXPECT_EQ(loaded->mesh.n_vertices(), 8U);
}

TEST(BuildMesh, MoebiusStripIsCutWhereItCannotBeOriented)
{
    constexpr int kSegments = 12;
    std::vector<Vec3d> points;
    for (int i = 0; i < kSegments; ++i)
    {
        const double t = 2.0 * M_PI * i / kSegments;
        const double twist = t / 2.0;
        const Vec3d centre(5.0 * std::cos(t), 5.0 * std::sin(t), 0.0);
        const Vec3d radial(std::cos(t), std::sin(t), 0.0);
        const Vec3d offset = radial * std::cos(twist) + Vec3d(0, 0, 1) * std::sin(twist);
        points.push_back(centre + offset);
        points.push_back(centre - offset);
    }
    std::vector<std::vector<std::uint32_t>> faces;
    for (std::uint32_t i = 0; i < kSegments; ++i)
    {
        const std::uint32_t a = 2 * i;
        const std::uint32_t b = 2 * i + 1;
        const bool last = i + 1 == kSegments;
        // The last segment joins the strip to itself the other way round: the half twist.
        const std::uint32_t c = last ? 1U : 2 * (i + 1);
        const std::uint32_t d = last ? 0U : 2 * (i + 1) + 1;
        faces.push_back({a, c, d});
        faces.push_back({a, d, b});
    }
    const PolygonSoup soup = make_soup(points, faces);
    const auto loaded = build(soup);
    expect_no_face_lost(soup, loaded);
    EXPECT_GE(loaded->report.non_orientable_edges, 1U);
}

// Three sheets share a spine of three edges. Sheet A runs forward, B and C backward, and the face
// order makes the kept pair (A, C) on the first and last spine edge but (A, B) on the middle one.
// C's middle face is then cut off the middle edge but still joined to A's vertex copies around both
// of its ends, which the repair must resolve by splitting further.
TEST(BuildMesh, SheetsOnASpineWithChangingPairsStayWhole)
{
    std::vector<Vec3d> points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    const std::array<Vec3d, 3> directions = {Vec3d(0, 1, 0), Vec3d(0, -1, 0.2), Vec3d(0, 0.3, 1)};
    std::array<std::array<std::uint32_t, 3>, 3> apex{};
    for (std::size_t k = 0; k < 3; ++k)
    {
        for (std::size_t j = 0; j < 3; ++j)
        {
            points.push_back(Vec3d(static_cast<double>(j) + 0.5, 0, 0) + directions[k]);
            apex[k][j] = static_cast<std::uint32_t>(points.size() - 1);
        }
    }
    const auto spine_face = [&](std::size_t k, std::uint32_t j)
    {
        const std::vector<std::uint32_t> f = {j, j + 1, apex[k][j]};
        return k == 0 ? f : std::vector<std::uint32_t>{f[1], f[0], f[2]};
    };
    std::vector<std::vector<std::uint32_t>> faces;
    const std::array<std::array<std::size_t, 3>, 3> order = {{{0, 2, 1}, {0, 1, 2}, {0, 2, 1}}};
    for (std::uint32_t j = 0; j < 3; ++j)
    {
        for (std::size_t k : order[j])
        {
            faces.push_back(spine_face(k, j));
        }
    }
    for (std::size_t k = 0; k < 3; ++k)
    {
        for (std::uint32_t j = 1; j < 3; ++j)
        {
            // Keeps each sheet one continuous surface around the inner spine vertices.
            const std::vector<std::uint32_t> f = {j, apex[k][j], apex[k][j - 1]};
            faces.push_back(k == 0 ? f : std::vector<std::uint32_t>{f[0], f[2], f[1]});
        }
    }
    const PolygonSoup soup = make_soup(points, faces);
    const auto loaded = build(soup, {.recentre = false});
    expect_no_face_lost(soup, loaded);
    EXPECT_EQ(loaded->report.non_manifold_edges, 3U);
    EXPECT_EQ(loaded->report.faces_flipped, 0U);
}

// A seeded tangle of random triangles over few vertices: every kind of non-manifold edge and
// vertex at once. Whatever the mess, no face may be lost and the result must be a 2-manifold.
TEST(BuildMesh, RandomTanglesLoseNoFace)
{
    for (std::uint64_t seed = 1; seed <= 6; ++seed)
    {
        std::uint64_t state = seed * 0x9E3779B97F4A7C15ULL;
        const auto next = [&](std::uint32_t bound)
        {
            state = state * 6364136223846793005ULL + 1442695040888963407ULL;
            return static_cast<std::uint32_t>((state >> 33U) % bound);
        };
        std::vector<Vec3d> points;
        for (int i = 0; i < 30; ++i)
        {
            points.emplace_back(next(1000) * 1e-2, next(1000) * 1e-2, next(1000) * 1e-2);
        }
        std::vector<std::vector<std::uint32_t>> faces;
        std::set<std::array<std::uint32_t, 3>> unique;
        for (int f = 0; f < 250; ++f)
        {
            const std::uint32_t a = next(30);
            const std::uint32_t b = next(30);
            const std::uint32_t c = next(30);
            if (a == b || b == c || a == c)
            {
                continue;
            }
            faces.push_back({a, b, c});
            std::array<std::uint32_t, 3> key = {a, b, c};
            std::sort(key.begin(), key.end());
            unique.insert(key);
        }
        const PolygonSoup soup = make_soup(points, faces);
        const auto loaded = build(soup);
        ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
        const LoadReport& r = loaded->report;
        SCOPED_TRACE("seed " + std::to_string(seed));
        // Every input face is in the mesh or counted as dropped, and only duplicates were dropped
        // as such (degenerate faces are counted first, so a degenerate repeat is not a duplicate).
        EXPECT_EQ(loaded->mesh.n_faces() + r.degenerate_faces + r.duplicate_faces, faces.size());
        EXPECT_LE(loaded->mesh.n_faces(), unique.size());
        EXPECT_GE(loaded->mesh.n_faces() + r.degenerate_faces, unique.size());
        EXPECT_EQ(r.faces_detached, 0U);
        EXPECT_GT(r.non_manifold_edges, 0U);
        io_test::expect_manifold(loaded->mesh);
    }
}

TEST(BuildMesh, OriginIsTheRoundedBoxCentreOfTheUsedVertices)
{
    const PolygonSoup soup = make_soup({{391200.4, 5812300.2, 11.0},
                                        {391210.4, 5812300.2, 11.0},
                                        {391200.4, 5812310.2, 12.0},
                                        {-1e9, 0, 0}},
                                       {{0, 1, 2}});
    const auto loaded = build(soup);
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(mesh_origin(loaded->mesh),
              Vec3d(391205.0, 5812305.0, 12.0));  // 11.5 rounds away from zero
    EXPECT_EQ(loaded->report.unreferenced_vertices, 1U);
    for (auto v : loaded->mesh.vertices())
    {
        EXPECT_LT(loaded->mesh.point(v).norm(), 10.0);
    }

    const auto kept = build(soup, {.recentre = false});
    ASSERT_TRUE(kept.ok());
    EXPECT_EQ(mesh_origin(kept->mesh), Vec3d(0, 0, 0));
    EXPECT_EQ(kept->mesh.point(VertexHandle(0)), soup.points[0]);
}

TEST(BuildMesh, BadSoupsAndOptions)
{
    const std::vector<Vec3d> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const auto out_of_range = build(make_soup(points, {{0, 1, 5}}));
    EXPECT_EQ(out_of_range.status.code, Errc::parse_error);
    EXPECT_EQ(out_of_range.status.detail.rfind("soup: face 0: vertex index 5 out of range", 0), 0U)
        << out_of_range.status.detail;
    EXPECT_EQ(build(make_soup(points, {{0, 1}})).status.code, Errc::parse_error);
    EXPECT_EQ(
        build(make_soup({{0, 0, 0}, {1, std::nan(""), 0}, {0, 1, 0}}, {{0, 1, 2}})).status.code,
        Errc::invalid_geometry);
    EXPECT_EQ(build(make_soup(points, {})).status.code, Errc::empty_mesh);
    const auto all_degenerate = build(make_soup(points, {{0, 1, 1}, {0, 0, 0}}));
    EXPECT_EQ(all_degenerate.status.code, Errc::empty_mesh);
    EXPECT_NE(all_degenerate.status.detail.find("2 degenerate"), std::string::npos)
        << all_degenerate.status.detail;

    PolygonSoup broken = make_soup(points, {{0, 1, 2}});
    broken.offsets.back() = 7;
    EXPECT_EQ(build(broken).status.code, Errc::parse_error);

    EXPECT_EQ(validate(ReadOptions{.weld_tolerance_m = -1.0}).code, Errc::bad_params);
    EXPECT_EQ(
        validate(ReadOptions{.weld_tolerance_m = std::numeric_limits<double>::infinity()}).code,
        Errc::bad_params);
    EXPECT_EQ(build(make_soup(points, {{0, 1, 2}}), {.weld_tolerance_m = -1.0}).status.code,
              Errc::bad_params);
    EXPECT_TRUE(validate(ReadOptions{}).ok());
}

}  // namespace
}  // namespace citylod
