#include "citylod/core/metrics.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "citylod/synth/building.h"

#include "../../../core/src/detail/closest_point.h"
#include "../../../core/src/detail/metrics_surface.h"
#include "../../../core/src/detail/triangle_bvh.h"
#include "mesh_checks.h"

namespace citylod
{
namespace
{

using detail::TriangleRegion;

// Test-side random numbers: splitmix64, so the cases are the same on every machine.
class TestRandom
{
public:
    explicit TestRandom(std::uint64_t seed) : state_(seed) {}
    double uniform(double lo, double hi)
    {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
        z ^= z >> 31U;
        return lo + (hi - lo) * static_cast<double>(z >> 11U) * 0x1.0p-53;
    }
    Vec3d point(double lo, double hi)
    {
        return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
    }

private:
    std::uint64_t state_;
};

using testing::triangles_of;

void translate(Mesh& mesh, const Vec3d& offset)
{
    for (auto v : mesh.vertices())
    {
        mesh.set_point(v, mesh.point(v) + offset);
    }
}

// Same world geometry, stored relative to another origin.
void reorigin(Mesh& mesh, const Vec3d& origin)
{
    const Vec3d old_origin = mesh_origin(mesh);
    translate(mesh, old_origin - origin);
    set_mesh_origin(mesh, origin);
}

std::vector<ReferencePlane> reference_planes(const synth::SyntheticBuilding& building)
{
    std::vector<ReferencePlane> planes;
    for (const auto& truth : building.planes)
    {
        planes.push_back({truth.plane, truth.area_m2});
    }
    return planes;
}

constexpr ErrorParams kFewSamples{.samples = 20'000};

TEST(MetricsClosestPoint, EachVoronoiRegionOfATriangle)
{
    const Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    struct Case
    {
        Vec3d p;
        Vec3d expected;
        TriangleRegion region;
    };
    const Case cases[] = {
        {{-1, -1, 2}, {0, 0, 0}, TriangleRegion::vertex_a},
        {{2, -0.5, 1}, {1, 0, 0}, TriangleRegion::vertex_b},
        {{-0.5, 3, -1}, {0, 1, 0}, TriangleRegion::vertex_c},
        {{0.25, -1, 0.5}, {0.25, 0, 0}, TriangleRegion::edge_ab},
        {{-2, 0.75, 0}, {0, 0.75, 0}, TriangleRegion::edge_ac},
        {{1, 1, 0.5}, {0.5, 0.5, 0}, TriangleRegion::edge_bc},
        {{0.2, 0.3, 3}, {0.2, 0.3, 0}, TriangleRegion::face},
        {{0.2, 0.3, -3}, {0.2, 0.3, 0}, TriangleRegion::face},
    };
    for (const Case& k : cases)
    {
        const auto closest = detail::closest_point_on_triangle(k.p, a, b, c);
        EXPECT_EQ(closest.region, k.region) << k.p;
        EXPECT_NEAR((closest.point - k.expected).norm(), 0.0, 1e-15) << k.p;
    }
}

TEST(MetricsClosestPoint, NoPointOfTheTriangleIsCloserOnRandomCases)
{
    TestRandom random(11);
    constexpr int kGrid = 60;
    for (int trial = 0; trial < 200; ++trial)
    {
        const Vec3d a = random.point(-1, 1), b = random.point(-1, 1), c = random.point(-1, 1);
        const Vec3d p = random.point(-2, 2);
        const auto closest = detail::closest_point_on_triangle(p, a, b, c);
        const double d = (p - closest.point).norm();
        // Brute force over a barycentric grid: nothing beats the answer, and the best grid point
        // is within the grid spacing of it.
        double grid_best = std::numeric_limits<double>::max();
        for (int i = 0; i <= kGrid; ++i)
        {
            for (int j = 0; i + j <= kGrid; ++j)
            {
                const double u = i / double(kGrid), v = j / double(kGrid);
                const Vec3d q = a + (b - a) * u + (c - a) * v;
                grid_best = std::min(grid_best, (p - q).norm());
            }
        }
        EXPECT_LE(d, grid_best + 1e-12) << "trial " << trial;
        const double spacing =
            std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / double(kGrid);
        EXPECT_GE(d, grid_best - spacing) << "trial " << trial;
        // The answer lies in the triangle's plane region: its distance to the triangle is 0.
        EXPECT_NEAR(testing::point_triangle_distance(closest.point, a, b, c), 0.0, 1e-12);
    }
}

TEST(MetricsClosestPoint, DegenerateTriangleIsItsLongestSegment)
{
    const Vec3d a(0, 0, 0), b(2, 0, 0), c(1, 0, 0);  // collinear
    const auto closest = detail::closest_point_on_triangle(Vec3d(1.5, 1, 0), a, b, c);
    EXPECT_NEAR((closest.point - Vec3d(1.5, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(MetricsBvh, QueriesEqualBruteForce)
{
    const auto building = synth::make_building(
        {.shape = synth::Shape::dormers, .edge_length_m = 0.8, .noise_ratio = 0.2, .seed = 3});
    const Mesh& mesh = building.noisy;
    const auto triangles = triangles_of(mesh);
    const detail::TriangleBvh bvh(triangles);
    ASSERT_EQ(bvh.triangle_count(), triangles.size());
    EXPECT_LT(bvh.depth(), 64U);
    EXPECT_LE(bvh.node_count(), 2 * triangles.size());
    const testing::SurfaceDistance brute(mesh);
    const BoundingBox box = bounding_box(mesh);
    TestRandom random(5);
    std::uint32_t hint = detail::TriangleBvh::kNoTriangle;
    for (int q = 0; q < 3000; ++q)
    {
        // Around and inside the building, some far away.
        const double spread = q % 10 == 0 ? 4.0 : 1.2;
        Vec3d p;
        for (int k = 0; k < 3; ++k)
        {
            const double mid = 0.5 * (box.min[k] + box.max[k]);
            const double half = 0.5 * (box.max[k] - box.min[k]) * spread;
            p[k] = random.uniform(mid - half, mid + half);
        }
        const auto hit = bvh.closest(p, hint);
        ASSERT_LT(hit.triangle, triangles.size());
        const double expected = brute(p);
        EXPECT_NEAR(std::sqrt(hit.distance_squared), expected, 1e-12 * (1.0 + expected))
            << "query " << q;
        // The reported point is on the reported triangle and at the reported distance.
        const auto& t = triangles[hit.triangle];
        EXPECT_NEAR(testing::point_triangle_distance(hit.point, t[0], t[1], t[2]), 0.0, 1e-9);
        EXPECT_NEAR((hit.point - p).sqrnorm(), hit.distance_squared, 1e-12);
        // The hint never changes the answer.
        const auto cold = bvh.closest(p);
        EXPECT_EQ(cold.distance_squared, hit.distance_squared);
        EXPECT_EQ(cold.triangle, hit.triangle);
        hint = q % 7 == 0 ? static_cast<std::uint32_t>(q) % 50 : hit.triangle;
    }
}

TEST(MetricsBvh, TrianglesWithinARadiusEqualBruteForce)
{
    const auto building = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.8, .noise_ratio = 0.2, .seed = 4});
    const auto triangles = triangles_of(building.noisy);
    const detail::TriangleBvh bvh(triangles);
    const BoundingBox box = bounding_box(building.noisy);
    TestRandom random(9);
    std::size_t total_found = 0;
    for (int q = 0; q < 500; ++q)
    {
        Vec3d p;
        for (int k = 0; k < 3; ++k)
        {
            p[k] = random.uniform(box.min[k] - 1.0, box.max[k] + 1.0);
        }
        const double radius = random.uniform(0.0, 3.0);
        std::vector<std::uint32_t> expected;
        for (std::uint32_t t = 0; t < triangles.size(); ++t)
        {
            const auto& c = triangles[t];
            const Vec3d on = detail::closest_point_on_triangle(p, c[0], c[1], c[2]).point;
            if ((p - on).sqrnorm() <= radius * radius)
            {
                expected.push_back(t);
            }
        }
        EXPECT_EQ(bvh.within(p, radius), expected) << "query " << q;
        total_found += expected.size();
    }
    EXPECT_GT(total_found, 500U);  // the queries do reach the surface
    EXPECT_TRUE(bvh.within(Vec3d(0, 0, 0), -1.0).empty());
    EXPECT_TRUE(detail::TriangleBvh().within(Vec3d(0, 0, 0), 1.0).empty());
}

TEST(MetricsBvh, ManyEqualCentroidsStillBuildAndAnswer)
{
    // Every triangle has the same centroid: no SAH split exists, the median fallback must cope.
    std::vector<std::array<Vec3d, 3>> triangles;
    for (int k = 0; k < 100; ++k)
    {
        const double s = 1.0 + k;
        triangles.push_back({Vec3d(-s, -s, 0), Vec3d(2 * s, -s, 0), Vec3d(-s, 2 * s, 0)});
    }
    const detail::TriangleBvh bvh(triangles);
    const auto hit = bvh.closest(Vec3d(0, 0, 1));
    EXPECT_DOUBLE_EQ(hit.distance_squared, 1.0);
    EXPECT_EQ(hit.triangle, 0U);  // all tie: the lowest index wins
    EXPECT_TRUE(detail::TriangleBvh().closest(Vec3d(0, 0, 0)).triangle ==
                detail::TriangleBvh::kNoTriangle);
}

TEST(MetricsSampling, EachTriangleGetsItsShareOfTheArea)
{
    Mesh mesh;
    const auto v0 = mesh.add_vertex(Vec3d(0, 0, 0));
    const auto v1 = mesh.add_vertex(Vec3d(1, 0, 0));
    const auto v2 = mesh.add_vertex(Vec3d(0, 1, 0));
    const auto v3 = mesh.add_vertex(Vec3d(3, 3, 0));
    mesh.add_face(v0, v1, v2);  // area 0.5
    mesh.add_face(v1, v3, v2);  // area 2.5
    detail::FlatSurface surface;
    ASSERT_TRUE(detail::flatten_surface(mesh, Vec3d(0, 0, 0), "mesh", surface).ok());
    ASSERT_DOUBLE_EQ(surface.area(), 3.0);
    constexpr std::size_t kCount = 6000;
    std::array<std::size_t, 2> hits{};
    Vec3d mean_first(0, 0, 0);
    for (std::size_t i = 0; i < kCount; ++i)
    {
        std::uint32_t t = 0;
        const Vec3d p = detail::area_sample(surface, i, kCount, 42, &t);
        ASSERT_LT(t, 2U);
        ++hits[t];
        const auto& c = surface.triangles[t];
        EXPECT_NEAR(testing::point_triangle_distance(p, c[0], c[1], c[2]), 0.0, 1e-12);
        if (t == 0)
        {
            mean_first += p;
        }
        // Counter based: the same index gives the same point.
        EXPECT_EQ(detail::area_sample(surface, i, kCount, 42), p);
    }
    // Stratified: within one sample of the area share.
    EXPECT_NEAR(static_cast<double>(hits[0]), static_cast<double>(kCount) * 0.5 / 3.0, 1.0);
    // Uniform inside a triangle: the samples' mean is the centroid.
    mean_first /= static_cast<double>(hits[0]);
    EXPECT_NEAR((mean_first - Vec3d(1.0 / 3.0, 1.0 / 3.0, 0)).norm(), 0.0, 0.01);
}

TEST(MetricsSurfaceError, MeshAgainstItselfIsZero)
{
    const auto building = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.6, .noise_ratio = 0.2});
    const auto error = measure_surface_error(building.noisy, building.noisy, kFewSamples);
    ASSERT_TRUE(error.ok()) << error.status.detail;
    EXPECT_LT(error->hausdorff, 1e-9);
    EXPECT_LT(error->mean_symmetric, 1e-10);
    EXPECT_EQ(error->reference_to_result.samples, building.noisy.n_vertices());
    EXPECT_EQ(error->result_to_reference.samples, kFewSamples.samples);
    EXPECT_NEAR(error->bbox_diagonal, bounding_box(building.noisy).diagonal(), 1e-12);
}

TEST(MetricsSurfaceError, PlaneOffsetByHGivesHEverywhereInWorldCoordinates)
{
    const auto patch =
        synth::make_building({.shape = synth::Shape::plane, .edge_length_m = 0.5}).clean;
    const double h = 0.37;
    Mesh lifted = patch;
    translate(lifted, Vec3d(0, 0, h));
    // The result is stored relative to a georeferenced origin: only world positions count.
    reorigin(lifted, Vec3d(85000, 447500, 12));
    const auto error = measure_surface_error(patch, lifted, kFewSamples);
    ASSERT_TRUE(error.ok()) << error.status.detail;
    for (const DistanceStats* s :
         {&error->reference_to_result, &error->result_to_reference,
          &error->reference_samples_to_result, &error->result_vertices_to_reference})
    {
        EXPECT_NEAR(s->mean, h, 1e-9);
        EXPECT_NEAR(s->rms, h, 1e-9);
        EXPECT_NEAR(s->max, h, 1e-9);
    }
    EXPECT_NEAR(error->hausdorff, h, 1e-9);
    EXPECT_NEAR(error->mean_symmetric, h, 1e-9);
    EXPECT_NEAR(percent_of_diagonal(h, error->bbox_diagonal), 100.0 * h / std::sqrt(200.0), 1e-6);
}

TEST(MetricsSurfaceError, HausdorffIsSymmetricOneSidedDistancesAreNot)
{
    // A square patch and its left half: every point of the half is on the patch, but the patch's
    // right edge is about 5 m from the half.
    const auto patch =
        synth::make_building({.shape = synth::Shape::plane, .edge_length_m = 0.5}).clean;
    Mesh half = patch;
    for (auto f : half.faces())
    {
        for (auto v : half.fv_range(f))
        {
            if (half.point(v)[0] > 5.0)
            {
                half.delete_face(f, true);
                break;
            }
        }
    }
    half.garbage_collection();
    const auto forward = measure_surface_error(patch, half, kFewSamples);
    const auto backward = measure_surface_error(half, patch, kFewSamples);
    ASSERT_TRUE(forward.ok() && backward.ok());
    EXPECT_EQ(forward->hausdorff, backward->hausdorff);
    EXPECT_EQ(forward->mean_symmetric, backward->mean_symmetric);
    EXPECT_EQ(forward->reference_to_result.max, backward->result_vertices_to_reference.max);
    EXPECT_EQ(forward->result_to_reference.mean, backward->reference_samples_to_result.mean);
    EXPECT_LT(forward->result_to_reference.max, 1e-9);
    EXPECT_NEAR(forward->reference_to_result.max, 5.0, 0.5);
    // The one-sided maximum over vertices is exactly the brute-force one.
    const testing::SurfaceDistance to_half(half);
    double expected = 0.0;
    for (auto v : patch.vertices())
    {
        expected = std::max(expected, to_half(patch.point(v)));
    }
    EXPECT_NEAR(forward->reference_to_result.max, expected, 1e-12);
    // About half of the patch is missing from the half: the mean over the patch's samples is
    // about (0 + 2.5) / 2, far above the half's own mean of 0.
    EXPECT_NEAR(forward->reference_samples_to_result.mean, 1.25, 0.2);
    EXPECT_GE(forward->reference_samples_to_result.rms, forward->reference_samples_to_result.mean);
}

TEST(MetricsSurfaceError, SameBitsOnOneAndTwoThreads)
{
    const auto building = synth::make_building(
        {.shape = synth::Shape::hip, .edge_length_m = 0.4, .noise_ratio = 0.3, .seed = 9});
    auto run = [&](int threads)
    {
        tbb::global_control control(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
        return *measure_surface_error(building.clean, building.noisy, kFewSamples);
    };
    const SurfaceError one = run(1);
    const SurfaceError two = run(2);
    EXPECT_GT(one.reference_to_result.mean, 0.0);
    for (auto member :
         {&SurfaceError::reference_to_result, &SurfaceError::result_to_reference,
          &SurfaceError::reference_samples_to_result, &SurfaceError::result_vertices_to_reference})
    {
        EXPECT_EQ((one.*member).mean, (two.*member).mean);
        EXPECT_EQ((one.*member).rms, (two.*member).rms);
        EXPECT_EQ((one.*member).max, (two.*member).max);
    }
    EXPECT_EQ(one.hausdorff, two.hausdorff);
    EXPECT_EQ(one.mean_symmetric, two.mean_symmetric);
}

TEST(MetricsSurfaceError, NoisyMeshIsAboutTheNoiseAwayFromItsTruth)
{
    const double sigma_ratio = 0.2;
    const auto building = synth::make_building(
        {.shape = synth::Shape::flat, .edge_length_m = 0.5, .noise_ratio = sigma_ratio});
    const double sigma = sigma_ratio * building.mean_edge_length_m;
    const auto error = measure_surface_error(building.clean, building.noisy, kFewSamples);
    ASSERT_TRUE(error.ok());
    // Vertices of the noisy mesh are moved by N(0, sigma) along the normal: their distance to the
    // truth is |N(0, sigma)|, mean sigma sqrt(2 / pi), RMS sigma (a little less near creases).
    EXPECT_NEAR(error->result_vertices_to_reference.mean, sigma * std::sqrt(2.0 / std::numbers::pi),
                0.15 * sigma);
    EXPECT_NEAR(error->result_vertices_to_reference.rms, sigma, 0.15 * sigma);
    EXPECT_GT(error->hausdorff, 2.0 * sigma);
    EXPECT_LT(error->mean_symmetric, sigma);
}

TEST(MetricsSurfaceError, RejectsEmptyMeshesAndBadParams)
{
    const auto building = synth::make_building({.shape = synth::Shape::flat, .edge_length_m = 1});
    const Mesh empty;
    const auto no_result = measure_surface_error(building.clean, empty);
    EXPECT_EQ(no_result.status.code, Errc::empty_mesh);
    EXPECT_NE(no_result.status.detail.find("result"), std::string::npos);
    const auto no_reference = measure_surface_error(empty, building.clean);
    EXPECT_EQ(no_reference.status.code, Errc::empty_mesh);
    EXPECT_NE(no_reference.status.detail.find("reference"), std::string::npos);
    const auto bad =
        measure_surface_error(building.clean, building.clean, {.samples = 0, .min_samples = 0});
    EXPECT_EQ(bad.status.code, Errc::bad_params);
    Mesh broken = building.clean;
    broken.set_point(*broken.vertices().begin(), Vec3d(std::nan(""), 0, 0));
    EXPECT_EQ(measure_surface_error(building.clean, broken).status.code, Errc::invalid_geometry);
}

TEST(MetricsPlaneFidelity, CleanGableKeepsEveryPlane)
{
    const auto building =
        synth::make_building({.shape = synth::Shape::gable, .edge_length_m = 0.5});
    const auto planes = reference_planes(building);
    Mesh result = building.clean;
    reorigin(result, Vec3d(500000, 5700000, 40));  // planes are in world coordinates
    const auto fidelity = measure_plane_fidelity(planes, result);
    ASSERT_TRUE(fidelity.ok()) << fidelity.status.detail;
    EXPECT_EQ(fidelity->true_planes, planes.size());
    EXPECT_EQ(fidelity->planes_present, planes.size());
    EXPECT_DOUBLE_EQ(fidelity->share_present, 1.0);
    EXPECT_LT(fidelity->area_weighted_normal_deviation_deg, 1e-3);
    EXPECT_LT(fidelity->unassigned_area_m2, 1e-9);
    for (std::size_t k = 0; k < planes.size(); ++k)
    {
        EXPECT_NEAR(fidelity->planes[k].covered_area_m2, planes[k].area_m2, 1e-6) << k;
    }
}

TEST(MetricsPlaneFidelity, RemovingOnePlanesFacesReportsItsLoss)
{
    const auto building =
        synth::make_building({.shape = synth::Shape::gable, .edge_length_m = 0.5});
    const auto planes = reference_planes(building);
    const int removed = 2;
    Mesh result = building.clean;
    for (auto f : result.faces())
    {
        if (building.face_plane[static_cast<std::size_t>(f.idx())] == removed)
        {
            result.delete_face(f, true);
        }
    }
    result.garbage_collection();
    const auto fidelity = measure_plane_fidelity(planes, result);
    ASSERT_TRUE(fidelity.ok());
    EXPECT_EQ(fidelity->planes_present, planes.size() - 1);
    EXPECT_NEAR(fidelity->share_present,
                static_cast<double>(planes.size() - 1) / static_cast<double>(planes.size()), 1e-12);
    EXPECT_FALSE(fidelity->planes[removed].present);
    EXPECT_EQ(fidelity->planes[removed].covered_area_m2, 0.0);
}

TEST(MetricsPlaneFidelity, TiltedRoofIsLostBeyondTheAngleTolerance)
{
    // A flat square roof tilted by 20 degrees about its centre line is no longer the true plane,
    // although its corners stay within 1.8 m of it: the offset alone would not tell.
    const auto patch =
        synth::make_building({.shape = synth::Shape::plane, .edge_length_m = 1.0}).clean;
    const std::vector<ReferencePlane> truth{{Plane{Vec3d(0, 0, 1), 0.0}, 100.0}};
    Mesh tilted = patch;
    const double angle = 20.0 * std::numbers::pi / 180.0;
    for (auto v : tilted.vertices())
    {
        const Vec3d p = tilted.point(v);
        tilted.set_point(
            v, Vec3d(p[0], 5.0 + (p[1] - 5.0) * std::cos(angle), (p[1] - 5.0) * std::sin(angle)));
    }
    const auto lost = measure_plane_fidelity(truth, tilted, {.offset_tolerance_m = 2.0});
    ASSERT_TRUE(lost.ok());
    EXPECT_EQ(lost->planes_present, 0U);
    const auto kept = measure_plane_fidelity(
        truth, tilted, {.angle_tolerance_deg = 25.0, .offset_tolerance_m = 2.0});
    ASSERT_TRUE(kept.ok());
    EXPECT_EQ(kept->planes_present, 1U);
    EXPECT_NEAR(kept->area_weighted_normal_deviation_deg, 20.0, 1e-6);
}

TEST(MetricsPlaneFidelity, CoplanarTruthPlanesShareTheirFaces)
{
    const auto patch =
        synth::make_building({.shape = synth::Shape::plane, .edge_length_m = 1.0}).clean;
    // The same plane listed twice (two houses of a row, one facade): both are present.
    const std::vector<ReferencePlane> truth{{Plane{Vec3d(0, 0, 1), 0.0}, 60.0},
                                            {Plane{Vec3d(0, 0, -1), 0.0}, 40.0}};
    const auto fidelity = measure_plane_fidelity(truth, patch);
    ASSERT_TRUE(fidelity.ok());
    EXPECT_EQ(fidelity->planes_present, 2U);
    EXPECT_NEAR(fidelity->planes[0].covered_area_m2, 60.0, 1e-9);
    EXPECT_NEAR(fidelity->planes[1].covered_area_m2, 40.0, 1e-9);
}

TEST(MetricsPlaneFidelity, SameBitsOnOneAndTwoThreadsAndNoiseCostsDeviation)
{
    const auto building = synth::make_building(
        {.shape = synth::Shape::dormers, .edge_length_m = 0.4, .noise_ratio = 0.1});
    const auto planes = reference_planes(building);
    auto run = [&](int threads)
    {
        tbb::global_control control(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
        return *measure_plane_fidelity(planes, building.noisy);
    };
    const PlaneFidelity one = run(1);
    const PlaneFidelity two = run(2);
    EXPECT_EQ(one.planes_present, two.planes_present);
    EXPECT_EQ(one.area_weighted_normal_deviation_deg, two.area_weighted_normal_deviation_deg);
    EXPECT_EQ(one.unassigned_area_m2, two.unassigned_area_m2);
    const auto clean = measure_plane_fidelity(planes, building.clean);
    EXPECT_GT(one.area_weighted_normal_deviation_deg,
              clean->area_weighted_normal_deviation_deg + 1.0);
}

TEST(MetricsPlaneFidelity, RejectsBadPlanesAndParams)
{
    const auto patch =
        synth::make_building({.shape = synth::Shape::plane, .edge_length_m = 1.0}).clean;
    const std::vector<ReferencePlane> not_unit{{Plane{Vec3d(0, 0, 2), 0.0}, 1.0}};
    const auto a = measure_plane_fidelity(not_unit, patch);
    EXPECT_EQ(a.status.code, Errc::bad_params);
    EXPECT_NE(a.status.detail.find("plane 0"), std::string::npos);
    const std::vector<ReferencePlane> no_area{{Plane{Vec3d(0, 0, 1), 0.0}, 0.0}};
    EXPECT_EQ(measure_plane_fidelity(no_area, patch).status.code, Errc::bad_params);
    EXPECT_EQ(measure_plane_fidelity({}, patch, {.angle_tolerance_deg = 90}).status.code,
              Errc::bad_params);
    EXPECT_EQ(measure_plane_fidelity({}, patch, {.min_coverage = 0}).status.code, Errc::bad_params);
    EXPECT_EQ(measure_plane_fidelity({}, Mesh{}).status.code, Errc::empty_mesh);
    const auto none = measure_plane_fidelity({}, patch);
    ASSERT_TRUE(none.ok());
    EXPECT_DOUBLE_EQ(none->share_present, 1.0);
}

}  // namespace
}  // namespace citylod
