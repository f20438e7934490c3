// The collapse engine's last step: faces turned over against the surface they stand for are
// removed, by collapsing one of their edges into an endpoint.
//
// The main loop limits how far a face turns per collapse, but a face that was already turned over
// when the collapse started (a fold the filter left at a crease) may survive it, several collapses
// within the limit may add up to a fold, and the snap moves vertices once more. Collapsing an
// edge of such a face into one of its ends removes it and its neighbour across that edge without
// moving any other vertex; it is applied only when no other face turns over or degenerates.

#include <algorithm>
#include <array>
#include <cmath>

#include "detail/collapse_engine.h"

namespace citylod::detail
{
namespace
{

V3 face_normal(const Mesh& mesh, FaceHandle f)
{
    const HalfedgeHandle h = mesh.halfedge_handle(f);
    const V3 a = load(mesh.point(mesh.from_vertex_handle(h)));
    const V3 b = load(mesh.point(mesh.to_vertex_handle(h)));
    const V3 c = load(mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))));
    return cross(b - a, c - a);
}

}  // namespace

bool CollapseEngine::face_turned(int region, FaceHandle f, const V3& n) const
{
    if (use_structure_ && region >= 0)
    {
        return leans_off(region, n, sqrnorm(n));
    }
    return turned_over(f, n);
}

std::size_t CollapseEngine::remove_turned_faces(Mesh& mesh,
                                                OpenMesh::FPropHandleT<int> regions) const
{
    // On the engine's own mesh or on a snapshot's copy (the same handles, before garbage
    // collection): the collapse and the link condition work on whichever mesh is given.
    TopologicalCollapse collapse(mesh);
    LinkCondition link;
    link.reset(mesh.n_vertices());
    // No worse than the collapse's largest error: a floor of a mean edge length removes more folds
    // but cost the dormers 50-280% of their Hausdorff distance (docs/reliability.md).
    const double error_bound = report_.max_error_m;
    const auto turned = [&](FaceHandle f, const V3& n)
    { return face_turned(mesh.property(regions, f), f, n); };
    // Collapsing h keeps to(h) where it is; every other face around from(h) gets to(h) as its
    // corner and must stay non-degenerate, keep its side, and not become turned (one turned already
    // may stay so: its own removal comes in its turn).
    const auto collapse_ok = [&](HalfedgeHandle h)
    {
        const VertexHandle from = mesh.from_vertex_handle(h);
        const EdgeHandle e = mesh.edge_handle(h);
        if (locked_[static_cast<std::size_t>(from.idx())] != 0 ||
            (mesh.is_boundary(from) && !mesh.is_boundary(e)) || !link.ok(mesh, h))
        {
            return false;
        }
        // Within the error the collapse reached: a turned face is a small fold, and removing it
        // must not cut a corner off the building. (The kept vertex's quadric does not gain the
        // removed one's here: the repair removes few vertices, far apart.)
        const Quadric q = quadric(from) + quadric(mesh.to_vertex_handle(h));
        if (q.error_m(mesh.point(mesh.to_vertex_handle(h))) > error_bound)
        {
            return false;
        }
        const FaceHandle fl = mesh.face_handle(h);
        const FaceHandle fr = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        const V3 p = load(mesh.point(mesh.to_vertex_handle(h)));
        const V3 m = load(mesh.point(from));
        bool ok = true;
        for_each_outgoing(
            mesh, from,
            [&](HalfedgeHandle g)
            {
                const FaceHandle f = mesh.face_handle(g);
                if (!ok || !f.is_valid() || f == fl || f == fr)
                {
                    return;
                }
                const V3 a = load(mesh.point(mesh.to_vertex_handle(g)));
                const V3 b = load(mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(g))));
                const V3 after = cross(a - p, b - p);
                const V3 before = cross(a - m, b - m);
                ok = triangle_quality(p, a, b) >= kMinQuality && dot(after, before) > 0.0 &&
                     (!turned(f, after) || turned(f, before));
            });
        return ok;
    };
    std::size_t removed = 0;
    for (int pass = 0; pass < 4; ++pass)
    {
        std::size_t this_pass = 0;
        for (auto f : mesh.faces())
        {
            if (mesh.status(f).deleted() || !turned(f, face_normal(mesh, f)))
            {
                continue;
            }
            // Shortest edge first, each in both directions: the least surface goes with the face.
            const HalfedgeHandle h0 = mesh.halfedge_handle(f);
            std::array<HalfedgeHandle, 3> sides = {h0, mesh.next_halfedge_handle(h0),
                                                   mesh.prev_halfedge_handle(h0)};
            std::stable_sort(sides.begin(), sides.end(),
                             [&](HalfedgeHandle a, HalfedgeHandle b) {
                                 return mesh.calc_edge_sqr_length(a) < mesh.calc_edge_sqr_length(b);
                             });
            for (const HalfedgeHandle side : sides)
            {
                const HalfedgeHandle choice = collapse_ok(side) ? side
                                              : collapse_ok(mesh.opposite_halfedge_handle(side))
                                                  ? mesh.opposite_halfedge_handle(side)
                                                  : HalfedgeHandle();
                if (choice.is_valid())
                {
                    collapse(choice);
                    ++this_pass;
                    break;
                }
            }
        }
        removed += this_pass;
        if (this_pass == 0)
        {
            break;
        }
    }
    return removed;
}

}  // namespace citylod::detail
