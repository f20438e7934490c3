// segment(): planar structure extraction on synthetic buildings with known planes.

#include "citylod/core/segment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "citylod/core/filter.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

#include "segment_support.h"

namespace citylod
{
namespace
{

using synth::Shape;

struct Segmented
{
    synth::SyntheticBuilding building;
    Mesh mesh;  // filtered (when asked) and projected
    Structure structure;
};

Segmented run(Shape shape, double noise, double edge_m, bool filtered,
              const SegmentParams& params = {}, std::uint64_t seed = 5)
{
    Segmented out;
    out.building = synth::make_building(
        {.shape = shape, .edge_length_m = edge_m, .noise_ratio = noise, .seed = seed});
    out.mesh = out.building.noisy;
    std::vector<Vec3d> normals;
    SegmentParams used = params;
    if (filtered)
    {
        auto report = filter(out.mesh);
        EXPECT_TRUE(report.ok()) << report.status.detail;
        if (report.ok())
        {
            normals = report->face_normals;
            used = segment_params_after_filter(used, *report);
        }
    }
    auto result = segment(out.mesh, normals, used);
    EXPECT_TRUE(result.ok()) << result.status.detail;
    if (result.ok())
    {
        out.structure = std::move(*result);
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// Validation

TEST(SegmentValidation, RejectsOutOfRangeParams)
{
    EXPECT_TRUE(validate(SegmentParams{}).ok());
    const auto rejected = [](SegmentParams p)
    {
        const Status s = validate(p);
        return !s.ok() && s.code == Errc::bad_params && !s.detail.empty();
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(rejected({.angle_tolerance_deg = 0.0}));
    EXPECT_TRUE(rejected({.angle_tolerance_deg = 90.0}));
    EXPECT_TRUE(rejected({.angle_tolerance_deg = nan}));
    EXPECT_TRUE(rejected({.min_region_area_m2 = -1.0}));
    EXPECT_TRUE(rejected({.min_region_width_m = std::numeric_limits<double>::infinity()}));
    EXPECT_TRUE(rejected({.fit_threshold_m = -0.1}));
    EXPECT_TRUE(rejected({.merge_angle_deg = 95.0}));
    EXPECT_TRUE(rejected({.merge_offset_m = nan}));
    EXPECT_TRUE(rejected({.projection_min_angle_deg = 0.0}));
    EXPECT_TRUE(rejected({.max_projection_m = -2.0}));
    EXPECT_TRUE(rejected({.seed_order = static_cast<SeedOrder>(7)}));
    // segment() runs the same validation.
    Mesh mesh = synth::make_building({.shape = Shape::flat, .edge_length_m = 2.0}).clean;
    const auto result = segment(mesh, {}, {.angle_tolerance_deg = -3.0});
    EXPECT_EQ(result.status.code, Errc::bad_params);
}

TEST(SegmentValidation, RejectsUnusableMeshes)
{
    Mesh empty;
    EXPECT_EQ(segment(empty, {}).status.code, Errc::empty_mesh);

    Mesh mesh = synth::make_building({.shape = Shape::flat, .edge_length_m = 2.0}).clean;
    const std::vector<Vec3d> too_few(mesh.n_faces() - 1, Vec3d(0, 0, 1));
    const auto mismatch = segment(mesh, too_few);
    EXPECT_EQ(mismatch.status.code, Errc::bad_params);
    EXPECT_NE(mismatch.status.detail.find("face normals"), std::string::npos);

    Mesh broken = mesh;
    broken.set_point(VertexHandle(3), Vec3d(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0));
    EXPECT_EQ(segment(broken, {}).status.code, Errc::invalid_geometry);

    Mesh collapsed;
    const VertexHandle a = collapsed.add_vertex(Vec3d(1, 1, 1));
    const VertexHandle b = collapsed.add_vertex(Vec3d(1, 1, 1));
    const VertexHandle c = collapsed.add_vertex(Vec3d(1, 1, 1));
    collapsed.add_face(a, b, c);
    EXPECT_EQ(segment(collapsed, {}).status.code, Errc::invalid_geometry);
}

// ---------------------------------------------------------------------------------------------
// Synthetic buildings with known planes, after filtering, at 0, 10 and 20 % noise.

struct PlanarCase
{
    Shape shape;
    double noise;
};

class SegmentPlanar : public ::testing::TestWithParam<PlanarCase>
{
};

// Planes of less than this are "small" below: the dormers' cheeks and fronts, the chimney (1.4-6
// m2, 30-150 faces).
constexpr double kSmallPlaneM2 = 10.0;

TEST_P(SegmentPlanar, FindsEveryTruePlaneOnce)
{
    const PlanarCase c = GetParam();
    const Segmented s = run(c.shape, c.noise, 0.5, /*filtered=*/true);
    const Structure& st = s.structure;
    ASSERT_EQ(st.face_region.size(), s.mesh.n_faces());
    const double e = s.building.mean_edge_length_m;
    // Issue #4's bound for every plane, small ones included: plane regularization (on by default)
    // gives the small planes their vertical, horizontal and main directions.
    const testing::Match m = testing::match_regions(s.building, st, kSmallPlaneM2);
    EXPECT_EQ(m.regions, m.patches) << "planes found vs truth";
    EXPECT_EQ(m.matched, m.patches) << "one-to-one matches";
    EXPECT_LT(m.max_normal_error_deg, 1.0) << "planes of 10 m2 and more";
    EXPECT_LT(m.max_small_normal_error_deg, 1.0) << "planes under 10 m2";
    EXPECT_LT(m.max_offset_error_m, 0.5 * e);
    // Labels: every matched region holds nearly all of its patch.
    EXPECT_GT(m.min_patch_coverage, 0.9);
    EXPECT_LT(static_cast<double>(st.stats.ungrouped_faces),
              0.01 * static_cast<double>(s.mesh.n_faces()));
}

INSTANTIATE_TEST_SUITE_P(
    Buildings, SegmentPlanar,
    ::testing::Values(PlanarCase{Shape::flat, 0.0}, PlanarCase{Shape::flat, 0.1},
                      PlanarCase{Shape::flat, 0.2}, PlanarCase{Shape::gable, 0.0},
                      PlanarCase{Shape::gable, 0.1}, PlanarCase{Shape::gable, 0.2},
                      PlanarCase{Shape::hip, 0.0}, PlanarCase{Shape::hip, 0.1},
                      PlanarCase{Shape::hip, 0.2}, PlanarCase{Shape::l_shape, 0.0},
                      PlanarCase{Shape::l_shape, 0.1}, PlanarCase{Shape::l_shape, 0.2},
                      PlanarCase{Shape::dormers, 0.0}, PlanarCase{Shape::dormers, 0.1},
                      PlanarCase{Shape::dormers, 0.2}),
    [](const auto& param_info)
    {
        return std::string(synth::to_string(param_info.param.shape)) + "_noise" +
               std::to_string(static_cast<int>(std::lround(param_info.param.noise * 100.0)));
    });

// The data limit without regularization: a small plane's normal is only as good as its noisy
// vertices allow. The labels are right (coverage), and a least-squares plane through ~30 vertices
// with 0.1 m noise over 1.5 m has a standard error of about 2.4 deg, so the small planes are held
// to a looser bound that grows with the noise.
TEST_P(SegmentPlanar, SmallPlanesAreNoiseLimitedWithoutRegularization)
{
    const PlanarCase c = GetParam();
    const Segmented s = run(c.shape, c.noise, 0.5, /*filtered=*/true, {.regularize = false});
    const Structure& st = s.structure;
    const double small_bound_deg = c.noise == 0.0 ? 1.0 : (c.noise <= 0.1 ? 2.5 : 8.0);
    const testing::Match m = testing::match_regions(s.building, st, kSmallPlaneM2);
    EXPECT_EQ(m.matched, m.patches) << "one-to-one matches";
    EXPECT_LT(m.max_normal_error_deg, 1.0) << "planes of 10 m2 and more";
    EXPECT_LT(m.max_small_normal_error_deg, small_bound_deg);
    EXPECT_GT(m.min_patch_coverage, 0.9);
    EXPECT_EQ(st.stats.planes_snapped_horizontal + st.stats.planes_snapped_vertical +
                  st.stats.planes_snapped_azimuth,
              0U);
}

// One seed per case above; here the dormer house, whose small planes are the hardest, over ten
// seeds. Seed 6 at 20 % had a dormer top whose interior (57 vertices, noise 0.059 m) came out 2.2
// deg off, 3.3 standard errors: a noise draw (the same vertices' raw noisy positions are 2.1 deg
// off) that the horizontal test's two-parameter bound (3.44) accepts and a one-parameter bound (3)
// did not.
class SegmentDormerSeeds : public ::testing::TestWithParam<std::tuple<double, std::uint64_t>>
{
};

TEST_P(SegmentDormerSeeds, EveryTruePlaneWithinOneDegree)
{
    const auto [noise, seed] = GetParam();
    const Segmented s = run(Shape::dormers, noise, 0.5, /*filtered=*/true, {}, seed);
    const testing::Match m = testing::match_regions(s.building, s.structure, kSmallPlaneM2);
    EXPECT_EQ(m.regions, m.patches) << "planes found vs truth";
    EXPECT_EQ(m.matched, m.patches) << "one-to-one matches";
    EXPECT_LT(m.max_normal_error_deg, 1.0) << "planes of 10 m2 and more";
    EXPECT_LT(m.max_small_normal_error_deg, 1.0) << "planes under 10 m2";
    EXPECT_LT(m.max_offset_error_m, 0.5 * s.building.mean_edge_length_m);
}

INSTANTIATE_TEST_SUITE_P(NoiseSeeds, SegmentDormerSeeds,
                         ::testing::Combine(::testing::Values(0.1, 0.2),
                                            ::testing::Range<std::uint64_t>(1, 11)),
                         [](const auto& param_info)
                         {
                             return "noise" +
                                    std::to_string(static_cast<int>(
                                        std::lround(std::get<0>(param_info.param) * 100.0))) +
                                    "_seed" + std::to_string(std::get<1>(param_info.param));
                         });

TEST(SegmentPlanar, FaceIndexSeedOrderFindsThePlanesToo)
{
    const Segmented s =
        run(Shape::hip, 0.1, 0.5, true, SegmentParams{.seed_order = SeedOrder::face_index});
    const testing::Match m = testing::match_regions(s.building, s.structure);
    EXPECT_EQ(m.regions, m.patches);
    EXPECT_EQ(m.matched, m.patches);
    EXPECT_LT(m.max_normal_error_deg, 1.0);
}

TEST(SegmentPlanar, PlaneNormalsPointOutOfTheSolid)
{
    // The L-shape is closed and consistently oriented outward; its regions' normals must follow
    // the faces, not the arbitrary sign of an eigenvector.
    const Segmented s = run(Shape::l_shape, 0.1, 0.5, true);
    const testing::TruthPatches truth = testing::truth_patches(s.building);
    for (const FaceHandle f : s.mesh.faces())
    {
        const auto fi = static_cast<std::size_t>(f.idx());
        const int r = s.structure.face_region[fi];
        const int p = truth.face_patch[fi];
        if (r < 0 || p < 0)
        {
            continue;
        }
        const Vec3d& truth_normal =
            s.building
                .planes[static_cast<std::size_t>(truth.patches[static_cast<std::size_t>(p)].plane)]
                .plane.normal;
        EXPECT_GT(OpenMesh::dot(s.structure.regions[static_cast<std::size_t>(r)].plane.normal,
                                truth_normal),
                  0.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Curved parts: many small planes or ungrouped faces, never one big plane far from its faces.

class SegmentCurved : public ::testing::TestWithParam<PlanarCase>
{
};

TEST_P(SegmentCurved, NoLargeRegionDeviatesFromItsFaces)
{
    const PlanarCase c = GetParam();
    const Segmented s = run(c.shape, c.noise, 0.5, true);
    const Structure& st = s.structure;
    const double e = s.building.mean_edge_length_m;
    double curved_area = 0.0;
    std::vector<double> region_curved(st.regions.size(), 0.0);
    std::vector<double> deviation(st.regions.size(), 0.0);
    for (const FaceHandle f : s.mesh.faces())
    {
        const auto fi = static_cast<std::size_t>(f.idx());
        const bool curved = s.building.face_plane[fi] < 0;
        const double area = s.building.clean.calc_face_area(f);
        curved_area += curved ? area : 0.0;
        const int r = st.face_region[fi];
        if (r < 0)
        {
            continue;
        }
        const auto ri = static_cast<std::size_t>(r);
        region_curved[ri] += curved ? area : 0.0;
        for (const VertexHandle v : s.building.clean.fv_range(f))
        {
            // Against the true surface: a wrong plane is one far from the building.
            deviation[ri] =
                std::max(deviation[ri],
                         std::abs(st.regions[ri].plane.signed_distance(s.building.clean.point(v))));
        }
    }
    ASSERT_GT(curved_area, 0.0);
    std::size_t curved_regions = 0;
    for (std::size_t r = 0; r < st.regions.size(); ++r)
    {
        const double share = region_curved[r] / curved_area;
        curved_regions += share > 0.0 ? 1U : 0U;
        EXPECT_FALSE(share > 0.15 && deviation[r] > 0.5 * e)
            << "region " << r << " covers " << share * 100.0 << " % of the curved area, deviates "
            << deviation[r] << " m";
    }
    EXPECT_GE(curved_regions, 6U) << "a curved surface is many small planes at most";
    // The planar parts (floor, flat roof) are still found.
    const testing::Match m = testing::match_regions(s.building, st);
    EXPECT_EQ(m.matched, m.patches);
    EXPECT_LT(m.max_normal_error_deg, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    Curved, SegmentCurved,
    ::testing::Values(PlanarCase{Shape::tower, 0.0}, PlanarCase{Shape::tower, 0.1},
                      PlanarCase{Shape::dome, 0.0}, PlanarCase{Shape::dome, 0.1}),
    [](const auto& param_info)
    {
        return std::string(synth::to_string(param_info.param.shape)) + "_noise" +
               std::to_string(static_cast<int>(std::lround(param_info.param.noise * 100.0)));
    });

// ---------------------------------------------------------------------------------------------
// Contours

// Truth planes of the faces around a vertex (distinct).
std::vector<int> truth_planes_at(const synth::SyntheticBuilding& b, const Mesh& mesh,
                                 VertexHandle v)
{
    std::vector<int> planes;
    for (const FaceHandle f : mesh.vf_range(v))
    {
        planes.push_back(b.face_plane[static_cast<std::size_t>(f.idx())]);
    }
    std::sort(planes.begin(), planes.end());
    planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
    return planes;
}

std::set<int> contour_vertices(const Mesh& mesh, const Structure& st)
{
    std::set<int> vertices;
    for (const std::uint32_t e : st.contour_edges)
    {
        const HalfedgeHandle h = mesh.halfedge_handle(EdgeHandle(static_cast<int>(e)), 0);
        vertices.insert(mesh.from_vertex_handle(h).idx());
        vertices.insert(mesh.to_vertex_handle(h).idx());
    }
    return vertices;
}

TEST(SegmentContours, CleanBoxEdgesAndCornersAreExact)
{
    const Segmented s = run(Shape::flat, 0.0, 0.5, true);
    const Structure& st = s.structure;
    ASSERT_EQ(st.regions.size(), 6U);
    const double tolerance = 1e-6 * bounding_box(s.mesh).diagonal();
    std::size_t corners = 0;
    for (const int vi : contour_vertices(s.mesh, st))
    {
        const VertexHandle v(vi);
        const std::vector<int> planes = truth_planes_at(s.building, s.mesh, v);
        ASSERT_GE(planes.size(), 2U);
        for (const int p : planes)
        {
            EXPECT_NEAR(s.building.planes[static_cast<std::size_t>(p)].plane.signed_distance(
                            s.mesh.point(v)),
                        0.0, tolerance);
        }
        corners += planes.size() == 3 ? 1U : 0U;
    }
    EXPECT_EQ(corners, 8U);
    EXPECT_EQ(st.stats.corner_vertices_projected, 8U);
    EXPECT_EQ(st.stats.projections_skipped_far + st.stats.projections_reverted, 0U);
}

TEST(SegmentContours, NoisyBoxContoursLieOnTheirPlanesIntersections)
{
    const Segmented s = run(Shape::flat, 0.2, 0.5, true);
    const Structure& st = s.structure;
    ASSERT_EQ(st.regions.size(), 6U);
    const double e = s.building.mean_edge_length_m;
    const double tolerance = 1e-9 * bounding_box(s.mesh).diagonal();
    std::size_t checked = 0;
    std::size_t corners = 0;
    for (const int vi : contour_vertices(s.mesh, st))
    {
        const VertexHandle v(vi);
        std::set<int> regions;
        for (const FaceHandle f : s.mesh.vf_range(v))
        {
            regions.insert(st.face_region[static_cast<std::size_t>(f.idx())]);
        }
        ASSERT_EQ(regions.count(-1), 0U);
        for (const int r : regions)
        {
            EXPECT_NEAR(
                st.regions[static_cast<std::size_t>(r)].plane.signed_distance(s.mesh.point(v)), 0.0,
                tolerance)
                << "vertex " << vi << " region " << r;
        }
        ++checked;
        const std::vector<int> truth = truth_planes_at(s.building, s.mesh, v);
        if (regions.size() == 3)
        {
            ++corners;
            // The corner of the fitted planes is close to the true corner.
            ASSERT_EQ(truth.size(), 3U);
            for (const int p : truth)
            {
                EXPECT_LT(
                    std::abs(s.building.planes[static_cast<std::size_t>(p)].plane.signed_distance(
                        s.mesh.point(v))),
                    0.1 * e);
            }
        }
    }
    EXPECT_GT(checked, 100U);
    EXPECT_EQ(corners, 8U);
    EXPECT_EQ(st.stats.projections_reverted + st.stats.projections_skipped_far, 0U);
}

TEST(SegmentContours, LinesLieOnBothPlanes)
{
    const Segmented s = run(Shape::hip, 0.1, 0.5, true, SegmentParams{.project_contours = false});
    const Structure& st = s.structure;
    ASSERT_EQ(st.contour_lines.size(), st.contour_edges.size());
    for (const ContourLine& line : st.contour_lines)
    {
        ASSERT_LT(line.region_a, line.region_b);
        const Plane& a = st.regions[static_cast<std::size_t>(line.region_a)].plane;
        const Plane& b = st.regions[static_cast<std::size_t>(line.region_b)].plane;
        ASSERT_NEAR(line.direction.norm(), 1.0, 1e-12);
        for (const double t : {-3.0, 0.0, 5.0})
        {
            const Vec3d p = line.point + line.direction * t;
            EXPECT_NEAR(a.signed_distance(p), 0.0, 1e-9);
            EXPECT_NEAR(b.signed_distance(p), 0.0, 1e-9);
        }
    }
    EXPECT_EQ(st.stats.contour_vertices_projected + st.stats.corner_vertices_projected, 0U);
}

TEST(SegmentContours, ProjectionNeverFlipsAFace)
{
    for (const Shape shape : {Shape::dormers, Shape::tower, Shape::dome})
    {
        synth::SyntheticBuilding b = synth::make_building(
            {.shape = shape, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 9});
        Mesh mesh = b.noisy;
        auto report = filter(mesh);
        ASSERT_TRUE(report.ok());
        const Mesh before = mesh;
        auto result = segment(mesh, report->face_normals);
        ASSERT_TRUE(result.ok());
        // No face folds over or collapses (zig-zag borders on the curved parts would otherwise
        // put all three corners of some faces on one line): each keeps 5 % of its area along its
        // old normal.
        const auto area_vector = [](const Mesh& m, FaceHandle f)
        {
            auto fv = m.cfv_iter(f);
            const Vec3d a = m.point(*fv);
            const Vec3d b2 = m.point(*++fv);
            const Vec3d c = m.point(*++fv);
            return OpenMesh::cross(b2 - a, c - a);
        };
        for (const FaceHandle f : mesh.faces())
        {
            const Vec3d was = area_vector(before, f);
            EXPECT_GT(OpenMesh::dot(area_vector(mesh, f), was), 0.049 * was.sqrnorm())
                << synth::to_string(shape) << " face " << f.idx();
        }
        const double limit = result->stats.max_projection_m;
        for (const VertexHandle v : mesh.vertices())
        {
            EXPECT_LE((mesh.point(v) - before.point(v)).norm(), limit + 1e-12);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Structure: graph, contour edges, region records

TEST(SegmentStructure, GraphContoursAndRegionsAreConsistent)
{
    const Segmented s = run(Shape::dormers, 0.1, 0.5, true);
    const Structure& st = s.structure;
    const Mesh& mesh = s.mesh;
    std::set<std::pair<int, int>> pairs;
    std::set<std::uint32_t> contours;
    for (const EdgeHandle e : mesh.edges())
    {
        if (mesh.is_boundary(e))
        {
            continue;
        }
        const int a = st.face_region[static_cast<std::size_t>(
            mesh.face_handle(mesh.halfedge_handle(e, 0)).idx())];
        const int b = st.face_region[static_cast<std::size_t>(
            mesh.face_handle(mesh.halfedge_handle(e, 1)).idx())];
        if (a >= 0 && b >= 0 && a != b)
        {
            pairs.emplace(std::min(a, b), std::max(a, b));
            contours.insert(static_cast<std::uint32_t>(e.idx()));
        }
    }
    const std::vector<std::pair<std::int32_t, std::int32_t>> graph(pairs.begin(), pairs.end());
    EXPECT_EQ(graph, st.region_graph);
    EXPECT_EQ(std::vector<std::uint32_t>(contours.begin(), contours.end()), st.contour_edges);
    EXPECT_EQ(st.stats.contour_edges, st.contour_edges.size());

    std::vector<std::size_t> faces(st.regions.size(), 0);
    std::size_t ungrouped = 0;
    for (const int r : st.face_region)
    {
        ASSERT_LT(r, static_cast<int>(st.regions.size()));
        if (r < 0)
        {
            ++ungrouped;
        }
        else
        {
            ++faces[static_cast<std::size_t>(r)];
        }
    }
    EXPECT_EQ(ungrouped, st.stats.ungrouped_faces);
    EXPECT_EQ(st.stats.regions, st.regions.size());
    for (std::size_t r = 0; r < st.regions.size(); ++r)
    {
        const Region& region = st.regions[r];
        EXPECT_EQ(region.faces, faces[r]);
        EXPECT_NEAR(region.plane.normal.norm(), 1.0, 1e-12);
        EXPECT_NEAR(region.plane.signed_distance(region.centroid), 0.0, 1e-9);
        EXPECT_GE(region.area_m2, st.stats.min_region_area_m2);
        if (r > 0)
        {
            EXPECT_GE(st.regions[r - 1].area_m2, region.area_m2) << "regions sorted by area";
        }
    }
    EXPECT_EQ(st.stats.coarse_regions, st.regions.size() + st.stats.small_regions_reassigned +
                                           st.stats.small_regions_ungrouped +
                                           st.stats.regions_merged);
}

TEST(SegmentStructure, DeletedFacesAreSkipped)
{
    // A mesh after some editing, before garbage collection: indices stay valid, the deleted faces
    // are neither grouped nor counted as ungrouped, and the hole's border is no contour.
    Mesh mesh = synth::make_building({.shape = Shape::flat, .edge_length_m = 0.5}).clean;
    std::size_t deleted = 0;
    for (const FaceHandle f : mesh.faces())
    {
        if ((mesh.calc_face_centroid(f) - Vec3d(5.0, 4.0, 6.0)).norm() < 1.5)  // a roof hole
        {
            mesh.delete_face(f, false);
            ++deleted;
        }
    }
    ASSERT_GT(deleted, 10U);
    auto result = segment(mesh, {});
    ASSERT_TRUE(result.ok()) << result.status.detail;
    ASSERT_EQ(result->face_region.size(), mesh.n_faces());
    EXPECT_EQ(result->regions.size(), 6U);
    EXPECT_EQ(result->stats.ungrouped_faces, 0U);
    std::size_t unlabelled = 0;
    for (const FaceHandle f : mesh.all_faces())
    {
        if (mesh.status(f).deleted())
        {
            EXPECT_EQ(result->face_region[static_cast<std::size_t>(f.idx())], -1);
            ++unlabelled;
        }
    }
    EXPECT_EQ(unlabelled, deleted);
}

// ---------------------------------------------------------------------------------------------
// Determinism and scale

TEST(SegmentDeterminism, SameResultWithOneAndTwoThreads)
{
    synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 11});
    Mesh filtered = b.noisy;
    auto report = filter(filtered);
    ASSERT_TRUE(report.ok());
    const auto segment_with = [&](std::size_t threads, Mesh& mesh)
    {
        tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
        mesh = filtered;
        auto result = segment(mesh, report->face_normals);
        EXPECT_TRUE(result.ok());
        return std::move(*result);
    };
    Mesh one;
    Mesh two;
    const Structure a = segment_with(1, one);
    const Structure c = segment_with(2, two);
    EXPECT_EQ(a.face_region, c.face_region);
    EXPECT_EQ(a.contour_edges, c.contour_edges);
    EXPECT_EQ(a.region_graph, c.region_graph);
    ASSERT_EQ(a.regions.size(), c.regions.size());
    for (std::size_t r = 0; r < a.regions.size(); ++r)
    {
        EXPECT_EQ(a.regions[r].plane.normal, c.regions[r].plane.normal);
        EXPECT_EQ(a.regions[r].plane.d, c.regions[r].plane.d);
    }
    for (const VertexHandle v : one.vertices())
    {
        EXPECT_EQ(one.point(v), two.point(v));
    }
}

TEST(SegmentThresholds, ScaleWithTheMesh)
{
    // The same house at 1x and 16x (a power of two, so every product scales exactly): thresholds
    // follow the mesh, so the segmentation is the same.
    synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.1, .seed = 2});
    Mesh small = b.noisy;
    Mesh large = b.noisy;
    for (const VertexHandle v : large.vertices())
    {
        large.set_point(v, large.point(v) * 16.0);
    }
    large.update_face_normals();
    small.update_face_normals();
    auto a = segment(small, {});
    auto c = segment(large, {});
    ASSERT_TRUE(a.ok() && c.ok());
    EXPECT_EQ(a->face_region, c->face_region);
    EXPECT_NEAR(c->stats.mean_edge_length_m, 16.0 * a->stats.mean_edge_length_m, 1e-9);
    EXPECT_NEAR(c->stats.min_region_area_m2, 256.0 * a->stats.min_region_area_m2, 1e-6);
    EXPECT_NEAR(c->stats.fit_threshold_m, 16.0 * a->stats.fit_threshold_m, 1e-9);
    EXPECT_NEAR(c->stats.merge_offset_m, 16.0 * a->stats.merge_offset_m, 1e-9);
    EXPECT_EQ(c->stats.merge_angle_deg, a->stats.merge_angle_deg);
    // Explicit values are used as given.
    Mesh again = b.noisy;
    auto given = segment(again, {}, {.min_region_area_m2 = 3.0, .fit_threshold_m = 0.2});
    ASSERT_TRUE(given.ok());
    EXPECT_EQ(given->stats.min_region_area_m2, 3.0);
    EXPECT_EQ(given->stats.fit_threshold_m, 0.2);
}

TEST(SegmentThresholds, CoarseModelKeepsEveryFace)
{
    // A clean LoD-style box with two triangles per side: e is as long as the walls, and the
    // automatic thresholds must not treat whole walls as small regions.
    Mesh box;
    std::vector<VertexHandle> v;
    for (int i = 0; i < 8; ++i)
    {
        v.push_back(box.add_vertex(
            Vec3d((i & 1) != 0 ? 10.0 : 0.0, (i & 2) != 0 ? 8.0 : 0.0, (i & 4) != 0 ? 6.0 : 0.0)));
    }
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads)
    {
        box.add_face(v[static_cast<std::size_t>(q[0])], v[static_cast<std::size_t>(q[1])],
                     v[static_cast<std::size_t>(q[2])]);
        box.add_face(v[static_cast<std::size_t>(q[0])], v[static_cast<std::size_t>(q[2])],
                     v[static_cast<std::size_t>(q[3])]);
    }
    auto result = segment(box, {});
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result->regions.size(), 6U);
    EXPECT_EQ(result->stats.ungrouped_faces, 0U);
    for (const Region& r : result->regions)
    {
        EXPECT_GT(r.plane.normal.norm(), 0.999);
        EXPECT_EQ(r.faces, 2U);
        // Outward: the centroid of the box is behind every plane.
        EXPECT_LT(r.plane.signed_distance(Vec3d(5, 4, 3)), 0.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Refinement steps in isolation

// A flat patch with one interior vertex raised by \p height: its ring of faces leaves the plane.
Mesh patch_with_bump(double height, double& edge)
{
    const synth::SyntheticBuilding b =
        synth::make_building({.shape = Shape::plane, .edge_length_m = 0.5, .jitter_ratio = 0.0});
    Mesh mesh = b.clean;
    edge = b.mean_edge_length_m;
    VertexHandle centre;
    double best = std::numeric_limits<double>::max();
    for (const VertexHandle v : mesh.vertices())
    {
        const double d = (mesh.point(v) - Vec3d(5.0, 5.0, 0.0)).norm();
        if (d < best)
        {
            best = d;
            centre = v;
        }
    }
    mesh.set_point(centre, mesh.point(centre) + Vec3d(0.0, 0.0, height * edge));
    mesh.update_face_normals();
    return mesh;
}

TEST(SegmentRefine, SmallRegionJoinsTheNeighbourPlaneItFits)
{
    double edge = 0.0;
    Mesh mesh = patch_with_bump(0.3, edge);
    auto result = segment(mesh, {}, {.project_contours = false});
    ASSERT_TRUE(result.ok());
    EXPECT_GT(result->stats.coarse_regions, 1U);
    EXPECT_GT(result->stats.small_regions_reassigned, 0U);
    EXPECT_EQ(result->regions.size(), 1U);
    EXPECT_EQ(result->stats.ungrouped_faces, 0U);
    // The bump barely tilts the area-weighted plane.
    EXPECT_GT(std::abs(result->regions[0].plane.normal[2]), std::cos(0.5 * M_PI / 180.0));
}

TEST(SegmentRefine, SmallRegionThatFitsNoNeighbourStaysUngrouped)
{
    double edge = 0.0;
    Mesh mesh = patch_with_bump(3.0, edge);  // a spike: mean vertex distance e > 0.5 e
    // The spike's faces are long (about 1.5 e^2 each); a larger area threshold makes them small.
    auto result =
        segment(mesh, {}, {.min_region_area_m2 = 10.0 * edge * edge, .project_contours = false});
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result->regions.size(), 1U);
    EXPECT_GT(result->stats.small_regions_ungrouped, 0U);
    EXPECT_GE(result->stats.ungrouped_faces, 4U);
    EXPECT_LE(result->stats.ungrouped_faces, 8U);  // the spike's ring only
}

TEST(SegmentRefine, CoplanarRegionsAreMerged)
{
    // A slightly noisy plane grown with a 1 deg tolerance splits into many regions; with no
    // small-region step, only the coplanar merge can reunite them.
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::plane, .edge_length_m = 0.5, .noise_ratio = 0.01, .jitter_ratio = 0.0});
    SegmentParams params{.angle_tolerance_deg = 1.0,
                         .min_region_area_m2 = 1e-9,
                         .min_region_width_m = 1e-9,
                         .project_contours = false};
    Mesh mesh = b.noisy;
    auto merged = segment(mesh, {}, params);
    ASSERT_TRUE(merged.ok());
    EXPECT_GT(merged->stats.coarse_regions, 10U);
    EXPECT_EQ(merged->regions.size(), 1U);
    EXPECT_EQ(merged->stats.regions_merged, merged->stats.coarse_regions - 1);

    params.merge_coplanar = false;
    Mesh again = b.noisy;
    auto separate = segment(again, {}, params);
    ASSERT_TRUE(separate.ok());
    EXPECT_EQ(separate->regions.size(), separate->stats.coarse_regions);
}

TEST(SegmentRefine, MergeNeedsACommonPlaneNotOnlyASmallAngle)
{
    // With the merge angle opened to 89 deg, the gable's roof slopes (74 deg apart) and its roof
    // and walls (53 deg) pass the angle test; the offset test (each part within merge_offset_m RMS
    // of the merged plane) must still keep them apart.
    const Segmented s = run(Shape::gable, 0.0, 0.5, true, SegmentParams{.merge_angle_deg = 89.0});
    EXPECT_EQ(s.structure.stats.regions_merged, 0U);
    const testing::Match m = testing::match_regions(s.building, s.structure);
    EXPECT_EQ(m.regions, m.patches);
    EXPECT_EQ(m.matched, m.patches);
}

}  // namespace
}  // namespace citylod
