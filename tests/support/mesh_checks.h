#pragma once
// Geometric checks shared by the tests: distances to a reference surface and mesh validity.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::testing
{

// Closest distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
inline double point_triangle_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b,
                                      const Vec3d& c)
{
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return (p - a).norm();
    const Vec3d bp = p - b;
    const double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return (p - b).norm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return (p - (a + ab * (d1 / (d1 - d3)))).norm();
    const Vec3d cp = p - c;
    const double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return (p - c).norm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return (p - (a + ac * (d2 / (d2 - d6)))).norm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// The corners of every face, in face order.
inline std::vector<std::array<Vec3d, 3>> triangles_of(const Mesh& mesh)
{
    std::vector<std::array<Vec3d, 3>> triangles;
    triangles.reserve(mesh.n_faces());
    for (auto f : mesh.faces())
    {
        auto fv = mesh.cfv_iter(f);
        const Vec3d a = mesh.point(*fv);
        const Vec3d b = mesh.point(*++fv);
        const Vec3d c = mesh.point(*++fv);
        triangles.push_back({a, b, c});
    }
    return triangles;
}

// Brute-force distance to a mesh: fine for test meshes of a few thousand faces.
class SurfaceDistance
{
public:
    explicit SurfaceDistance(const Mesh& reference) : triangles_(triangles_of(reference)) {}

    [[nodiscard]] double operator()(const Vec3d& p) const
    {
        double best = std::numeric_limits<double>::max();
        for (const auto& t : triangles_)
        {
            best = std::min(best, point_triangle_distance(p, t[0], t[1], t[2]));
        }
        return best;
    }

private:
    std::vector<std::array<Vec3d, 3>> triangles_;
};

// Points spread over the faces (centroid and the three edge midpoints' centroids), area-weighted
// enough for symmetric error estimates in tests.
inline std::vector<Vec3d> surface_samples(const Mesh& mesh, int per_face = 4)
{
    std::vector<Vec3d> samples;
    for (auto f : mesh.faces())
    {
        auto fv = mesh.cfv_iter(f);
        const Vec3d a = mesh.point(*fv);
        const Vec3d b = mesh.point(*++fv);
        const Vec3d c = mesh.point(*++fv);
        samples.push_back((a + b + c) / 3.0);
        if (per_face >= 4)
        {
            samples.push_back((a * 4 + b + c) / 6.0);
            samples.push_back((a + b * 4 + c) / 6.0);
            samples.push_back((a + b + c * 4) / 6.0);
        }
    }
    return samples;
}

// Empty when the mesh is a valid output: no deleted leftovers, no isolated vertex, no vertex whose
// faces form more than one fan, no degenerate or NaN face.
inline std::string validity_problem(const Mesh& mesh, double min_area = 1e-12)
{
    for (auto v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            return "vertex " + std::to_string(v.idx()) + " is not finite";
        if (mesh.is_isolated(v))
            return "vertex " + std::to_string(v.idx()) + " is isolated";
        int boundary_out = 0;
        for (auto h : mesh.voh_range(v))
            boundary_out += mesh.is_boundary(h) ? 1 : 0;
        if (boundary_out > 1)
            return "vertex " + std::to_string(v.idx()) + " is non-manifold";
        if (!mesh.is_manifold(v))
            return "vertex " + std::to_string(v.idx()) + " is non-manifold";
    }
    for (auto f : mesh.faces())
    {
        if (!(mesh.calc_face_area(f) > min_area))
            return "face " + std::to_string(f.idx()) + " is degenerate";
    }
    return {};
}

inline std::size_t boundary_loop_count(const Mesh& mesh)
{
    std::vector<bool> seen(mesh.n_halfedges(), false);
    std::size_t loops = 0;
    for (auto h : mesh.halfedges())
    {
        if (!mesh.is_boundary(h) || seen[static_cast<std::size_t>(h.idx())])
            continue;
        ++loops;
        auto g = h;
        do
        {
            seen[static_cast<std::size_t>(g.idx())] = true;
            g = mesh.next_halfedge_handle(g);
        } while (g != h);
    }
    return loops;
}

// Signed volume (positive for an outward-oriented closed mesh).
inline double signed_volume(const Mesh& mesh)
{
    double volume = 0.0;
    for (auto f : mesh.faces())
    {
        auto fv = mesh.cfv_iter(f);
        const Vec3d a = mesh.point(*fv);
        const Vec3d b = mesh.point(*++fv);
        const Vec3d c = mesh.point(*++fv);
        volume += OpenMesh::dot(a, OpenMesh::cross(b, c)) / 6.0;
    }
    return volume;
}

}  // namespace citylod::testing
