// The collapse engine's clean-up around the main loop: degenerate input faces repaired first, LOD
// snapshots, and the final snap of vertices onto their planes, contour lines and corners.

#include <algorithm>
#include <limits>

#include "detail/collapse_engine.h"
#include "detail/plane_geometry.h"

namespace citylod::detail
{
namespace
{

double triangle_quality(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    return detail::triangle_quality(load(a), load(b), load(c));
}

}  // namespace

LodSnapshot CollapseEngine::snapshot(std::size_t target, bool was_reached)
{
    LodSnapshot lod;
    lod.target_vertices = target;
    lod.reached = was_reached;
    lod.mesh = mesh_;
    lod.max_error_m = report_.max_error_m;
    // The copy carries the region property under the same handle.
    OpenMesh::FPropHandleT<int> regions = region_of_;
    if (use_structure_ && params_.snap_to_planes)
    {
        (void)snap_to_structure(lod.mesh, regions);
    }
    if (params_.remove_turned_faces)
    {
        (void)remove_turned_faces(lod.mesh, regions);
    }
    lod.mesh.garbage_collection();
    lod.mesh.update_face_normals();
    lod.face_region.reserve(lod.mesh.n_faces());
    for (auto f : lod.mesh.faces())
    {
        lod.face_region.push_back(lod.mesh.property(regions, f));
    }
    lod.mesh.remove_property(regions);
    return lod;
}

std::size_t CollapseEngine::snap_to_structure(Mesh& mesh, OpenMesh::FPropHandleT<int> regions) const
{
    // Jacobi: targets from the current positions, then each move applied only if no face around the
    // vertex flips or degenerates with it, in vertex order (deterministic).
    std::vector<Vec3d> target(mesh.n_vertices());
    std::vector<std::uint8_t> has_target(mesh.n_vertices(), 0);
    std::vector<int> touching;
    for (auto v : mesh.vertices())
    {
        if (locked_[static_cast<std::size_t>(v.idx())] != 0 || mesh.is_boundary(v))
        {
            continue;
        }
        touching.clear();
        bool ungrouped = false;
        for (auto f : mesh.vf_range(v))
        {
            const int r = mesh.property(regions, f);
            ungrouped = ungrouped || r < 0;
            if (r >= 0 && std::find(touching.begin(), touching.end(), r) == touching.end())
            {
                touching.push_back(r);
            }
        }
        if (ungrouped || touching.empty())
        {
            continue;
        }
        const Vec3d p = mesh.point(v);
        Vec3d q = p;
        if (touching.size() == 1)
        {
            const Plane& plane = structure_.regions[static_cast<std::size_t>(touching[0])].plane;
            q = p - plane.normal * plane.signed_distance(p);
        }
        else if (touching.size() == 2)
        {
            const auto line = intersect(
                structure_.regions[static_cast<std::size_t>(touching[0])].plane,
                structure_.regions[static_cast<std::size_t>(touching[1])].plane, kMinSinAngle);
            if (!line)
            {
                continue;
            }
            q = line->project(p);
        }
        else
        {
            std::vector<Plane> planes;
            for (int r : touching)
            {
                planes.push_back(structure_.regions[static_cast<std::size_t>(r)].plane);
            }
            const auto corner = corner_point(planes, kMinSinAngle);
            if (!corner)
            {
                continue;
            }
            q = *corner;
        }
        if ((q - p).norm() <= mean_edge_m_)
        {
            target[static_cast<std::size_t>(v.idx())] = q;
            has_target[static_cast<std::size_t>(v.idx())] = 1;
        }
    }
    std::size_t snapped = 0;
    for (auto v : mesh.vertices())
    {
        if (has_target[static_cast<std::size_t>(v.idx())] == 0)
        {
            continue;
        }
        const Vec3d old_point = mesh.point(v);
        const Vec3d new_point = target[static_cast<std::size_t>(v.idx())];
        bool ok = true;
        for (auto f : mesh.vf_range(v))
        {
            Vec3d before[3];
            Vec3d after[3];
            int k = 0;
            for (auto u : mesh.fv_range(f))
            {
                before[k] = mesh.point(u);
                after[k] = u == v ? new_point : before[k];
                ++k;
            }
            const Vec3d nb = OpenMesh::cross(before[1] - before[0], before[2] - before[0]);
            const Vec3d na = OpenMesh::cross(after[1] - after[0], after[2] - after[0]);
            if (triangle_quality(after[0], after[1], after[2]) < kMinQuality ||
                OpenMesh::dot(na, nb) <= 0.0 || turned_over(f, load(na)))
            {
                ok = false;
                break;
            }
        }
        if (ok)
        {
            mesh.set_point(v, new_point);
            snapped += old_point != new_point ? 1U : 0U;
        }
    }
    return snapped;
}

bool CollapseEngine::keeps_orientation(HalfedgeHandle h, const Vec3d& p) const
{
    // The repair's own, weaker test: no surviving face flips or becomes degenerate; faces that were
    // already degenerate (a fan of them along a crease) may stay so until their turn comes.
    const VertexHandle from = mesh_.from_vertex_handle(h);
    const FaceHandle fl = mesh_.face_handle(h);
    const FaceHandle fr = mesh_.face_handle(mesh_.opposite_halfedge_handle(h));
    const Vec3d m = mesh_.point(from);
    for (auto g : mesh_.voh_range(from))
    {
        const FaceHandle f = mesh_.face_handle(g);
        if (!f.is_valid() || f == fl || f == fr)
        {
            continue;
        }
        const Vec3d& a = mesh_.point(mesh_.to_vertex_handle(g));
        const Vec3d& b = mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g)));
        const bool was_degenerate = triangle_quality(m, a, b) < kMinQuality;
        if (was_degenerate)
        {
            continue;
        }
        const Vec3d after = OpenMesh::cross(a - p, b - p);
        if (triangle_quality(p, a, b) < kMinQuality ||
            OpenMesh::dot(OpenMesh::cross(a - m, b - m), after) <= 0.0 ||
            turned_over(f, load(after)))
        {
            return false;
        }
    }
    return true;
}

bool CollapseEngine::flip_keeps_orientation(HalfedgeHandle h) const
{
    // A cap's third corner can lie beyond the end of its long edge, and the flip then folds one of
    // the new faces under the other; both must face the way the pair of faces did.
    const EdgeQuad quad = edge_quad(mesh_, h);
    const Vec3d& a = point(quad.a);
    const Vec3d& b = point(quad.b);
    const Vec3d& c = point(quad.c);
    const Vec3d& d = point(quad.d);
    const Vec3d before = OpenMesh::cross(b - a, c - a) + OpenMesh::cross(a - b, d - b);
    const Vec3d left = OpenMesh::cross(a - c, d - c);
    const Vec3d right = OpenMesh::cross(b - d, c - d);
    return OpenMesh::dot(left, before) > 0.0 && OpenMesh::dot(right, before) > 0.0;
}

std::size_t CollapseEngine::repair_degenerate_faces()
{
    // Needles (one edge much shorter than the others) lose their short edge; caps (three nearly
    // collinear corners) get their long edge flipped. Both keep the surface where it is. Runs
    // before the quadrics are built, so they see the repaired mesh.
    std::size_t repaired = 0;
    for (int pass = 0; pass < 3; ++pass)
    {
        std::size_t this_pass = 0;
        for (auto f : mesh_.faces())
        {
            if (mesh_.status(f).deleted())
            {
                continue;
            }
            // Almost every face is fine: test its quality first, find its edges only when not.
            const HalfedgeHandle h0 = mesh_.halfedge_handle(f);
            const HalfedgeHandle sides[3] = {
                h0, mesh_.next_halfedge_handle(h0),
                mesh_.next_halfedge_handle(mesh_.next_halfedge_handle(h0))};
            if (detail::triangle_quality(load(point(mesh_.to_vertex_handle(sides[0]))),
                                         load(point(mesh_.to_vertex_handle(sides[1]))),
                                         load(point(mesh_.to_vertex_handle(sides[2])))) >=
                kMinQuality)
            {
                continue;
            }
            HalfedgeHandle shortest;
            HalfedgeHandle longest;
            double short_length = std::numeric_limits<double>::max();
            double long_length = 0.0;
            for (const HalfedgeHandle h : sides)
            {
                const double length = mesh_.calc_edge_length(h);
                if (length < short_length)
                {
                    short_length = length;
                    shortest = h;
                }
                if (length > long_length)
                {
                    long_length = length;
                    longest = h;
                }
            }
            if (short_length < 0.1 * long_length)
            {
                const VertexHandle a = mesh_.from_vertex_handle(shortest);
                const VertexHandle b = mesh_.to_vertex_handle(shortest);
                if (is_locked(a) && is_locked(b))
                {
                    continue;
                }
                const Vec3d p = is_locked(a) ? mesh_.point(a) : mesh_.point(b);
                HalfedgeHandle h =
                    is_locked(a) ? mesh_.opposite_halfedge_handle(shortest) : shortest;
                if (link_.ok(mesh_, h) && keeps_orientation(h, p))
                {
                    const VertexHandle kept = mesh_.to_vertex_handle(h);
                    const bool boundary_edge = mesh_.is_boundary(mesh_.edge_handle(h));
                    collapse_(h);
                    mesh_.set_point(kept, p);
                    --vertices_;
                    faces_ -= boundary_edge ? 1 : 2;
                    ++this_pass;
                }
            }
            else
            {
                const EdgeHandle e = mesh_.edge_handle(longest);
                if (mesh_.is_flip_ok(e) && flip_keeps_orientation(longest))
                {
                    // The two new faces share the history of the two old ones.
                    const FaceHandle f0 = mesh_.face_handle(longest);
                    const FaceHandle f1 =
                        mesh_.face_handle(mesh_.opposite_halfedge_handle(longest));
                    Vec3d& r0 = reference_normal_[static_cast<std::size_t>(f0.idx())];
                    Vec3d& r1 = reference_normal_[static_cast<std::size_t>(f1.idx())];
                    Vec3d shared = r0 + r1;
                    const double length = shared.norm();
                    shared = length > 0.0 ? shared / length : Vec3d(0.0, 0.0, 0.0);
                    r0 = shared;
                    r1 = shared;
                    mesh_.flip(e);
                    ++this_pass;
                }
            }
        }
        repaired += this_pass;
        if (this_pass == 0)
        {
            break;
        }
    }
    return repaired;
}

}  // namespace citylod::detail
