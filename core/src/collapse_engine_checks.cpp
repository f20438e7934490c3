// The collapse engine's validity checks, cheapest first: topology (the link condition), the error
// bound, then the faces that survive the collapse (flips, folds and slivers).

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/collapse_engine.h"

namespace citylod::detail
{
CollapseEngine::Validity CollapseEngine::faces_after(HalfedgeHandle h, const Vec3d& p,
                                                     Blockers* blockers) const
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
                    if (blockers != nullptr)
                    {
                        blockers->far_edge = mesh_.next_halfedge_handle(g);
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
                        if (blockers != nullptr)
                        {
                            blockers->turned = g;
                        }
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

HalfedgeHandle CollapseEngine::collapse_halfedge(EdgeHandle e) const
{
    // The link condition is symmetric in the two directions, so the edge's first halfedge is
    // collapsed: its to-vertex survives at p. In a chunk a locked end survives under its own
    // handle instead, so that the join finds the caller's locks by it.
    HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    if (start_.chunk && is_locked(mesh_.from_vertex_handle(h)))
    {
        h = mesh_.opposite_halfedge_handle(h);
    }
    return h;
}

HalfedgeHandle CollapseEngine::check(EdgeHandle e, const Vec3d& p, Blockers* blockers)
{
    const HalfedgeHandle h = collapse_halfedge(e);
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
    switch (faces_after(h, p, blockers))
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

bool CollapseEngine::flip_stays_in_region(HalfedgeHandle h, const EdgeQuad& quad) const
{
    // Only inside one planar region, whose faces lie on its plane up to the filtered noise, so the
    // surface moves by no more than that.
    const EdgeHandle e = mesh_.edge_handle(h);
    if (!use_structure_ || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e))
    {
        return false;
    }
    const int region = face_region(mesh_.face_handle(h));
    if (region < 0 || face_region(mesh_.face_handle(mesh_.opposite_halfedge_handle(h))) != region)
    {
        return false;
    }
    const V3 a = load(point(quad.a));
    const V3 b = load(point(quad.b));
    const V3 c = load(point(quad.c));
    const V3 d = load(point(quad.d));
    const V3 left = cross(d - a, c - a);
    const V3 right = cross(c - b, d - b);
    if (triangle_quality(a, d, c) < kMinQuality || triangle_quality(b, c, d) < kMinQuality ||
        leans_off(region, left, sqrnorm(left)) || leans_off(region, right, sqrnorm(right)) ||
        !flip_keeps_orientation(h))
    {
        return false;
    }
    const auto corners = quad.corners();
    return std::none_of(corners.begin(), corners.end(),
                        [&](VertexHandle v) { return is_frozen(v); });
}

bool CollapseEngine::flip_blocking_edge(HalfedgeHandle h)
{
    // h = (a -> b) in face f = (a, b, c), its opposite in g = (b, a, d); the flip makes (a, d, c)
    // and (b, c, d). Only when the pair is not locally Delaunay (the angles at c and d sum to more
    // than pi), so that flips cannot undo each other.
    if (report_.blocking_flips >= mesh_.n_edges())
    {
        return false;
    }
    const EdgeQuad quad = edge_quad(mesh_, h);
    if (corner_angle(load(point(quad.c)), load(point(quad.a)), load(point(quad.b))) +
                corner_angle(load(point(quad.d)), load(point(quad.a)), load(point(quad.b))) <=
            std::numbers::pi + 1e-9 ||
        !flip_stays_in_region(h, quad))
    {
        return false;
    }
    flip_and_requeue(h, quad);
    ++report_.blocking_flips;
    return true;
}

bool CollapseEngine::quad_is_settled(HalfedgeHandle h, const EdgeQuad& quad) const
{
    // The flips that free a wall's foot are wanted late, among the big faces of a facade the
    // collapses have already flattened onto its plane. Among the small faces of a noisy patch
    // they traded one fold for another (the 30%-noise block's half-way LOD kept 3 turned faces
    // instead of 1) and moved the round tower's and dome's facets about. The area bound comes
    // first: it is the cheapest test, and it refuses nearly every quad before the late collapses.
    constexpr double kMinAreaInSquaredEdges = 4.0;
    const V3 a = load(point(quad.a));
    const V3 b = load(point(quad.b));
    const V3 c = load(point(quad.c));
    const V3 d = load(point(quad.d));
    // Twice the areas of the two faces after the flip, squared.
    const double min_twice_area = 2.0 * kMinAreaInSquaredEdges * mean_edge_m_ * mean_edge_m_;
    const double bound = min_twice_area * min_twice_area;
    if (sqrnorm(cross(d - a, c - a)) < bound || sqrnorm(cross(c - b, d - b)) < bound)
    {
        return false;
    }
    const int region = face_region(mesh_.face_handle(h));
    if (region < 0)
    {
        return false;
    }
    const Plane& plane = structure_.regions[static_cast<std::size_t>(region)].plane;
    const auto corners = quad.corners();
    return std::all_of(corners.begin(), corners.end(),
                       [&](VertexHandle v) {
                           return std::abs(plane.signed_distance(point(v))) <= region_tolerance_m_;
                       });
}

bool CollapseEngine::flip_for_collapse(EdgeHandle e, const Vec3d& p, HalfedgeHandle turned)
{
    // turned = (moved -> a) in the face (moved, a, b) the collapse would turn over. A vertex on a
    // wall's foot line, fanned to the corners of a roof step, cannot slide along the line: the
    // face over the step's edge turns whichever way it goes. Flipping one of that face's edges at
    // the moved vertex, inside the face's region, takes the step's corner out of the fan. The flip
    // is kept only when the collapse then passes, and the collapse is made at once, so flips
    // cannot undo each other.
    if (report_.blocking_flips >= mesh_.n_edges())
    {
        return false;
    }
    const HalfedgeHandle candidates[2] = {turned, mesh_.prev_halfedge_handle(turned)};
    for (const HalfedgeHandle h : candidates)
    {
        const EdgeQuad quad = edge_quad(mesh_, h);
        if (!quad_is_settled(h, quad) || !flip_stays_in_region(h, quad))
        {
            continue;
        }
        const EdgeHandle flipped = mesh_.edge_handle(h);
        mesh_.flip(flipped);
        const HalfedgeHandle collapsed = collapse_halfedge(e);
        if (link_.ok(mesh_, collapsed) && faces_after(collapsed, p) == Validity::ok)
        {
            requeue_around(quad);
            ++report_.blocking_flips;
            return true;
        }
        mesh_.flip(flipped);
    }
    return false;
}

void CollapseEngine::flip_and_requeue(HalfedgeHandle h, const EdgeQuad& quad)
{
    mesh_.flip(mesh_.edge_handle(h));
    requeue_around(quad);
}

void CollapseEngine::requeue_around(const EdgeQuad& quad)
{
    // Every edge of the two faces changed a neighbour: evaluated again, refused ones included.
    for (const VertexHandle v : quad.corners())
    {
        for_each_outgoing(mesh_, v, [&](HalfedgeHandle k) { mark_stale(mesh_.edge_handle(k)); });
    }
}

}  // namespace citylod::detail
