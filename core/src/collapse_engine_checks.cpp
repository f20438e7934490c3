// The collapse engine's validity checks, cheapest first: topology (the link condition), the error
// bound, then the faces that survive the collapse (flips, folds and slivers).

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/collapse_engine.h"

namespace citylod::detail
{
CollapseEngine::Validity CollapseEngine::faces_after(HalfedgeHandle h, const Vec3d& p,
                                                     HalfedgeHandle* blocking) const
{
    // Every surviving face around from or to is (moved, a, b) with a, b its other corners in order;
    // it becomes (p, a, b). Qualities are compared squared, normal angles through squared dot
    // products: no square root per face.
    const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
    const VertexHandle ends[2] = {mesh_.to_vertex_handle(o), mesh_.to_vertex_handle(h)};
    const FaceHandle fl = mesh_.face_handle(h);
    const FaceHandle fr = mesh_.face_handle(o);
    const V3 target = load(p);
    const double cos_limit = cos_max_normal_change_;
    const double cos2 = cos_limit * cos_limit;
    double worst_after = 1.0;  // squared quality
    bool refused = false;
    for (const VertexHandle moved : ends)
    {
        const V3 m = load(point(moved));
        for_each_outgoing(
            mesh_, moved,
            [&](HalfedgeHandle g)
            {
                const FaceHandle f = mesh_.face_handle(g);
                if (refused || !f.is_valid() || f == fl || f == fr)
                {
                    return;
                }
                const V3 a = load(point(mesh_.to_vertex_handle(g)));
                const V3 b = load(point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g))));
                const V3 n_after = cross(a - target, b - target);
                const double area_after = sqrnorm(n_after);
                const double edges = sqrnorm(a - target) + sqrnorm(b - a) + sqrnorm(target - b);
                const double quality_after =
                    edges > 0.0 ? 12.0 * area_after / (edges * edges) : 0.0;
                // Near-degenerate results are refused whatever the neighbourhood had before, and
                // so are faces that turn by more than the limit.
                if (!(area_after > 0.0) || quality_after < kMinQuality * kMinQuality)
                {
                    refused = true;
                    if (blocking != nullptr)
                    {
                        *blocking = mesh_.next_halfedge_handle(g);
                    }
                    return;
                }
                const V3 n_before = cross(a - m, b - m);
                const double area_before = sqrnorm(n_before);
                const int region = folds_against_region_ ? face_region(f) : -1;
                if (region >= 0 && leans_off(region, n_before, area_before))
                {
                    refused = leans_off(region, n_after, area_after);
                    if (refused)
                    {
                        return;
                    }
                }
                else if (area_before > 0.0)
                {
                    const double d = dot(n_before, n_after);
                    const double bound = cos2 * area_before * area_after;
                    refused =
                        cos_limit >= 0.0 ? (d < 0.0 || d * d < bound) : (d < 0.0 && d * d > bound);
                    if (refused)
                    {
                        return;
                    }
                }
                worst_after = std::min(worst_after, quality_after);
            });
        if (refused)
        {
            return Validity::flip;
        }
    }
    // A sliver is refused unless the neighbourhood already had one as bad (the two vanishing faces
    // count for the neighbourhood).
    const double min_quality = params_.min_triangle_quality;
    if (!(min_quality > 0.0) || worst_after >= min_quality * min_quality)
    {
        return Validity::ok;
    }
    double worst_before = 1.0;
    for (const VertexHandle moved : ends)
    {
        const V3 m = load(point(moved));
        for_each_outgoing(
            mesh_, moved,
            [&](HalfedgeHandle g)
            {
                if (!mesh_.face_handle(g).is_valid())
                {
                    return;
                }
                const V3 a = load(point(mesh_.to_vertex_handle(g)));
                const V3 b = load(point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g))));
                worst_before = std::min(worst_before, squared_quality(m, a, b));
            });
    }
    return worst_after < worst_before ? Validity::sliver : Validity::ok;
}

HalfedgeHandle CollapseEngine::check(EdgeHandle e, const Vec3d& p, HalfedgeHandle* blocking)
{
    // The link condition is symmetric in the two directions, so the edge's first halfedge is
    // collapsed: its to-vertex survives at p. In a chunk a locked end survives under its own
    // handle instead, so that the join finds the caller's locks by it.
    HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    if (start_.chunk && is_locked(mesh_.from_vertex_handle(h)))
    {
        h = mesh_.opposite_halfedge_handle(h);
    }
    if (!link_.ok(mesh_, h))
    {
        ++report_.rejected.topology;
        return HalfedgeHandle();
    }
    if (max_error_m_ > 0.0)
    {
        const Quadric q = quadric(mesh_.from_vertex_handle(h)) + quadric(mesh_.to_vertex_handle(h));
        if (q.error_m(p) > max_error_m_)
        {
            ++report_.rejected.error;
            return HalfedgeHandle();
        }
    }
    switch (faces_after(h, p, blocking))
    {
        case Validity::ok:
            break;
        case Validity::flip:
            ++report_.rejected.flip;
            return HalfedgeHandle();
        case Validity::sliver:
            ++report_.rejected.quality;
            return HalfedgeHandle();
    }
    return h;
}

bool CollapseEngine::flip_blocking_edge(HalfedgeHandle h)
{
    // h = (a -> b) in face f = (a, b, c), its opposite in g = (b, a, d); the flip makes (a, d, c)
    // and (b, c, d). Only inside one planar region, whose faces lie on its plane up to the
    // filtered noise, so the surface moves by no more than that, and only when the pair is not
    // locally Delaunay (the angles at c and d sum to more than pi), so that flips cannot undo
    // each other.
    const EdgeHandle e = mesh_.edge_handle(h);
    if (!use_structure_ || report_.blocking_flips >= mesh_.n_edges() || mesh_.is_boundary(e) ||
        !mesh_.is_flip_ok(e))
    {
        return false;
    }
    const FaceHandle f = mesh_.face_handle(h);
    const FaceHandle g = mesh_.face_handle(mesh_.opposite_halfedge_handle(h));
    const int region = face_region(f);
    if (region < 0 || face_region(g) != region)
    {
        return false;
    }
    const EdgeQuad quad = edge_quad(mesh_, h);
    const V3 a = load(point(quad.a));
    const V3 b = load(point(quad.b));
    const V3 c = load(point(quad.c));
    const V3 d = load(point(quad.d));
    if (corner_angle(c, a, b) + corner_angle(d, a, b) <= std::numbers::pi + 1e-9)
    {
        return false;
    }
    const V3 left = cross(d - a, c - a);
    const V3 right = cross(c - b, d - b);
    if (triangle_quality(a, d, c) < kMinQuality || triangle_quality(b, c, d) < kMinQuality ||
        leans_off(region, left, sqrnorm(left)) || leans_off(region, right, sqrnorm(right)) ||
        !flip_keeps_orientation(h))
    {
        return false;
    }
    const auto corners = quad.corners();
    if (std::any_of(corners.begin(), corners.end(), [&](VertexHandle v) { return is_frozen(v); }))
    {
        return false;
    }
    flip_and_requeue(h, quad);
    ++report_.blocking_flips;
    return true;
}

void CollapseEngine::flip_and_requeue(HalfedgeHandle h, const EdgeQuad& quad)
{
    mesh_.flip(mesh_.edge_handle(h));
    // Every edge of the two faces changed a neighbour: evaluated again, refused ones included.
    for (const VertexHandle v : quad.corners())
    {
        for_each_outgoing(mesh_, v, [&](HalfedgeHandle k) { mark_stale(mesh_.edge_handle(k)); });
    }
}

}  // namespace citylod::detail
