// Stage 1 (mesh filtering, paper section 3.1) on synthetic buildings with known planes.

#include "citylod/core/filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "citylod/synth/building.h"

namespace citylod
{
namespace
{

using synth::Shape;
using synth::SyntheticBuilding;

std::size_t index(OpenMesh::BaseHandle h)
{
    return static_cast<std::size_t>(h.idx());
}

double angle_deg(const Vec3d& a, const Vec3d& b)
{
    const double c = std::clamp(OpenMesh::dot(a.normalized(), b.normalized()), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
}

// The truth planes a vertex touches.
std::set<int> planes_of_vertex(const SyntheticBuilding& b, const Mesh& mesh, VertexHandle v)
{
    std::set<int> planes;
    for (auto f : mesh.vf_range(v))
    {
        planes.insert(b.face_plane[index(f)]);
    }
    return planes;
}

// True when a corner of face f lies on a crease (touches faces of another truth plane).
bool touches_crease(const SyntheticBuilding& b, const Mesh& mesh, FaceHandle f)
{
    for (auto v : mesh.fv_range(f))
    {
        if (planes_of_vertex(b, mesh, v).size() > 1)
        {
            return true;
        }
    }
    return false;
}

// The two roof planes of a gable house: tilted, facing -y and +y.
std::pair<int, int> roof_planes(const SyntheticBuilding& b)
{
    int front = -1;
    int back = -1;
    for (std::size_t i = 0; i < b.planes.size(); ++i)
    {
        const Vec3d& n = b.planes[i].plane.normal;
        if (n[2] > 0.1 && n[1] < -0.1)
        {
            front = static_cast<int>(i);
        }
        if (n[2] > 0.1 && n[1] > 0.1)
        {
            back = static_cast<int>(i);
        }
    }
    return {front, back};
}

int plane_with_normal(const SyntheticBuilding& b, const Vec3d& normal)
{
    for (std::size_t i = 0; i < b.planes.size(); ++i)
    {
        if (angle_deg(b.planes[i].plane.normal, normal) < 1.0)
        {
            return static_cast<int>(i);
        }
    }
    return -1;
}

// Mean angle between the filtered normal and the truth normal over the faces not touching a crease,
// per truth plane; and the mean filtered normal of those faces.
struct PlaneAccuracy
{
    std::vector<double> mean_error_deg;
    std::vector<Vec3d> mean_normal;
};

PlaneAccuracy plane_accuracy(const SyntheticBuilding& b, const Mesh& mesh,
                             const std::vector<Vec3d>& normals)
{
    PlaneAccuracy acc;
    acc.mean_error_deg.assign(b.planes.size(), 0.0);
    acc.mean_normal.assign(b.planes.size(), Vec3d(0.0, 0.0, 0.0));
    std::vector<int> count(b.planes.size(), 0);
    for (auto f : mesh.faces())
    {
        const int p = b.face_plane[index(f)];
        if (p < 0 || touches_crease(b, mesh, f))
        {
            continue;
        }
        const auto k = static_cast<std::size_t>(p);
        acc.mean_error_deg[k] += angle_deg(normals[index(f)], b.planes[k].plane.normal);
        acc.mean_normal[k] += normals[index(f)];
        ++count[k];
    }
    for (std::size_t k = 0; k < b.planes.size(); ++k)
    {
        acc.mean_error_deg[k] /= std::max(count[k], 1);
        acc.mean_normal[k].normalize();
    }
    return acc;
}

// Mean normal error of the faces with a corner on the ridge (a vertex touching both roof planes).
double ridge_error_deg(const SyntheticBuilding& b, const Mesh& mesh,
                       const std::vector<Vec3d>& normals)
{
    const auto [front, back] = roof_planes(b);
    double sum = 0.0;
    int count = 0;
    for (auto f : mesh.faces())
    {
        const int p = b.face_plane[index(f)];
        if (p != front && p != back)
        {
            continue;
        }
        bool on_ridge = false;
        for (auto v : mesh.fv_range(f))
        {
            const auto planes = planes_of_vertex(b, mesh, v);
            on_ridge = on_ridge || (planes.count(front) > 0 && planes.count(back) > 0);
        }
        if (on_ridge)
        {
            sum += angle_deg(normals[index(f)], b.planes[static_cast<std::size_t>(p)].plane.normal);
            ++count;
        }
    }
    return sum / std::max(count, 1);
}

double plane_rms(const Mesh& mesh, const Plane& plane, const std::vector<char>& measured)
{
    double sum = 0.0;
    std::size_t count = 0;
    for (auto v : mesh.vertices())
    {
        if (measured[index(v)] != 0)
        {
            const double d = plane.signed_distance(mesh.point(v));
            sum += d * d;
            ++count;
        }
    }
    return std::sqrt(sum / static_cast<double>(count));
}

// Vertices at least \p rings edges away from the border.
std::vector<char> away_from_border(const Mesh& mesh, int rings)
{
    std::vector<int> distance(mesh.n_vertices(), rings);
    for (auto v : mesh.vertices())
    {
        if (mesh.is_boundary(v))
        {
            distance[index(v)] = 0;
        }
    }
    for (int r = 1; r < rings; ++r)
    {
        for (auto v : mesh.vertices())
        {
            if (distance[index(v)] == r - 1)
            {
                for (auto w : mesh.vv_range(v))
                {
                    distance[index(w)] = std::min(distance[index(w)], r);
                }
            }
        }
    }
    std::vector<char> measured(mesh.n_vertices());
    for (std::size_t i = 0; i < measured.size(); ++i)
    {
        measured[i] = distance[i] >= rings ? 1 : 0;
    }
    return measured;
}

std::vector<Vec3d> face_normals_of(const Mesh& mesh)
{
    std::vector<Vec3d> normals(mesh.n_faces());
    for (auto f : mesh.faces())
    {
        normals[index(f)] = mesh.calc_face_normal(f);
    }
    return normals;
}

std::vector<Vec3d> points_of(const Mesh& mesh)
{
    std::vector<Vec3d> points;
    for (auto v : mesh.vertices())
    {
        points.push_back(mesh.point(v));
    }
    return points;
}

bool all_finite(const Vec3d& v)
{
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// A noisy plane loses most of its noise; the fixed border does not move at all.
TEST(FilterPlane, NoiseDropsAndBorderStaysInPlace)
{
    const SyntheticBuilding b = synth::make_building(
        {.shape = Shape::plane, .edge_length_m = 0.25, .noise_ratio = 0.3, .seed = 3});
    const Plane& truth = b.planes.at(0).plane;
    // Border vertices keep their noise by design, and their neighbours have to meet them, so the
    // flatness is measured three rings inside.
    const std::vector<char> inside = away_from_border(b.noisy, 3);
    const double rms_before = plane_rms(b.noisy, truth, inside);

    // Heavy noise (30% of the edge) needs more smoothing than the paper's 15 single-pass
    // iterations.
    Mesh heavy = b.noisy;
    const auto report = filter(heavy, {.iterations = 30, .normal_passes = 3});
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_LT(plane_rms(heavy, truth, inside), rms_before / 5.0);

    Mesh paper = b.noisy;
    ASSERT_TRUE(filter(paper).ok());
    EXPECT_LT(plane_rms(paper, truth, inside), rms_before / 3.0);

    std::size_t border = 0;
    for (auto v : b.noisy.vertices())
    {
        if (b.noisy.is_boundary(v))
        {
            ++border;
            EXPECT_EQ(heavy.point(v), b.noisy.point(v));
            EXPECT_EQ(paper.point(v), b.noisy.point(v));
        }
    }
    EXPECT_EQ(report->fixed_vertices, border);

    Mesh free_border = b.noisy;
    const auto free_report = filter(free_border, {.fix_boundary = false});
    ASSERT_TRUE(free_report.ok());
    EXPECT_EQ(free_report->fixed_vertices, 0U);
    std::size_t moved = 0;
    for (auto v : b.noisy.vertices())
    {
        moved += b.noisy.is_boundary(v) && free_border.point(v) != b.noisy.point(v) ? 1U : 0U;
    }
    EXPECT_GT(moved, border / 2);
}

// A noisy gable house: faces recover their plane's normal, the ridge and the eaves keep their
// angle.
TEST(FilterGable, PlanesRecoveredAndCreasesKept)
{
    const SyntheticBuilding b = synth::make_building(
        {.shape = Shape::gable, .edge_length_m = 0.3, .noise_ratio = 0.25, .seed = 11});
    Mesh mesh = b.noisy;
    // Three filterings per iteration: at 25% noise the paper's single pass leaves about 2.5 deg.
    const auto report = filter(mesh, {.normal_passes = 3});
    ASSERT_TRUE(report.ok()) << report.status.detail;
    ASSERT_EQ(report->face_normals.size(), mesh.n_faces());

    const PlaneAccuracy before = plane_accuracy(b, b.noisy, face_normals_of(b.noisy));
    const PlaneAccuracy after = plane_accuracy(b, mesh, report->face_normals);
    for (std::size_t k = 0; k < b.planes.size(); ++k)
    {
        EXPECT_GT(before.mean_error_deg[k], 15.0)
            << "plane " << k << " is not noisy enough for the test";
        EXPECT_LT(after.mean_error_deg[k], 2.0) << "plane " << k;
    }

    const auto [front, back] = roof_planes(b);
    const int wall = plane_with_normal(b, Vec3d(0.0, -1.0, 0.0));
    ASSERT_GE(front, 0);
    ASSERT_GE(back, 0);
    ASSERT_GE(wall, 0);
    const auto f = static_cast<std::size_t>(front);
    const auto k = static_cast<std::size_t>(back);
    const auto w = static_cast<std::size_t>(wall);
    const double ridge_truth = angle_deg(b.planes[f].plane.normal, b.planes[k].plane.normal);
    const double eaves_truth = angle_deg(b.planes[f].plane.normal, b.planes[w].plane.normal);
    EXPECT_NEAR(angle_deg(after.mean_normal[f], after.mean_normal[k]), ridge_truth, 3.0);
    EXPECT_NEAR(angle_deg(after.mean_normal[f], after.mean_normal[w]), eaves_truth, 3.0);
}

// Fig. 3 ablation: without beta the ridge is rounded. Measured with the isotropic neighbourhood,
// where beta is the only thing keeping the two roof planes apart (the topological neighbourhood's
// theta test already drops the faces across a 74 deg ridge, with or without beta).
TEST(FilterGable, WithoutBetaTheRidgeIsRounded)
{
    const SyntheticBuilding b = synth::make_building(
        {.shape = Shape::gable, .edge_length_m = 0.3, .noise_ratio = 0.25, .seed = 11});
    Mesh full = b.noisy;
    const auto full_report = filter(full, {.neighbourhood = Neighbourhood::geometric});
    Mesh no_beta = b.noisy;
    const auto no_beta_report =
        filter(no_beta, {.neighbourhood = Neighbourhood::geometric, .use_beta = false});
    ASSERT_TRUE(full_report.ok());
    ASSERT_TRUE(no_beta_report.ok());
    const double full_error = ridge_error_deg(b, full, full_report->face_normals);
    const double no_beta_error = ridge_error_deg(b, no_beta, no_beta_report->face_normals);
    EXPECT_GT(no_beta_error, 1.5 * full_error);
    EXPECT_GT(no_beta_error, full_error + 8.0);
}

struct Snapshot
{
    std::vector<Vec3d> points;
    std::vector<Vec3d> face_normals;
    std::vector<Vec3d> mesh_normals;
    FilterReport report;
};

Snapshot run_with_threads(const Mesh& input, const FilterParams& params, int threads)
{
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    Snapshot s;
    arena.execute(
        [&]
        {
            Mesh mesh = input;
            auto report = filter(mesh, params);
            EXPECT_TRUE(report.ok());
            s.points = points_of(mesh);
            for (auto f : mesh.faces())
            {
                s.mesh_normals.push_back(mesh.normal(f));
            }
            s.report = *report;
            s.face_normals = report->face_normals;
        });
    return s;
}

TEST(FilterDeterminism, SameBitsOnOneTwoAndFourThreads)
{
    const SyntheticBuilding b = synth::make_building(
        {.shape = Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.3, .seed = 5});
    // Automatic mode on crumpled input runs geometric and topological iterations; extra passes and
    // sweeps cover the remaining code paths.
    for (const FilterParams& params :
         {FilterParams{}, FilterParams{.iterations = 6, .normal_passes = 2, .vertex_sweeps = 2},
          FilterParams{.iterations = 4, .neighbourhood = Neighbourhood::geometric}})
    {
        const Snapshot one = run_with_threads(b.noisy, params, 1);
        if (params.neighbourhood == Neighbourhood::automatic)
        {
            EXPECT_EQ(one.report.neighbourhood_used, Neighbourhood::automatic);
        }
        for (int threads : {2, 4})
        {
            const Snapshot many = run_with_threads(b.noisy, params, threads);
            EXPECT_EQ(many.points, one.points) << threads << " threads";
            EXPECT_EQ(many.face_normals, one.face_normals) << threads << " threads";
            EXPECT_EQ(many.mesh_normals, one.mesh_normals) << threads << " threads";
            EXPECT_EQ(many.report.iterations_run, one.report.iterations_run);
            EXPECT_EQ(many.report.max_displacement_m, one.report.max_displacement_m);
            EXPECT_EQ(many.report.mean_displacement_m, one.report.mean_displacement_m);
            EXPECT_EQ(many.report.initial_dispersion_deg, one.report.initial_dispersion_deg);
            EXPECT_EQ(many.report.geometric_iterations, one.report.geometric_iterations);
        }
    }
}

// Zero-area faces (collinear corners, coincident corners) and a lone triangle: no NaN anywhere.
TEST(FilterDegenerate, ZeroAreaAndIsolatedFacesGiveNoNaN)
{
    Mesh mesh;
    std::vector<VertexHandle> grid;
    for (int y = 0; y < 4; ++y)
    {
        for (int x = 0; x < 4; ++x)
        {
            grid.push_back(mesh.add_vertex(Vec3d(x, y, 0.05 * ((x * 7 + y * 3) % 5))));
        }
    }
    const auto at = [&](int x, int y) { return grid[static_cast<std::size_t>(y * 4 + x)]; };
    for (int y = 0; y < 3; ++y)
    {
        for (int x = 0; x < 3; ++x)
        {
            if (x == 1 && y == 1)
            {
                continue;
            }
            mesh.add_face(at(x, y), at(x + 1, y), at(x + 1, y + 1));
            mesh.add_face(at(x, y), at(x + 1, y + 1), at(x, y + 1));
        }
    }
    // The hole's cell, tiled with a sliver whose corners are collinear (mid lies on the diagonal)
    // and two triangles with coincident corners (twin sits on top of corner (1, 2)).
    const VertexHandle mid = mesh.add_vertex((mesh.point(at(1, 1)) + mesh.point(at(2, 2))) * 0.5);
    const VertexHandle twin = mesh.add_vertex(mesh.point(at(1, 2)));
    mesh.add_face(at(1, 1), at(2, 1), at(2, 2));
    mesh.add_face(at(1, 1), at(2, 2), mid);
    mesh.add_face(mid, at(2, 2), twin);
    mesh.add_face(twin, at(2, 2), at(1, 2));
    mesh.add_face(at(1, 1), mid, twin);
    mesh.add_face(at(1, 1), twin, at(1, 2));
    // A lone triangle far away, and one whose corners coincide.
    mesh.add_face(mesh.add_vertex(Vec3d(10, 10, 0)), mesh.add_vertex(Vec3d(11, 10, 0)),
                  mesh.add_vertex(Vec3d(10, 11, 0.2)));
    mesh.add_face(mesh.add_vertex(Vec3d(20, 0, 0)), mesh.add_vertex(Vec3d(20, 0, 0)),
                  mesh.add_vertex(Vec3d(20, 0, 0)));

    ASSERT_EQ(mesh.n_faces(), 16U + 6U + 2U);
    for (Neighbourhood mode : {Neighbourhood::topological, Neighbourhood::geometric})
    {
        Mesh filtered = mesh;
        const auto report = filter(filtered, {.neighbourhood = mode, .fix_boundary = false});
        ASSERT_TRUE(report.ok()) << report.status.detail;
        EXPECT_EQ(report->degenerate_faces, 4U);
        for (auto v : filtered.vertices())
        {
            EXPECT_TRUE(all_finite(filtered.point(v))) << "vertex " << v.idx();
        }
        ASSERT_EQ(report->face_normals.size(), filtered.n_faces());
        for (auto f : filtered.faces())
        {
            const Vec3d& n = report->face_normals[index(f)];
            EXPECT_TRUE(all_finite(n)) << "face " << f.idx();
            EXPECT_TRUE(all_finite(filtered.normal(f))) << "face " << f.idx();
            const double length = n.norm();
            EXPECT_TRUE(length == 0.0 || std::abs(length - 1.0) < 1e-12) << "face " << f.idx();
        }
    }
}

TEST(FilterDegenerate, AllCornersAtOnePoint)
{
    Mesh mesh;
    const Vec3d p(1.0, 2.0, 3.0);
    mesh.add_face(mesh.add_vertex(p), mesh.add_vertex(p), mesh.add_vertex(p));
    const auto report = filter(mesh);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    EXPECT_EQ(report->iterations_run, 0);
    EXPECT_EQ(report->face_normals.size(), 1U);
    EXPECT_TRUE(all_finite(report->face_normals[0]));
}

// Deleted faces (no garbage collection yet) are skipped; the others keep their indices.
TEST(FilterDegenerate, DeletedFacesAreSkipped)
{
    const SyntheticBuilding b = synth::make_building(
        {.shape = Shape::plane, .edge_length_m = 1.0, .noise_ratio = 0.2, .seed = 4});
    Mesh mesh = b.noisy;
    const FaceHandle gone(static_cast<int>(mesh.n_faces() / 2));
    mesh.delete_face(gone, false);
    const auto report = filter(mesh);
    ASSERT_TRUE(report.ok()) << report.status.detail;
    ASSERT_EQ(report->face_normals.size(), mesh.n_faces());
    EXPECT_EQ(report->face_normals[index(gone)], Vec3d(0.0, 0.0, 0.0));
    for (auto f : mesh.faces())
    {
        EXPECT_NEAR(report->face_normals[index(f)].norm(), 1.0, 1e-12);
    }
    // The hole's rim is a border now and stays in place.
    for (auto v : mesh.vertices())
    {
        if (mesh.is_boundary(v))
        {
            EXPECT_EQ(mesh.point(v), b.noisy.point(v));
        }
    }
}

TEST(FilterReport, NeighbourhoodDecision)
{
    const SyntheticBuilding clean =
        synth::make_building({.shape = Shape::flat, .edge_length_m = 0.5, .seed = 2});
    Mesh mesh = clean.noisy;
    const auto calm = filter(mesh);
    ASSERT_TRUE(calm.ok());
    EXPECT_EQ(calm->neighbourhood_used, Neighbourhood::topological);
    EXPECT_EQ(calm->geometric_iterations, 0);
    EXPECT_LT(calm->initial_dispersion_deg, 1.0);
    EXPECT_TRUE(calm->converged);  // already flat: nothing moves
    EXPECT_EQ(calm->iterations_run, 1);
    EXPECT_NEAR(calm->sigma_dist_m, mean_edge_length(clean.noisy), 1e-9);

    const SyntheticBuilding noisy = synth::make_building(
        {.shape = Shape::flat, .edge_length_m = 0.5, .noise_ratio = 0.3, .seed = 2});
    Mesh crumpled = noisy.noisy;
    const auto automatic = filter(crumpled);
    ASSERT_TRUE(automatic.ok());
    EXPECT_GT(automatic->initial_dispersion_deg, FilterParams{}.crumpled_dispersion_deg);
    EXPECT_EQ(automatic->neighbourhood_used, Neighbourhood::automatic);
    EXPECT_GE(automatic->geometric_iterations, 1);
    EXPECT_LE(automatic->geometric_iterations, FilterParams{}.max_geometric_iterations);
    EXPECT_GT(automatic->geometric_radius_m, 0.0);
    EXPECT_EQ(automatic->seconds_per_iteration.size(),
              static_cast<std::size_t>(automatic->iterations_run));

    for (Neighbourhood forced : {Neighbourhood::topological, Neighbourhood::geometric})
    {
        Mesh copy = noisy.noisy;
        const auto report = filter(copy, {.iterations = 3, .neighbourhood = forced});
        ASSERT_TRUE(report.ok());
        EXPECT_EQ(report->neighbourhood_used, forced);
        EXPECT_EQ(report->geometric_iterations, forced == Neighbourhood::geometric ? 3 : 0);
    }
}

TEST(FilterParamsTest, ValidateRejectsBadValues)
{
    EXPECT_TRUE(validate(FilterParams{}).ok());
    const std::vector<FilterParams> bad = {
        {.iterations = -1},
        {.theta_deg = 0.0},
        {.theta_deg = 95.0},
        {.theta_deg = std::nan("")},
        {.neighbourhood = static_cast<Neighbourhood>(7)},
        {.stop_displacement_ratio = -1e-3},
        {.stop_displacement_ratio = std::numeric_limits<double>::infinity()},
        {.sigma_dist_m = -1.0},
        {.geometric_radius_ratio = 0.0},
        {.geometric_radius_ratio = 50.0},
        {.crumpled_dispersion_deg = -1.0},
        {.max_geometric_iterations = -1},
        {.normal_passes = 0},
        {.vertex_sweeps = 0},
    };
    Mesh mesh;
    mesh.add_face(mesh.add_vertex(Vec3d(0, 0, 0)), mesh.add_vertex(Vec3d(1, 0, 0)),
                  mesh.add_vertex(Vec3d(0, 1, 0)));
    for (std::size_t i = 0; i < bad.size(); ++i)
    {
        EXPECT_EQ(validate(bad[i]).code, Errc::bad_params) << "case " << i;
        Mesh copy = mesh;
        EXPECT_EQ(filter(copy, bad[i]).status.code, Errc::bad_params) << "case " << i;
    }
}

TEST(FilterParamsTest, RejectsEmptyAndNonFiniteMeshes)
{
    Mesh empty;
    EXPECT_EQ(filter(empty).status.code, Errc::empty_mesh);

    Mesh nan_mesh;
    nan_mesh.add_face(nan_mesh.add_vertex(Vec3d(0, 0, 0)), nan_mesh.add_vertex(Vec3d(1, 0, 0)),
                      nan_mesh.add_vertex(Vec3d(0, std::nan(""), 0)));
    EXPECT_EQ(filter(nan_mesh).status.code, Errc::invalid_geometry);
}

TEST(FilterParamsTest, NeighbourhoodNames)
{
    for (Neighbourhood mode :
         {Neighbourhood::automatic, Neighbourhood::topological, Neighbourhood::geometric})
    {
        Neighbourhood parsed = Neighbourhood::topological;
        ASSERT_TRUE(neighbourhood_from_string(to_string(mode), parsed));
        EXPECT_EQ(parsed, mode);
    }
    Neighbourhood parsed = Neighbourhood::topological;
    EXPECT_TRUE(neighbourhood_from_string("auto", parsed));
    EXPECT_EQ(parsed, Neighbourhood::automatic);
    EXPECT_FALSE(neighbourhood_from_string("isotropic", parsed));
    EXPECT_EQ(parsed, Neighbourhood::automatic);
}

}  // namespace
}  // namespace citylod
