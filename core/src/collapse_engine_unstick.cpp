// What the collapse does when its rounds run dry before the target: the mesh, not the metric,
// stands in the way (docs/collapse.md, "When the loop gets stuck").

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/collapse_engine.h"

namespace citylod::detail
{
namespace
{

// A corner this wide lies almost on the opposite edge: the face is a cap, and flipping that edge
// splits the neighbouring face at the corner instead, moving the surface by the cap's height.
constexpr double kCapAngleRad = 150.0 * std::numbers::pi / 180.0;
// ... by at most this many mean input edges, the scale of the noise the filter leaves. Unbounded,
// a 150-degree cap over a 10 m edge moved the surface by 1.3 m: building.off at 1% of its
// vertices lost 36% of its accuracy against the input for 3 vertices fewer.
constexpr double kCapMaxHeightRatio = 0.5;

}  // namespace

std::size_t CollapseEngine::flip_caps()
{
    std::size_t flips = 0;
    for (auto f : mesh_.faces())
    {
        // The halfedge opposite the widest corner.
        HalfedgeHandle h = mesh_.halfedge_handle(f);
        HalfedgeHandle opposite_widest;
        double widest = 0.0;
        for (int k = 0; k < 3; ++k, h = mesh_.next_halfedge_handle(h))
        {
            const double angle = corner_angle(
                load(point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)))),
                load(point(mesh_.from_vertex_handle(h))), load(point(mesh_.to_vertex_handle(h))));
            if (angle > widest)
            {
                widest = angle;
                opposite_widest = h;
            }
        }
        const EdgeHandle e = mesh_.edge_handle(opposite_widest);
        if (widest < kCapAngleRad || mesh_.is_boundary(e) || !mesh_.is_flip_ok(e) ||
            !flip_keeps_orientation(opposite_widest))
        {
            continue;
        }
        // The cap is (a, b, c), its neighbour g = (b, a, d). Only when both new faces come out
        // better than the worse of the pair, so that no flip undoes another.
        const FaceHandle g = mesh_.face_handle(mesh_.opposite_halfedge_handle(opposite_widest));
        const EdgeQuad quad = edge_quad(mesh_, opposite_widest);
        const V3 a = load(point(quad.a));
        const V3 b = load(point(quad.b));
        const V3 c = load(point(quad.c));
        const V3 d = load(point(quad.d));
        const double height = std::sqrt(sqrnorm(cross(a - c, b - c)) / sqrnorm(b - a));
        if (height > kCapMaxHeightRatio * mean_edge_m_ ||
            std::min(triangle_quality(c, a, d), triangle_quality(d, b, c)) <=
                std::min(triangle_quality(a, b, c), triangle_quality(b, a, d)))
        {
            continue;
        }
        // Both new faces lie in g's plane up to the cap's height: they take its region and its
        // normal before the collapse.
        const auto fi = static_cast<std::size_t>(f.idx());
        const auto gi = static_cast<std::size_t>(g.idx());
        reference_normal_[fi] = reference_normal_[gi];
        face_region_[fi] = face_region_[gi];
        mesh_.property(region_of_, f) = mesh_.property(region_of_, g);
        flip_and_requeue(opposite_widest, quad);
        ++flips;
        // A corner may now touch g's region where it touched only the cap's, or the other way.
        for (const VertexHandle v : quad.corners())
        {
            vertex_region_[static_cast<std::size_t>(v.idx())] = region_summary(v);
        }
    }
    return flips;
}

void CollapseEngine::mark_all_stale()
{
    deferred_.clear();
    for (auto e : mesh_.edges())
    {
        if (!mesh_.status(e).deleted())
        {
            mark_stale(e);
        }
    }
}

}  // namespace citylod::detail
