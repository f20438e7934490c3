// segment()'s plane regularization: noisy small planes get their vertical, horizontal and main
// directions, planes that measurably lean keep their measured normals.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/filter.h"
#include "citylod/core/segment.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"
#include "citylod/synth/model.h"

#include "../../../core/src/detail/segment_moments.h"
#include "segment_support.h"

namespace citylod
{
namespace
{

using synth::Shape;

constexpr double kSmallM2 = 10.0;  // as in segment_test.cpp: dormer cheeks, fronts, chimney

struct Regularized
{
    Mesh mesh;
    FilterReport filter;
    Structure structure;
};

// Filters (unless \p filtered is false) and segments \p input as simplify() does: the position
// noise comes from the filter unless \p params sets it.
Regularized segment_noisy(const Mesh& input, bool filtered, SegmentParams params = {})
{
    Regularized out;
    out.mesh = input;
    std::vector<Vec3d> normals;
    if (filtered)
    {
        auto report = filter(out.mesh);
        EXPECT_TRUE(report.ok()) << report.status.detail;
        if (report.ok())
        {
            out.filter = std::move(*report);
            normals = out.filter.face_normals;
            params = segment_params_after_filter(params, out.filter);
        }
    }
    auto result = segment(out.mesh, normals, params);
    EXPECT_TRUE(result.ok()) << result.status.detail;
    if (result.ok())
    {
        out.structure = std::move(*result);
    }
    return out;
}

// Per truth plane, the region holding most of its area (-1 if none).
std::vector<int> majority_regions(const synth::SyntheticBuilding& b, const Structure& s)
{
    const std::size_t np = b.planes.size();
    const std::size_t nr = s.regions.size();
    std::vector<double> overlap(np * nr, 0.0);
    for (const FaceHandle f : b.clean.faces())
    {
        const auto fi = static_cast<std::size_t>(f.idx());
        if (b.face_plane[fi] >= 0 && s.face_region[fi] >= 0)
        {
            overlap[static_cast<std::size_t>(b.face_plane[fi]) * nr +
                    static_cast<std::size_t>(s.face_region[fi])] += b.clean.calc_face_area(f);
        }
    }
    std::vector<int> best(np, -1);
    for (std::size_t p = 0; p < np; ++p)
    {
        double area = 0.0;
        for (std::size_t r = 0; r < nr; ++r)
        {
            if (overlap[p * nr + r] > area)
            {
                area = overlap[p * nr + r];
                best[p] = static_cast<int>(r);
            }
        }
    }
    return best;
}

void transform_points(Mesh& mesh, const auto& map)
{
    for (const VertexHandle v : mesh.vertices())
    {
        mesh.set_point(v, map(mesh.point(v)));
    }
}

// The truth planes of \p b recomputed from its (exact, planar) clean faces, after a transform.
void refit_truth_planes(synth::SyntheticBuilding& b)
{
    std::vector<Vec3d> vector_area(b.planes.size(), Vec3d(0.0, 0.0, 0.0));
    std::vector<Vec3d> point(b.planes.size(), Vec3d(0.0, 0.0, 0.0));
    for (const FaceHandle f : b.clean.faces())
    {
        const int p = b.face_plane[static_cast<std::size_t>(f.idx())];
        if (p >= 0)
        {
            vector_area[static_cast<std::size_t>(p)] +=
                b.clean.calc_face_normal(f) * b.clean.calc_face_area(f);
            point[static_cast<std::size_t>(p)] = b.clean.calc_face_centroid(f);
        }
    }
    for (std::size_t p = 0; p < b.planes.size(); ++p)
    {
        const Vec3d n = vector_area[p].normalized();
        b.planes[p].plane = Plane{n, -OpenMesh::dot(n, point[p])};
    }
}

// A 10 x 8 x 6 m box whose roof drains at 2 deg and whose two 48 m2 end walls lean by 3 deg
// (two shears keep every face planar), at 20 % noise.
synth::SyntheticBuilding leaning_box()
{
    synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::flat, .edge_length_m = 0.5, .noise_ratio = 0.0, .seed = 3});
    const double lean = std::tan(3.0 * std::numbers::pi / 180.0);
    const double slope = std::tan(2.0 * std::numbers::pi / 180.0);
    transform_points(b.clean,
                     [&](const Vec3d& p)
                     {
                         const double x = p[0] + lean * p[2];
                         return Vec3d(x, p[1], p[2] + slope * x);
                     });
    b.clean.update_normals();
    refit_truth_planes(b);
    b.noisy = b.clean;
    synth::add_normal_noise(b.noisy, 0.2 * b.mean_edge_length_m, 11);
    return b;
}

TEST(SegmentRegularize, WellMeasuredLeaningPlanesKeepTheirNormals)
{
    const synth::SyntheticBuilding b = leaning_box();
    const Regularized s = segment_noisy(b.noisy, true);
    const std::vector<int> region = majority_regions(b, s.structure);
    int roofs = 0;
    int leaning_walls = 0;
    int plumb_walls = 0;
    for (std::size_t p = 0; p < b.planes.size(); ++p)
    {
        ASSERT_GE(region[p], 0) << "plane " << p;
        const Region& r = s.structure.regions[static_cast<std::size_t>(region[p])];
        const Vec3d& truth = b.planes[p].plane.normal;
        const double error = testing::angle_deg(r.plane.normal, truth);
        if (truth[2] > 0.9)
        {
            ++roofs;
            EXPECT_FALSE(r.snapped_horizontal) << "the 2 deg roof slope is measurable";
            EXPECT_LT(error, 0.5) << "roof";
        }
        else if (std::abs(truth[2]) > 0.01 && std::abs(truth[2]) < 0.2)
        {
            ++leaning_walls;
            EXPECT_FALSE(r.snapped_vertical) << "the 3 deg lean is measurable, plane " << p;
            EXPECT_LT(error, 0.5) << "leaning wall " << p;
        }
        else if (std::abs(truth[2]) < 1e-9)
        {
            // The long walls stay plumb: the same test that keeps the lean snaps them.
            ++plumb_walls;
            EXPECT_TRUE(r.snapped_vertical) << "plumb wall " << p;
            EXPECT_LT(error, 0.5) << "plumb wall " << p;
        }
    }
    EXPECT_EQ(roofs, 1);
    EXPECT_EQ(leaning_walls, 2);
    EXPECT_EQ(plumb_walls, 2);
}

// "regularize_sigmas standard errors" is a confidence level: a horizontal snap fixes both tilt
// components, so its distance (a Rayleigh variable under noise) is held to the chi-square(2)
// quantile of that confidence, 3.44 for k = 3, while a vertical snap fixes one component and is
// held to 3. A clean square tilted by an exact angle, with position_noise_m chosen to put the tilt
// at a given number of standard errors of the test's own formula, shows both bounds.
TEST(SegmentRegularize, HorizontalIsTestedInTwoParametersVerticalInOne)
{
    const Mesh patch =
        synth::make_building({.shape = Shape::plane, .edge_length_m = 1.0, .seed = 4}).clean;
    // The test's evidence: the vertices of the faces that touch no border (here the mesh border).
    std::vector<std::uint8_t> interior(patch.n_vertices(), 0);
    for (const FaceHandle f : patch.faces())
    {
        const auto range = patch.fv_range(f);
        if (std::none_of(range.begin(), range.end(),
                         [&](VertexHandle v) { return patch.is_boundary(v); }))
        {
            for (const VertexHandle v : range)
            {
                interior[static_cast<std::size_t>(v.idx())] = 1;
            }
        }
    }
    double count = 0.0;
    double sum = 0.0;
    double sum_squares = 0.0;
    for (const VertexHandle v : patch.vertices())
    {
        if (interior[static_cast<std::size_t>(v.idx())] != 0)
        {
            const double y = patch.point(v)[1];
            count += 1.0;
            sum += y;
            sum_squares += y * y;
        }
    }
    ASSERT_GT(count, 20.0);
    // Turning about x moves the normal along the image of y, whose spread is that of y.
    const double spread_m2 = sum_squares - sum * sum / count;  // N w^T C w
    const double tilt = 2.0 * std::numbers::pi / 180.0;
    // The patch turned by \p angle about x, its 2 deg deviation from the target at \p ratio
    // standard errors.
    const auto segment_turned = [&](double angle, double ratio)
    {
        Mesh mesh = patch;
        transform_points(mesh,
                         [&](const Vec3d& p)
                         {
                             return Vec3d(p[0], std::cos(angle) * p[1] - std::sin(angle) * p[2],
                                          std::sin(angle) * p[1] + std::cos(angle) * p[2]);
                         });
        const double noise_m = tilt * std::sqrt(spread_m2) / ratio;
        const Regularized s = segment_noisy(mesh, false, {.position_noise_m = noise_m});
        EXPECT_EQ(s.structure.regions.size(), 1U);
        return s.structure.regions.empty() ? Region{} : s.structure.regions.front();
    };
    const double horizontal = tilt;
    const double vertical = 0.5 * std::numbers::pi - tilt;
    EXPECT_TRUE(segment_turned(horizontal, 3.3).snapped_horizontal);
    EXPECT_FALSE(segment_turned(horizontal, 3.6).snapped_horizontal);
    EXPECT_TRUE(segment_turned(vertical, 2.9).snapped_vertical);
    EXPECT_FALSE(segment_turned(vertical, 3.3).snapped_vertical);
}

// A building turned by 27 deg about z: the small planes are regularized to its own directions,
// so the main azimuth is taken from the data, not from the axes.
TEST(SegmentRegularize, RotatedBuildingKeepsItsOwnMainDirections)
{
    synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 5});
    const double angle = 27.0 * std::numbers::pi / 180.0;
    const auto rotate = [&](const Vec3d& p)
    {
        return Vec3d(std::cos(angle) * p[0] - std::sin(angle) * p[1],
                     std::sin(angle) * p[0] + std::cos(angle) * p[1], p[2]);
    };
    transform_points(b.clean, rotate);
    transform_points(b.noisy, rotate);
    for (synth::TruthPlane& plane : b.planes)
    {
        plane.plane.normal = rotate(plane.plane.normal);  // about the origin: d is unchanged
    }
    const Regularized s = segment_noisy(b.noisy, true);
    const SegmentStats& stats = s.structure.stats;
    const testing::Match m = testing::match_regions(b, s.structure, kSmallM2);
    EXPECT_EQ(m.matched, m.patches);
    EXPECT_LT(m.max_normal_error_deg, 1.0);
    EXPECT_LT(m.max_small_normal_error_deg, 1.0);
    EXPECT_NEAR(stats.main_azimuth_deg, 27.0, 0.2);
    EXPECT_GT(stats.planes_snapped_azimuth, 0U);

    // Without regularization the same planes are off by several degrees: the test above measures
    // the regularization, not an easy seed.
    const Regularized raw = segment_noisy(b.noisy, true, {.regularize = false});
    EXPECT_GT(testing::match_regions(b, raw.structure, kSmallM2).max_small_normal_error_deg, 1.0);
}

// regularize = false gives the least-squares planes of the labels; regularize = true changes the
// snapped planes only, keeps the labels, and puts every snapped plane through its centroid.
TEST(SegmentRegularize, OffGivesTheLeastSquaresPlanesAndOnChangesOnlySnappedOnes)
{
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 5});
    const Regularized off =
        segment_noisy(b.noisy, true, {.project_contours = false, .regularize = false});
    const Regularized on = segment_noisy(b.noisy, true, {.project_contours = false});
    const Structure& a = off.structure;
    const Structure& c = on.structure;
    EXPECT_EQ(a.stats.planes_snapped_horizontal + a.stats.planes_snapped_vertical +
                  a.stats.planes_snapped_azimuth,
              0U);
    EXPECT_EQ(a.stats.regularize_sigmas, 0.0);
    EXPECT_EQ(c.stats.regularize_sigmas, 3.0);
    EXPECT_EQ(c.stats.regularize_max_deg, 10.0);
    EXPECT_EQ(c.stats.position_noise_m, on.filter.rms_total_displacement_m);

    // The least-squares planes, refitted from the (unprojected) mesh.
    std::vector<detail::AreaMoments> moments(a.regions.size());
    for (const FaceHandle f : off.mesh.faces())
    {
        const int r = a.face_region[static_cast<std::size_t>(f.idx())];
        if (r < 0)
        {
            continue;
        }
        const Vec3d centre = a.regions[static_cast<std::size_t>(r)].centroid;
        auto corner = off.mesh.cfv_begin(f);
        const Vec3d p0 = off.mesh.point(*corner++) - centre;
        const Vec3d p1 = off.mesh.point(*corner++) - centre;
        const Vec3d p2 = off.mesh.point(*corner) - centre;
        moments[static_cast<std::size_t>(r)].add_triangle(p0, p1, p2);
    }
    std::size_t snapped = 0;
    ASSERT_EQ(a.regions.size(), c.regions.size());
    EXPECT_EQ(a.face_region, c.face_region);
    for (std::size_t r = 0; r < a.regions.size(); ++r)
    {
        const Region& ra = a.regions[r];
        const Region& rc = c.regions[r];
        EXPECT_FALSE(ra.snapped_horizontal || ra.snapped_vertical || ra.snapped_azimuth);
        const detail::PlaneFit fit = detail::fit_plane(moments[r]);
        ASSERT_TRUE(fit.valid);
        EXPECT_LT(testing::angle_deg(ra.plane.normal, fit.plane.normal), 1e-9) << r;
        EXPECT_NEAR(ra.plane.signed_distance(ra.centroid), 0.0, 1e-9) << r;
        EXPECT_NEAR(ra.rms_m, fit.rms_m, 1e-9) << r;

        EXPECT_EQ(ra.area_m2, rc.area_m2);
        EXPECT_EQ(ra.centroid, rc.centroid);
        if (rc.snapped_horizontal || rc.snapped_vertical || rc.snapped_azimuth)
        {
            ++snapped;
            EXPECT_LE(testing::angle_deg(ra.plane.normal, rc.plane.normal), 10.0 + 1e-9);
            EXPECT_NEAR(rc.plane.signed_distance(rc.centroid), 0.0, 1e-9);
            EXPECT_GE(rc.rms_m, ra.rms_m - 1e-12) << "the least-squares plane fits best";
            if (rc.snapped_horizontal)
            {
                EXPECT_EQ(std::abs(rc.plane.normal[2]), 1.0);
            }
            if (rc.snapped_vertical)
            {
                EXPECT_EQ(rc.plane.normal[2], 0.0);
            }
        }
        else
        {
            EXPECT_EQ(ra.plane.normal, rc.plane.normal) << r;
            EXPECT_EQ(ra.plane.d, rc.plane.d) << r;
            EXPECT_EQ(ra.rms_m, rc.rms_m) << r;
        }
    }
    EXPECT_GT(snapped, 10U);
    EXPECT_EQ(c.stats.planes_snapped_horizontal + c.stats.planes_snapped_vertical,
              static_cast<std::size_t>(std::count_if(
                  c.regions.begin(), c.regions.end(),
                  [](const Region& r) { return r.snapped_horizontal || r.snapped_vertical; })));

    // No tolerance, no snap: k = 0 or a zero angle cap leave every noisy plane as measured.
    for (const SegmentParams& none :
         {SegmentParams{.project_contours = false, .regularize_sigmas = 0.0},
          SegmentParams{.project_contours = false, .regularize_max_deg = 0.0}})
    {
        const Regularized z = segment_noisy(b.noisy, true, none);
        EXPECT_EQ(z.structure.stats.planes_snapped_horizontal +
                      z.structure.stats.planes_snapped_vertical +
                      z.structure.stats.planes_snapped_azimuth,
                  0U);
    }
}

// Without the filter there is no filter noise estimate: each region's own RMS is the noise, and
// the raw noisy positions show it fully.
TEST(SegmentRegularize, UnfilteredInputUsesEachRegionsRms)
{
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::dormers, .edge_length_m = 0.5, .noise_ratio = 0.1, .seed = 5});
    const Regularized on = segment_noisy(b.noisy, false);
    const Regularized off = segment_noisy(b.noisy, false, {.regularize = false});
    const SegmentStats& stats = on.structure.stats;
    EXPECT_EQ(stats.position_noise_m, 0.0);
    EXPECT_GE(stats.planes_snapped_vertical, 10U);
    EXPECT_GE(stats.planes_snapped_horizontal, 3U);
    const testing::Match m = testing::match_regions(b, on.structure, kSmallM2);
    const testing::Match raw = testing::match_regions(b, off.structure, kSmallM2);
    EXPECT_EQ(m.matched, raw.matched);
    EXPECT_LT(m.max_small_normal_error_deg, 1.0);
    EXPECT_LT(m.max_normal_error_deg, 1.0);
    EXPECT_GT(raw.max_small_normal_error_deg, m.max_small_normal_error_deg);
}

// The filter reports the noise it removed, and simplify() hands it to segment() unless the caller
// set a value.
TEST(SegmentRegularize, SimplifyTakesThePositionNoiseFromTheFilter)
{
    const synth::SyntheticBuilding b = synth::make_building(
        {.shape = Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.2, .seed = 2});
    const double sigma = 0.2 * b.mean_edge_length_m;
    const auto run_simplify = [&](const SimplifyParams& params)
    {
        Mesh mesh = b.noisy;
        auto report = simplify(mesh, params);
        EXPECT_TRUE(report.ok()) << report.status.detail;
        return report.ok() ? *report : SimplifyReport{};
    };
    const SimplifyReport chained = run_simplify({});
    EXPECT_GT(chained.filter.rms_total_displacement_m, 0.5 * sigma);
    EXPECT_LT(chained.filter.rms_total_displacement_m, 1.5 * sigma);
    EXPECT_EQ(chained.segment.position_noise_m, chained.filter.rms_total_displacement_m);
    EXPECT_GT(chained.segment.planes_snapped_vertical, 0U);

    SimplifyParams own;
    own.segment.position_noise_m = 0.01;
    EXPECT_EQ(run_simplify(own).segment.position_noise_m, 0.01);

    SimplifyParams unfiltered;
    unfiltered.run_filter = false;
    EXPECT_EQ(run_simplify(unfiltered).segment.position_noise_m, 0.0);

    // A clean input: the filter has (almost) nothing to remove.
    Mesh clean = b.clean;
    auto report = filter(clean);
    ASSERT_TRUE(report.ok());
    EXPECT_LT(report->rms_total_displacement_m, 0.1 * sigma);
}

TEST(SegmentRegularize, RejectsOutOfRangeParams)
{
    const auto rejected = [](const SegmentParams& p)
    {
        const Status s = validate(p);
        return !s.ok() && s.code == Errc::bad_params && !s.detail.empty();
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(rejected({.regularize_sigmas = -1.0}));
    EXPECT_TRUE(rejected({.regularize_sigmas = nan}));
    EXPECT_TRUE(rejected({.regularize_max_deg = 90.0}));
    EXPECT_TRUE(rejected({.regularize_max_deg = -0.5}));
    EXPECT_TRUE(rejected({.position_noise_m = -0.1}));
    EXPECT_TRUE(rejected({.position_noise_m = std::numeric_limits<double>::infinity()}));
    EXPECT_TRUE(validate(SegmentParams{.regularize_sigmas = 0.0, .regularize_max_deg = 0.0}).ok());
}

}  // namespace
}  // namespace citylod
