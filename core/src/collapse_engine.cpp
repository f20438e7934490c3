// The collapse engine's main loop: set-up, the heap, applying collapses, rounds and targets.

#include "detail/collapse_engine.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace citylod::detail
{
namespace
{

// Each pass that collapses something changed the mesh; in the stuck states seen (the tower's
// contour lines, corner clusters) two or three passes do.
constexpr int kMaxUnstickPasses = 20;

}  // namespace

CollapseEngine::CollapseEngine(Mesh& mesh, const Structure& structure, const CollapseParams& params,
                               std::span<const std::uint8_t> locked_vertices,
                               const Progress* progress, EngineStart start)
    : mesh_(mesh),
      structure_(structure),
      params_(params),
      use_structure_(params.metric == QuadricMetric::hierarchical),
      progress_(progress),
      start_(std::move(start)),
      collapse_(mesh)
{
    points_ = mesh_.property(mesh_.points_pph()).data_vector().data();
    link_.reset(mesh_.n_vertices());
    locked_.assign(mesh_.n_vertices(), 0);
    for (std::size_t v = 0; v < locked_vertices.size(); ++v)
    {
        locked_[v] = locked_vertices[v] != 0 ? 1 : 0;
    }
    if (params_.lock_boundary)
    {
        for (auto v : mesh_.vertices())
        {
            if (mesh_.is_boundary(v))
            {
                locked_[static_cast<std::size_t>(v.idx())] = 1;
            }
        }
    }
    report_.locked_vertices =
        static_cast<std::size_t>(std::count(locked_.begin(), locked_.end(), 1));

    mesh_.add_property(region_of_, "citylod:collapse_region");
    face_region_.assign(structure_.face_region.begin(), structure_.face_region.end());
    auto& region_of = mesh_.property(region_of_).data_vector();
    std::copy(face_region_.begin(), face_region_.end(), region_of.begin());
    region_normal_.reserve(structure_.regions.size());
    for (const Region& region : structure_.regions)
    {
        region_normal_.push_back(load(region.plane.normal));
    }
    mean_edge_m_ = start_.mean_edge_m > 0.0 ? start_.mean_edge_m : mean_edge_length(mesh_);
    region_tolerance_m_ = params_.region_tolerance_ratio * mean_edge_m_;
    cos_max_normal_change_ = std::cos(params_.max_normal_change_deg * std::numbers::pi / 180.0);
    cos_max_region_lean_ = std::cos(params_.max_region_lean_deg * std::numbers::pi / 180.0);
    // Live elements only: a collapse in chunks that falls back to the whole mesh hands it over
    // with the elements its degenerate-face repair deleted.
    vertices_ =
        static_cast<std::size_t>(std::distance(mesh_.vertices().begin(), mesh_.vertices().end()));
    faces_ = static_cast<std::size_t>(std::distance(mesh_.faces().begin(), mesh_.faces().end()));
    report_.vertices_in = vertices_;
    report_.faces_in = faces_;

    // Targets: explicit ones, or the paper's 2 x planes with a floor.
    target_vertices_ = params_.target_vertices;
    target_faces_ = params_.target_faces;
    if (params_.target_ratio > 0.0)
    {
        const auto by_ratio = static_cast<std::size_t>(
            std::ceil(params_.target_ratio * static_cast<double>(vertices_)));
        target_vertices_ = std::max(target_vertices_, by_ratio);
    }
    if (target_vertices_ == 0 && target_faces_ == 0 && params_.max_error_m <= 0.0)
    {
        target_vertices_ = std::max(2 * structure_.regions.size(), params_.min_auto_vertices);
    }
    report_.target_vertices = target_vertices_;
}

void CollapseEngine::mark_stale(EdgeHandle e)
{
    const auto ei = static_cast<std::uint32_t>(e.idx());
    edge_state_[ei].stale = 1;
    edge_state_[ei].refused = 0;
    heap_.set(ei, key_bound(e));
}

bool CollapseEngine::refresh(EdgeHandle e)
{
    const auto ei = static_cast<std::uint32_t>(e.idx());
    edge_state_[ei].stale = 0;
    const Candidate candidate = evaluate(e);
    ++report_.evaluations;
    if (!candidate.valid)
    {
        const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
        if (is_locked(mesh_.from_vertex_handle(h)) && is_locked(mesh_.to_vertex_handle(h)))
        {
            ++report_.rejected.locked;
        }
        else
        {
            ++report_.rejected.region;
        }
        cost_[ei] = std::numeric_limits<double>::infinity();
        defer(e);
        return false;
    }
    edge_state_[ei].placement = candidate.position;
    cost_[ei] = candidate.cost;
    if (heap_.empty() || heap_.precedes_top(candidate.cost, ei))
    {
        return true;
    }
    heap_.set(ei, candidate.cost);
    return false;
}

void CollapseEngine::defer(EdgeHandle e)
{
    const auto ei = static_cast<std::size_t>(e.idx());
    if (edge_state_[ei].refused == 0)
    {
        edge_state_[ei].refused = 1;
        deferred_.push_back(e.idx());
        const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
        refused_near_[static_cast<std::size_t>(mesh_.from_vertex_handle(h).idx())] = 1;
        refused_near_[static_cast<std::size_t>(mesh_.to_vertex_handle(h).idx())] = 1;
    }
}

void CollapseEngine::apply(HalfedgeHandle h, const Vec3d& p, double error_m)
{
    const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
    const VertexHandle from = mesh_.to_vertex_handle(o);
    const VertexHandle to = mesh_.to_vertex_handle(h);
    const bool left_face = mesh_.face_handle(h).is_valid();
    const bool right_face = mesh_.face_handle(o).is_valid();
    // The vertices opposite the edge lose a face, and the collapse merges the edges from-vl and
    // from-vr into to-vl and to-vr: those go away with the edge itself.
    const VertexHandle vl =
        left_face ? mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)) : VertexHandle();
    const VertexHandle vr =
        right_face ? mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o)) : VertexHandle();
    const EdgeHandle gone[3] = {
        mesh_.edge_handle(h),
        left_face ? mesh_.edge_handle(mesh_.prev_halfedge_handle(h)) : EdgeHandle(),
        right_face ? mesh_.edge_handle(mesh_.next_halfedge_handle(o)) : EdgeHandle()};
    // What vl and vr keep around the face they lose: its neighbours across their two edges.
    const FaceLoss left_loss = left_face ? face_loss(h) : FaceLoss{};
    const FaceLoss right_loss = right_face ? face_loss(o) : FaceLoss{};

    const auto ti = static_cast<std::size_t>(to.idx());
    const auto fi = static_cast<std::size_t>(from.idx());
    quadrics_[ti] += quadrics_[fi];
    weight_[ti] = quadrics_[ti].weight;
    locked_[ti] |= locked_[fi];
    collapse_(h);
    points_[ti] = p;
    --vertices_;
    faces_ -= (left_face && right_face) ? 2 : 1;
    ++report_.collapses;
    report_.max_error_m = std::max(report_.max_error_m, error_m);

    for (const EdgeHandle e : gone)
    {
        if (e.is_valid() && collapse_.deleted(e))
        {
            heap_.remove(static_cast<std::uint32_t>(e.idx()));
        }
    }
    vertex_region_[ti] = region_summary(to);
    if (vl.is_valid())
    {
        update_region_summary(vl, left_loss);
    }
    if (vr.is_valid())
    {
        update_region_summary(vr, right_loss);
    }
    // An edge is refused for the faces around its two ends (flips, slivers, the link condition),
    // and moving `to` changed those of every neighbour of `to`: their refused edges get another
    // turn (requeue_refused_of).
    for_each_outgoing(mesh_, to,
                      [&](HalfedgeHandle g)
                      {
                          mark_stale(mesh_.edge_handle(g));
                          const VertexHandle n = mesh_.to_vertex_handle(g);
                          if (refused_near_[static_cast<std::size_t>(n.idx())] != 0)
                          {
                              requeue_refused_of(n, n == vl || n == vr);
                          }
                      });
}

void CollapseEngine::requeue_refused_of(VertexHandle v, bool lost_face)
{
    // Left waiting for the next round, a refused edge may have become valid while the heap applies
    // collapses many times dearer: on the block's ground sheet the greedy loop cut three corners
    // off (errors of 3.5-4 m) while ground vertices that cost nothing waited. Its cost depends on
    // its ends alone and stays exact, so it goes back at that cost and is only checked again when
    // it is the cheapest. A vertex that lost a face may have lost a region too: its edges are
    // evaluated again.
    bool still_refused = false;
    for_each_outgoing(mesh_, v,
                      [&](HalfedgeHandle k)
                      {
                          const EdgeHandle e = mesh_.edge_handle(k);
                          const auto ei = static_cast<std::uint32_t>(e.idx());
                          if (edge_state_[ei].refused == 0)
                          {
                              return;
                          }
                          if (lost_face)
                          {
                              mark_stale(e);
                          }
                          else if (std::isfinite(cost_[ei]))
                          {
                              edge_state_[ei].refused = 0;
                              heap_.set(ei, cost_[ei]);
                          }
                          else
                          {
                              still_refused = true;  // no valid placement: its ends must change
                          }
                      });
    refused_near_[static_cast<std::size_t>(v.idx())] = still_refused ? 1 : 0;
}

void CollapseEngine::store_reference_normals()
{
    reference_normal_.assign(mesh_.n_faces(), Vec3d(0.0, 0.0, 0.0));
    // Each face writes its own slot, so the faces are split over the cores.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, mesh_.n_faces(), 4096),
        [&](const tbb::blocked_range<std::size_t>& range)
        {
            for (std::size_t i = range.begin(); i != range.end(); ++i)
            {
                const FaceHandle f(static_cast<int>(i));
                if (mesh_.has_face_status() && mesh_.status(f).deleted())
                {
                    continue;
                }
                const HalfedgeHandle h = mesh_.halfedge_handle(f);
                const Vec3d& a = point(mesh_.from_vertex_handle(h));
                const Vec3d& b = point(mesh_.to_vertex_handle(h));
                const Vec3d& c = point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h)));
                const Vec3d n = OpenMesh::cross(b - a, c - a);
                const double length = n.norm();
                // A near-degenerate face's normal is rounding noise: no reference.
                if (length > 0.0 && triangle_quality(load(a), load(b), load(c)) >= 1e-4)
                {
                    reference_normal_[i] = n / length;
                }
            }
        });
}

CollapseEngine::FaceLoss CollapseEngine::face_loss(HalfedgeHandle h) const
{
    // h = (from -> to) in face (from, to, v): v keeps the faces across (to, v) and (v, from).
    const HalfedgeHandle to_v = mesh_.next_halfedge_handle(h);
    const HalfedgeHandle v_from = mesh_.next_halfedge_handle(to_v);
    const auto region_across = [&](HalfedgeHandle g)
    {
        const FaceHandle f = mesh_.face_handle(mesh_.opposite_halfedge_handle(g));
        return f.is_valid() ? face_region(f) : kNoRegion;
    };
    return FaceLoss{face_region(mesh_.face_handle(h)),
                    {region_across(to_v), region_across(v_from)}};
}

void CollapseEngine::update_region_summary(VertexHandle v, const FaceLoss& loss)
{
    // Losing one face changes nothing when the vertex touched no region, when the face was not in
    // the vertex's region, or when a face next to it still is; otherwise walk the faces.
    int& summary = vertex_region_[static_cast<std::size_t>(v.idx())];
    if (summary == kNoRegion ||
        (summary >= 0 &&
         (loss.lost != summary || loss.beside[0] == summary || loss.beside[1] == summary)))
    {
        return;
    }
    summary = region_summary(v);
}

bool CollapseEngine::reached(std::size_t target) const
{
    return target > 0 && vertices_ <= target;
}

void CollapseEngine::set_up()
{
    // No reference yet while the input's degenerate faces are repaired: their normals mean nothing.
    reference_normal_.assign(mesh_.n_faces(), Vec3d(0.0, 0.0, 0.0));
    if (!start_.chunk)
    {
        report_.degenerate_faces_repaired = repair_degenerate_faces();
    }
    if (start_.reference_normals.size() == mesh_.n_faces())
    {
        reference_normal_ = std::move(start_.reference_normals);
    }
    else
    {
        store_reference_normals();
    }
    build_quadrics();
}

EngineStart CollapseEngine::prepare()
{
    set_up();
    mesh_.remove_property(region_of_);
    EngineStart start;
    start.quadrics = std::move(quadrics_);
    start.reference_normals = std::move(reference_normal_);
    start.mean_edge_m = mean_edge_m_;
    return start;
}

CollapseReport CollapseEngine::run(std::span<const std::size_t> snapshot_vertices)
{
    set_up();
    max_error_m_ = params_.max_error_m;
    report_.max_error_m = start_.max_error_m;
    heap_.reset(mesh_.n_edges());
    edge_state_.assign(mesh_.n_edges(), EdgeState{Vec3d(0, 0, 0), 0, 0});
    cost_.assign(mesh_.n_edges(), std::numeric_limits<double>::infinity());
    refused_near_.assign(mesh_.n_vertices(), 0);
    // Every edge starts at its key bound and is evaluated when it first reaches the top: the order
    // is the one of eager evaluation, but edges merged away before their turn are never evaluated.
    for (auto e : mesh_.edges())
    {
        heap_.push_unordered(static_cast<std::uint32_t>(e.idx()), key_bound(e));
        edge_state_[static_cast<std::size_t>(e.idx())].stale = 1;
    }
    heap_.heapify();

    std::vector<std::size_t> snapshots(snapshot_vertices.begin(), snapshot_vertices.end());
    std::sort(snapshots.begin(), snapshots.end(), std::greater<>());
    std::size_t next_snapshot = 0;
    const auto take_due_snapshots = [&]
    {
        while (next_snapshot < snapshots.size() && vertices_ <= snapshots[next_snapshot])
        {
            report_.lods.push_back(snapshot(snapshots[next_snapshot], true));
            ++next_snapshot;
        }
    };
    take_due_snapshots();

    const auto done = [&]
    {
        if (cancelled_)
        {
            return true;
        }
        if (progress_ && progress_->every_n_collapses > 0 && report_.collapses > 0 &&
            report_.collapses % progress_->every_n_collapses == 0 &&
            report_.collapses != last_reported_)
        {
            last_reported_ = report_.collapses;
            const std::size_t goal = target_vertices_ > 0 && target_vertices_ < report_.vertices_in
                                         ? report_.vertices_in - target_vertices_
                                         : report_.vertices_in;
            const double fraction =
                std::min(1.0, static_cast<double>(report_.collapses) / static_cast<double>(goal));
            cancelled_ = !progress_->notify("collapse", fraction);
            if (cancelled_)
            {
                return true;
            }
        }
        if (reached(target_vertices_))
        {
            return true;
        }
        return target_faces_ > 0 && faces_ <= target_faces_;
    };
    const auto drain = [&]
    {
        while (!heap_.empty() && !done())
        {
            const auto ei = static_cast<std::size_t>(heap_.pop());
            ++report_.heap_pops;
            const EdgeHandle e(static_cast<int>(ei));
            if (collapse_.deleted(e))
            {
                continue;  // merged away by a neighbouring collapse (apply removes the usual ones)
            }
            if (edge_state_[ei].stale != 0 && !refresh(e))
            {
                continue;
            }
            const Vec3d p = edge_state_[ei].placement;
            Blockers blockers;
            HalfedgeHandle h = check(e, p, &blockers);
            if (!h.is_valid())
            {
                const bool unblocked =
                    blockers.turned.is_valid() && flip_for_collapse(e, p, blockers.turned);
                if (!unblocked)
                {
                    if (!(blockers.far_edge.is_valid() && flip_blocking_edge(blockers.far_edge)))
                    {
                        defer(e);
                    }
                    continue;
                }
                h = collapse_halfedge(e);
            }
            const Quadric q =
                quadric(mesh_.from_vertex_handle(h)) + quadric(mesh_.to_vertex_handle(h));
            apply(h, p, q.error_m(p));
            report_.relaxed_collapses += relax_regions_ ? 1U : 0U;
            take_due_snapshots();
        }
    };
    // Refused collapses also wait for the next round: once the heap runs dry they are evaluated
    // again with their updated cost, as long as the previous round changed the mesh. Re-evaluating
    // them after every neighbouring collapse instead makes flat regions (where every cost is ~0)
    // thrash; apply() only puts them back at their unchanged cost (requeue_refused_of).
    const auto rounds = [&]
    {
        drain();
        std::size_t collapses_before = report_.collapses;
        while (!done() && !deferred_.empty())
        {
            std::vector<int> retry;
            retry.swap(deferred_);
            for (int index : retry)
            {
                const EdgeHandle e(index);
                if (!collapse_.deleted(e) &&
                    edge_state_[static_cast<std::size_t>(index)].refused != 0)
                {
                    mark_stale(e);
                }
            }
            drain();
            if (report_.collapses == collapses_before)
            {
                break;
            }
            collapses_before = report_.collapses;
        }
    };
    // Rounds that run dry before the target are often blocked by the mesh, not by the metric:
    // caps along contour lines and folds that no collapse may turn further. Each pass flips the
    // caps, judges folds against their region's plane and runs the rounds again, while it
    // collapses (a pass that collapses nothing changed nothing but caps). A run with only an
    // error bound is not stuck when it stops: the bound stopped it.
    const bool count_target = target_vertices_ > 0 || target_faces_ > 0;
    const auto unstick = [&]
    {
        for (int pass = 0; count_target && pass < kMaxUnstickPasses && !done(); ++pass)
        {
            report_.cap_flips += flip_caps();
            const std::size_t before = report_.collapses;
            folds_against_region_ = use_structure_;
            mark_all_stale();
            rounds();
            folds_against_region_ = false;
            report_.unstuck_collapses += report_.collapses - before;
            if (report_.collapses == before)
            {
                break;
            }
        }
    };
    rounds();
    if (start_.chunk)
    {
        mesh_.remove_property(region_of_);
        report_.vertices_out = vertices_;
        report_.faces_out = faces_;
        return report_;
    }
    unstick();
    // An explicit target is a promise ("at most N vertices whenever validity allows"): when only
    // the region constraints stand in the way, go on without them. The quadrics still prefer the
    // planes.
    if (!done() && use_structure_ && (target_vertices_ > 0 || target_faces_ > 0))
    {
        relax_regions_ = true;
        mark_all_stale();
        rounds();
        unstick();
    }
    // Targets the collapse could not reach still get their LOD: the coarsest mesh it could make.
    while (next_snapshot < snapshots.size())
    {
        report_.lods.push_back(snapshot(snapshots[next_snapshot], false));
        ++next_snapshot;
    }

    report_.degenerate_faces_repaired += repair_degenerate_faces();
    if (use_structure_ && params_.snap_to_planes)
    {
        report_.snapped_vertices = snap_to_structure(mesh_, region_of_);
    }
    if (params_.remove_turned_faces)
    {
        report_.turned_faces_removed = remove_turned_faces(mesh_, region_of_);
    }
    mesh_.garbage_collection();
    mesh_.update_face_normals();
    report_.face_region.reserve(mesh_.n_faces());
    for (auto f : mesh_.faces())
    {
        report_.face_region.push_back(mesh_.property(region_of_, f));
    }
    mesh_.remove_property(region_of_);
    report_.vertices_out = mesh_.n_vertices();
    report_.faces_out = mesh_.n_faces();
    return report_;
}

}  // namespace citylod::detail
