#pragma once
// Helpers of the collapse tests on synthetic buildings: the truth planes still present, a plane
// with a hole, and its border.

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/metrics.h"
#include "citylod/synth/building.h"

namespace citylod::testing
{

//! How many of \p b's true planes \p mesh still has (measure_plane_fidelity's criterion).
inline std::size_t truth_planes_present(const synth::SyntheticBuilding& b, const Mesh& mesh)
{
    std::vector<ReferencePlane> truth;
    for (const auto& plane : b.planes)
    {
        truth.push_back({plane.plane, plane.area_m2});
    }
    const auto fidelity = measure_plane_fidelity(truth, mesh);
    if (!fidelity.ok())
    {
        ADD_FAILURE() << fidelity.status.detail;
        return 0;
    }
    return fidelity->planes_present;
}

//! The clean 10 x 10 m plane of the synthetic shapes at \p edge_m, without the faces within 2 m
//! of its centre: a border and a hole.
inline Mesh plane_with_hole(double edge_m)
{
    Mesh mesh = synth::make_building(
                    {.shape = synth::Shape::plane, .edge_length_m = edge_m, .noise_ratio = 0.0})
                    .clean;
    for (auto f : mesh.faces())
    {
        if ((mesh.calc_face_centroid(f) - Vec3d(5, 5, 0)).norm() < 2.0)
        {
            mesh.delete_face(f, true);
        }
    }
    mesh.garbage_collection();
    return mesh;
}

//! Lexicographic order of positions, for sorting and searching them.
inline bool by_coordinates(const Vec3d& a, const Vec3d& b)
{
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

//! The positions of \p mesh's border vertices, sorted by coordinates: the same list before and
//! after a collapse whose border is locked.
inline std::vector<Vec3d> sorted_border_points(const Mesh& mesh)
{
    std::vector<Vec3d> border;
    for (auto v : mesh.vertices())
    {
        if (mesh.is_boundary(v))
        {
            border.push_back(mesh.point(v));
        }
    }
    std::sort(border.begin(), border.end(), by_coordinates);
    return border;
}

//! Empty when \p mesh's border vertices are \p before (sorted_border_points), each within
//! \p tolerance; otherwise what moved.
inline std::string border_moved(const std::vector<Vec3d>& before, const Mesh& mesh,
                                double tolerance)
{
    const std::vector<Vec3d> after = sorted_border_points(mesh);
    if (after.size() != before.size())
    {
        return std::to_string(before.size()) + " border vertices became " +
               std::to_string(after.size());
    }
    std::size_t moved = 0;
    for (std::size_t i = 0; i < before.size(); ++i)
    {
        moved += (before[i] - after[i]).norm() < tolerance ? 0U : 1U;
    }
    return moved == 0 ? std::string() : std::to_string(moved) + " border vertices moved";
}

}  // namespace citylod::testing
