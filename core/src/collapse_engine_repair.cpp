// The collapse engine's last step: faces turned over against the surface they stand for are
// removed, by collapsing one of their edges into an endpoint, or by flipping one of their edges.
//
// The main loop limits how far a face turns per collapse, but a face that was already turned over
// when the collapse started (a fold the filter left at a crease) may survive it, several collapses
// within the limit may add up to a fold, and the snap moves vertices once more. Collapsing an
// edge of such a face into one of its ends removes it and its neighbour across that edge without
// moving any other vertex; it is applied only when no other face turns over or degenerates.
//
// A turned face whose every such collapse would exceed the collapse's largest quadric error (a
// crease vertex removed, or an LOD taken before costly collapses began) gets a second chance: the
// collapse or edge flip that moves the surface around it least, within half a mean edge; then a
// last one: a collapse of any length that leaves the faces it changes on one nearby region's plane
// (docs/reliability.md, geometry robustness).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "detail/closest_point.h"
#include "detail/collapse_engine.h"

namespace citylod::detail
{
namespace
{

// How far a turned face's second-chance repair may move the surface, in mean edges. Chosen by us
// on the robustness test's 63 cases (docs/reliability.md): with the second chance open to every
// turned face, 0.35 left 10 faces turned over against the truth in the outputs, 0.45 left 5, half
// an edge 3 (against 20 with 0.35 for the faces turned past 90 degrees only) and 0.6 no fewer.
// Half an edge keeps the final outputs' mean errors within 0.1% and costs the half-way LODs up to
// 4% of theirs.
constexpr double kFoldMoveRatio = 0.5;

V3 face_normal(const Mesh& mesh, FaceHandle f)
{
    const HalfedgeHandle h = mesh.halfedge_handle(f);
    const V3 a = load(mesh.point(mesh.from_vertex_handle(h)));
    const V3 b = load(mesh.point(mesh.to_vertex_handle(h)));
    const V3 c = load(mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))));
    return cross(b - a, c - a);
}

struct RepairTriangle
{
    Vec3d a;
    Vec3d b;
    Vec3d c;
};

// One way of the local surface change: the largest distance of the corners, edge midpoints and
// centroids of \p from to the nearest triangle of \p to.
double fold_sampled_distance(const std::vector<RepairTriangle>& from,
                             const std::vector<RepairTriangle>& to)
{
    double largest = 0.0;
    for (const RepairTriangle& t : from)
    {
        const Vec3d samples[7] = {t.a,
                                  t.b,
                                  t.c,
                                  (t.a + t.b) * 0.5,
                                  (t.b + t.c) * 0.5,
                                  (t.c + t.a) * 0.5,
                                  (t.a + t.b + t.c) / 3.0};
        for (const Vec3d& s : samples)
        {
            double nearest = std::numeric_limits<double>::max();
            for (const RepairTriangle& u : to)
            {
                nearest = std::min(
                    nearest, (s - closest_point_on_triangle(s, u.a, u.b, u.c).point).sqrnorm());
            }
            largest = std::max(largest, nearest);
        }
    }
    return std::sqrt(largest);
}

// How far the surface moves when triangles \p before become \p after: both ways, so that a new
// face swinging out counts as much as a removed spike.
double fold_surface_move(const std::vector<RepairTriangle>& before,
                         const std::vector<RepairTriangle>& after)
{
    if (before.empty() || after.empty())
    {
        return std::numeric_limits<double>::max();
    }
    return std::max(fold_sampled_distance(before, after), fold_sampled_distance(after, before));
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
    std::vector<RepairTriangle> old_fan;
    std::vector<RepairTriangle> new_fan;
    std::vector<FaceHandle> new_fan_faces;
    // Collapsing h keeps to(h) where it is; every other face around from(h) gets to(h) as its
    // corner and must stay non-degenerate, keep its side, and not become turned (one turned already
    // may stay so: its own removal comes in its turn). With \p moved, the quadric bound gives way
    // to the surface move, returned there: the caller bounds it. With \p onto_region, the faces
    // are to join that region instead and must not lean off its plane, turned before or not; the
    // quadric bound gives way to the caller's plane test on new_fan. Either way new_fan and
    // new_fan_faces hold the changed faces.
    const auto collapse_ok = [&](HalfedgeHandle h, double* moved, int onto_region)
    {
        const bool bounded_by_quadric = moved == nullptr && onto_region < 0;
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
        if (bounded_by_quadric && q.error_m(mesh.point(mesh.to_vertex_handle(h))) > error_bound)
        {
            return false;
        }
        const FaceHandle fl = mesh.face_handle(h);
        const FaceHandle fr = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        const V3 p = load(mesh.point(mesh.to_vertex_handle(h)));
        const V3 m = load(mesh.point(from));
        bool ok = true;
        old_fan.clear();
        new_fan.clear();
        new_fan_faces.clear();
        for_each_outgoing(
            mesh, from,
            [&](HalfedgeHandle g)
            {
                const FaceHandle f = mesh.face_handle(g);
                if (!ok || !f.is_valid())
                {
                    return;
                }
                const V3 a = load(mesh.point(mesh.to_vertex_handle(g)));
                const V3 b = load(mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(g))));
                if (moved != nullptr)
                {
                    old_fan.push_back({to_vec(m), to_vec(a), to_vec(b)});
                }
                if (f == fl || f == fr)
                {
                    return;
                }
                const V3 after = cross(a - p, b - p);
                const V3 before = cross(a - m, b - m);
                ok = triangle_quality(p, a, b) >= kMinQuality && dot(after, before) > 0.0 &&
                     (onto_region >= 0 ? !face_turned(onto_region, f, after)
                                       : !turned(f, after) || turned(f, before));
                if (!bounded_by_quadric)
                {
                    new_fan.push_back({to_vec(p), to_vec(a), to_vec(b)});
                    new_fan_faces.push_back(f);
                }
            });
        if (ok && moved != nullptr)
        {
            *moved = fold_surface_move(old_fan, new_fan);
        }
        return ok;
    };
    // Flipping the edge of h = (a -> b) in face f = (a, b, c), its opposite in g = (b, a, d),
    // makes (a, d, c) and (b, c, d). Both must be non-degenerate and not turned, a grouped one with
    // the region of f or of g, whichever it fits (a fold across a crease), an ungrouped one against
    // the reference normals of both. No vertex moves, so locks and borders are kept.
    struct FlipPlan
    {
        int region_adc = -1;
        int region_bcd = -1;
        double move = 0.0;
    };
    const auto flip_ok = [&](HalfedgeHandle h, FlipPlan& plan)
    {
        const EdgeHandle e = mesh.edge_handle(h);
        if (mesh.is_boundary(e) || !mesh.is_flip_ok(e))
        {
            return false;
        }
        const FaceHandle f = mesh.face_handle(h);
        const FaceHandle g = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        const EdgeQuad quad = edge_quad(mesh, h);
        const Vec3d& a = mesh.point(quad.a);
        const Vec3d& b = mesh.point(quad.b);
        const Vec3d& c = mesh.point(quad.c);
        const Vec3d& d = mesh.point(quad.d);
        if (triangle_quality(load(a), load(d), load(c)) < kMinQuality ||
            triangle_quality(load(b), load(c), load(d)) < kMinQuality)
        {
            return false;
        }
        const int rf = mesh.property(regions, f);
        const int rg = mesh.property(regions, g);
        const auto fits = [&](const V3& n, int& chosen)
        {
            for (const int r : {rf, rg})
            {
                if (use_structure_ && r >= 0 && !leans_off(r, n, sqrnorm(n)))
                {
                    chosen = r;
                    return true;
                }
            }
            chosen = -1;
            return (rf < 0 || rg < 0 || !use_structure_) && !turned_over(f, n) &&
                   !turned_over(g, n);
        };
        if (!fits(cross(load(d) - load(a), load(c) - load(a)), plan.region_adc) ||
            !fits(cross(load(c) - load(b), load(d) - load(b)), plan.region_bcd))
        {
            return false;
        }
        plan.move = fold_surface_move({{a, b, c}, {b, a, d}}, {{a, d, c}, {b, c, d}});
        return true;
    };
    // Shortest edge first, each in both directions: the least surface goes with the face.
    const auto remove_within_error = [&](FaceHandle f)
    {
        const HalfedgeHandle h0 = mesh.halfedge_handle(f);
        std::array<HalfedgeHandle, 3> sides = {h0, mesh.next_halfedge_handle(h0),
                                               mesh.prev_halfedge_handle(h0)};
        std::stable_sort(sides.begin(), sides.end(),
                         [&](HalfedgeHandle a, HalfedgeHandle b)
                         { return mesh.calc_edge_sqr_length(a) < mesh.calc_edge_sqr_length(b); });
        for (const HalfedgeHandle side : sides)
        {
            const HalfedgeHandle choice =
                collapse_ok(side, nullptr, -1) ? side
                : collapse_ok(mesh.opposite_halfedge_handle(side), nullptr, -1)
                    ? mesh.opposite_halfedge_handle(side)
                    : HalfedgeHandle();
            if (choice.is_valid())
            {
                collapse(choice);
                return true;
            }
        }
        return false;
    };
    // The second chance, for every face still turned (leaning past the limit off its region's
    // plane, or, ungrouped, turned by more than 90 degrees since the collapse started): the
    // collapse or flip that moves the surface least, if within move_bound. A face leaning 75-90
    // degrees off its plane is a fold too: on the tower's facets, whose planes stand up to 20
    // degrees off the round wall, such a face stands across the wall.
    const double move_bound = kFoldMoveRatio * mean_edge_m_;
    // The last chance: a collapse that moves the surface further, but leaves every face it changes
    // within the region tolerance of the plane of one of the regions around the fold, and regroups
    // them there. A vertex left off a crease (a box's vertical corner) makes such folds at
    // low budgets; its neighbours still lie on the planes, and its removal puts the surface back
    // onto one, however far that is.
    std::vector<int> nearby_regions;
    std::vector<FaceHandle> regrouped;
    const auto plane_distance = [&](int r)
    {
        const Plane& plane = structure_.regions[static_cast<std::size_t>(r)].plane;
        double farthest = 0.0;
        for (const RepairTriangle& t : new_fan)
        {
            for (const Vec3d* q : {&t.a, &t.b, &t.c})
            {
                farthest = std::max(farthest, std::abs(plane.signed_distance(*q)));
            }
        }
        return farthest;
    };
    const auto regroup_fold = [&](FaceHandle f)
    {
        if (!use_structure_)
        {
            return false;
        }
        nearby_regions.clear();
        for (auto v : mesh.fv_range(f))
        {
            for (auto g : mesh.vf_range(v))
            {
                const int r = mesh.property(regions, g);
                if (r >= 0)
                {
                    nearby_regions.push_back(r);
                }
            }
        }
        std::sort(nearby_regions.begin(), nearby_regions.end());
        nearby_regions.erase(std::unique(nearby_regions.begin(), nearby_regions.end()),
                             nearby_regions.end());
        HalfedgeHandle best;
        int best_region = -1;
        double best_distance = region_tolerance_m_;
        const HalfedgeHandle h0 = mesh.halfedge_handle(f);
        for (const HalfedgeHandle side :
             {h0, mesh.next_halfedge_handle(h0), mesh.prev_halfedge_handle(h0)})
        {
            for (const HalfedgeHandle h : {side, mesh.opposite_halfedge_handle(side)})
            {
                for (const int r : nearby_regions)
                {
                    if (!collapse_ok(h, nullptr, r) || new_fan.empty())
                    {
                        continue;
                    }
                    const double distance = plane_distance(r);
                    if (distance <= best_distance)
                    {
                        best_distance = distance;
                        best = h;
                        best_region = r;
                        regrouped = new_fan_faces;
                    }
                }
            }
        }
        if (!best.is_valid())
        {
            return false;
        }
        collapse(best);
        for (const FaceHandle g : regrouped)
        {
            mesh.property(regions, g) = best_region;
        }
        return true;
    };
    const auto remove_fold = [&](FaceHandle f)
    {
        const HalfedgeHandle h0 = mesh.halfedge_handle(f);
        HalfedgeHandle best_collapse;
        HalfedgeHandle best_flip;
        FlipPlan best_plan;
        double best_move = move_bound;
        for (const HalfedgeHandle side :
             {h0, mesh.next_halfedge_handle(h0), mesh.prev_halfedge_handle(h0)})
        {
            for (const HalfedgeHandle h : {side, mesh.opposite_halfedge_handle(side)})
            {
                double moved = 0.0;
                if (collapse_ok(h, &moved, -1) && moved <= best_move)
                {
                    best_move = moved;
                    best_collapse = h;
                    best_flip = HalfedgeHandle();
                }
            }
            FlipPlan plan;
            if (flip_ok(side, plan) && plan.move < best_move)
            {
                best_move = plan.move;
                best_flip = side;
                best_plan = plan;
                best_collapse = HalfedgeHandle();
            }
        }
        if (best_collapse.is_valid())
        {
            collapse(best_collapse);
            return true;
        }
        if (!best_flip.is_valid())
        {
            return regroup_fold(f);
        }
        const VertexHandle a = mesh.from_vertex_handle(best_flip);
        const FaceHandle g = mesh.face_handle(mesh.opposite_halfedge_handle(best_flip));
        mesh.flip(mesh.edge_handle(best_flip));
        // Each new face takes the region planned for its triangle, whichever handle it got.
        bool f_has_a = false;
        for_each_outgoing(mesh, a,
                          [&](HalfedgeHandle k) { f_has_a = f_has_a || mesh.face_handle(k) == f; });
        mesh.property(regions, f_has_a ? f : g) = best_plan.region_adc;
        mesh.property(regions, f_has_a ? g : f) = best_plan.region_bcd;
        return true;
    };
    std::size_t removed = 0;
    for (const bool second_chance : {false, true})
    {
        for (int pass = 0; pass < 4; ++pass)
        {
            std::size_t this_pass = 0;
            for (auto f : mesh.faces())
            {
                if (mesh.status(f).deleted() || !turned(f, face_normal(mesh, f)))
                {
                    continue;
                }
                this_pass += (second_chance ? remove_fold(f) : remove_within_error(f)) ? 1U : 0U;
            }
            removed += this_pass;
            if (this_pass == 0)
            {
                break;
            }
        }
    }
    return removed;
}

}  // namespace citylod::detail
