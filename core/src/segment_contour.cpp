// Contour edges and their projection: Li & Nan 2021, section 3.2, "Contour feature extraction".
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings. ISPRS Journal of
//   Photogrammetry and Remote Sensing 173 (2021), section 3.2.
//
// The paper projects the two vertices of a contour edge onto the intersection line of its two
// region planes. A vertex where three or more regions meet lies on several such lines that do not
// cross exactly at one point, so projecting it line by line leaves it wherever the last line put
// it. We instead move every contour vertex to the least-squares point of all the planes of its
// regions, restricted to the well-conditioned directions:
//
//        plane A | plane B          two planes: the closest point on the line A ^ B
//                |                  three planes: their common point (a corner of the building)
//        ---- v -+----- plane C     near-parallel planes: that direction is left free
//
// The restriction is a pseudo-inverse of N = sum n n^T, keeping the eigen-directions with
// eigenvalue >= 1 - cos(min angle): for two planes the eigenvalues are 1 +- cos(angle), so this
// is exactly "the planes are at least min angle apart".

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/segment_internal.h"

namespace citylod::detail
{
namespace
{

// A projected face must keep this share of its area, projected on its old normal (chosen by us:
// it only catches faces that fold over or collapse onto a line; a face next to a crease usually
// keeps more than half of its area).
constexpr double kMinAreaKept = 0.05;

double min_eigenvalue_for(double min_angle_deg)
{
    return 1.0 - std::cos(min_angle_deg * std::numbers::pi / 180.0);
}

enum class Move : std::uint8_t
{
    none,
    line,
    corner,
    parallel,
    far,
};

}  // namespace

Vec3d project_onto_planes(const Vec3d& p, std::span<const Plane> planes, double min_eigenvalue,
                          int& rank)
{
    Matrix3 n_sum{};
    Vec3d gradient(0.0, 0.0, 0.0);  // sum n (n.p + d): the residual of the point in normal space
    for (const Plane& plane : planes)
    {
        const Vec3d& n = plane.normal;
        for (std::size_t i = 0; i < 3; ++i)
        {
            for (std::size_t j = 0; j < 3; ++j)
            {
                n_sum[i][j] += n[i] * n[j];
            }
        }
        gradient += n * plane.signed_distance(p);
    }
    const Eigen3 eigen = symmetric_eigen(n_sum);
    Vec3d correction(0.0, 0.0, 0.0);
    rank = 0;
    for (std::size_t k = 0; k < 3; ++k)
    {
        if (eigen.values[k] >= min_eigenvalue)
        {
            const Vec3d& u = eigen.vectors[k];
            correction -= u * (OpenMesh::dot(u, gradient) / eigen.values[k]);
            ++rank;
        }
    }
    return p + correction;
}

void find_contours(const Mesh& mesh, double min_angle_deg, Structure& structure)
{
    const double min_eigenvalue = min_eigenvalue_for(min_angle_deg);
    const double min_sin = std::sin(min_angle_deg * std::numbers::pi / 180.0);
    structure.contour_edges.clear();
    structure.contour_lines.clear();
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
    for (const EdgeHandle e : mesh.edges())
    {
        const FaceHandle f0 = mesh.face_handle(mesh.halfedge_handle(e, 0));
        const FaceHandle f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
        if (!f0.is_valid() || !f1.is_valid())
        {
            continue;
        }
        const std::int32_t r0 = structure.face_region[static_cast<std::size_t>(f0.idx())];
        const std::int32_t r1 = structure.face_region[static_cast<std::size_t>(f1.idx())];
        if (r0 < 0 || r1 < 0 || r0 == r1)
        {
            continue;
        }
        ContourLine line;
        line.region_a = std::min(r0, r1);
        line.region_b = std::max(r0, r1);
        const Plane planes[2] = {structure.regions[static_cast<std::size_t>(line.region_a)].plane,
                                 structure.regions[static_cast<std::size_t>(line.region_b)].plane};
        const HalfedgeHandle h = mesh.halfedge_handle(e, 0);
        const Vec3d midpoint =
            (mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h))) * 0.5;
        const Vec3d direction = OpenMesh::cross(planes[0].normal, planes[1].normal);
        const double sine = direction.norm();
        int rank = 0;
        if (sine >= min_sin)
        {
            line.point = project_onto_planes(midpoint, planes, min_eigenvalue, rank);
            line.direction = direction / sine;
        }
        else
        {
            line.point = midpoint;
        }
        structure.contour_edges.push_back(static_cast<std::uint32_t>(e.idx()));
        structure.contour_lines.push_back(line);
        pairs.emplace_back(line.region_a, line.region_b);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    structure.region_graph = std::move(pairs);
}

ProjectionCounts project_contour_vertices(Mesh& mesh, const Structure& structure,
                                          double min_angle_deg, double max_move_m,
                                          std::span<const std::uint8_t> locked)
{
    ProjectionCounts counts;
    const double min_eigenvalue = min_eigenvalue_for(min_angle_deg);
    std::vector<std::uint8_t> is_contour(mesh.n_vertices(), 0);
    for (const std::uint32_t e : structure.contour_edges)
    {
        const HalfedgeHandle h = mesh.halfedge_handle(EdgeHandle(static_cast<int>(e)), 0);
        is_contour[static_cast<std::size_t>(mesh.from_vertex_handle(h).idx())] = 1;
        is_contour[static_cast<std::size_t>(mesh.to_vertex_handle(h).idx())] = 1;
    }
    std::vector<std::uint32_t> vertices;
    for (std::size_t v = 0; v < is_contour.size(); ++v)
    {
        // The collapse's locks hold from here: a locked tile-cut vertex moved here would no longer
        // meet its neighbour tile's copy.
        if (is_contour[v] != 0 && (v >= locked.size() || locked[v] == 0))
        {
            vertices.push_back(static_cast<std::uint32_t>(v));
        }
    }

    // Each vertex's target depends on the planes and its own position only: a Jacobi step.
    std::vector<Vec3d> target(vertices.size());
    std::vector<Move> move(vertices.size(), Move::none);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, vertices.size()),
        [&](const tbb::blocked_range<std::size_t>& range)
        {
            std::vector<std::int32_t> regions;
            std::vector<Plane> planes;
            for (std::size_t i = range.begin(); i != range.end(); ++i)
            {
                const VertexHandle v(static_cast<int>(vertices[i]));
                regions.clear();
                for (const FaceHandle f : mesh.vf_range(v))
                {
                    const std::int32_t r = structure.face_region[static_cast<std::size_t>(f.idx())];
                    if (r >= 0)
                    {
                        regions.push_back(r);
                    }
                }
                std::sort(regions.begin(), regions.end());
                regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
                planes.clear();
                for (const std::int32_t r : regions)
                {
                    planes.push_back(structure.regions[static_cast<std::size_t>(r)].plane);
                }
                const Vec3d& p = mesh.point(v);
                int rank = 0;
                const Vec3d q = project_onto_planes(p, planes, min_eigenvalue, rank);
                if (rank < 2)
                {
                    move[i] = Move::parallel;
                }
                else if ((q - p).norm() > max_move_m)
                {
                    move[i] = Move::far;
                }
                else
                {
                    move[i] = rank == 3 ? Move::corner : Move::line;
                    target[i] = q;
                }
            }
        });

    std::vector<Vec3d> original(vertices.size());
    std::vector<std::int32_t> slot(mesh.n_vertices(), -1);  // vertex -> index in `vertices`
    for (std::size_t i = 0; i < vertices.size(); ++i)
    {
        const VertexHandle v(static_cast<int>(vertices[i]));
        original[i] = mesh.point(v);
        slot[vertices[i]] = static_cast<std::int32_t>(i);
        if (move[i] == Move::line || move[i] == Move::corner)
        {
            mesh.set_point(v, target[i]);
        }
    }

    // A vertex far from its line can fold a thin neighbouring triangle over, and where a region
    // border zig-zags (on curved parts) all three corners of a face can land on the same line,
    // leaving it with no area. Each round finds the faces that flipped or kept less than
    // kMinAreaKept of their area (measured along their old normal) and undoes the largest move of
    // each; reverting only restores original positions, so the rounds end at the latest with
    // nothing moved.
    std::vector<std::uint32_t> check_faces;
    for (std::size_t i = 0; i < vertices.size(); ++i)
    {
        if (move[i] == Move::line || move[i] == Move::corner)
        {
            for (const FaceHandle f : mesh.vf_range(VertexHandle(static_cast<int>(vertices[i]))))
            {
                check_faces.push_back(static_cast<std::uint32_t>(f.idx()));
            }
        }
    }
    std::sort(check_faces.begin(), check_faces.end());
    check_faces.erase(std::unique(check_faces.begin(), check_faces.end()), check_faces.end());
    const auto position_before = [&](VertexHandle v)
    {
        const std::int32_t i = slot[static_cast<std::size_t>(v.idx())];
        return i >= 0 ? original[static_cast<std::size_t>(i)] : mesh.point(v);
    };
    std::vector<std::int32_t> revert;
    for (;;)
    {
        revert.clear();
        for (const std::uint32_t fi : check_faces)
        {
            const FaceHandle f(static_cast<int>(fi));
            std::array<Vec3d, 3> now;
            std::array<Vec3d, 3> before;
            std::array<std::int32_t, 3> corner_slot{-1, -1, -1};
            std::size_t k = 0;
            for (const VertexHandle v : mesh.fv_range(f))
            {
                now[k] = mesh.point(v);
                before[k] = position_before(v);
                corner_slot[k] = slot[static_cast<std::size_t>(v.idx())];
                ++k;
            }
            const Vec3d n_now = OpenMesh::cross(now[1] - now[0], now[2] - now[0]);
            const Vec3d n_before = OpenMesh::cross(before[1] - before[0], before[2] - before[0]);
            // The same share of the area along the face's region plane: a face already turned
            // far from its old normal by the filter can turn over against its plane within the
            // test above.
            const std::int32_t region = structure.face_region[fi];
            const double along_plane_before =
                region >= 0 ? OpenMesh::dot(
                                  n_before,
                                  structure.regions[static_cast<std::size_t>(region)].plane.normal)
                            : 0.0;
            const bool keeps_plane =
                !(along_plane_before > 0.0) ||
                OpenMesh::dot(n_now,
                              structure.regions[static_cast<std::size_t>(region)].plane.normal) >
                    kMinAreaKept * along_plane_before;
            if (n_before.sqrnorm() == 0.0 ||
                (OpenMesh::dot(n_now, n_before) > kMinAreaKept * n_before.sqrnorm() && keeps_plane))
            {
                continue;
            }
            std::int32_t worst = -1;
            double worst_move = -1.0;
            for (std::size_t c = 0; c < 3; ++c)
            {
                const std::int32_t i = corner_slot[c];
                if (i < 0)
                {
                    continue;
                }
                const auto ui = static_cast<std::size_t>(i);
                if (move[ui] != Move::line && move[ui] != Move::corner)
                {
                    continue;
                }
                const double moved = (now[c] - before[c]).norm();
                if (moved > worst_move || (moved == worst_move && i < worst))
                {
                    worst = i;
                    worst_move = moved;
                }
            }
            if (worst >= 0)
            {
                revert.push_back(worst);
            }
        }
        if (revert.empty())
        {
            break;
        }
        std::sort(revert.begin(), revert.end());
        revert.erase(std::unique(revert.begin(), revert.end()), revert.end());
        for (const std::int32_t i : revert)
        {
            const auto ui = static_cast<std::size_t>(i);
            mesh.set_point(VertexHandle(static_cast<int>(vertices[ui])), original[ui]);
            move[ui] = Move::none;
            ++counts.reverted;
        }
    }

    for (const Move m : move)
    {
        switch (m)
        {
            case Move::line:
                ++counts.contour_vertices_projected;
                break;
            case Move::corner:
                ++counts.corner_vertices_projected;
                break;
            case Move::parallel:
                ++counts.skipped_parallel;
                break;
            case Move::far:
                ++counts.skipped_far;
                break;
            case Move::none:
                break;
        }
    }
    return counts;
}

}  // namespace citylod::detail
