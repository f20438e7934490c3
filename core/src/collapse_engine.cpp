#include "detail/collapse_engine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/plane_geometry.h"

namespace citylod::detail
{
namespace
{

// Planes closer than this to parallel have no usable intersection (about 3 degrees).
constexpr double kMinSinAngle = 0.05;
// Below this quality a triangle counts as degenerate (its area is lost in rounding at city scale).
constexpr double kMinQuality = 1e-4;

double triangle_quality(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const double edges = (b - a).sqrnorm() + (c - b).sqrnorm() + (a - c).sqrnorm();
    if (!(edges > 0.0))
    {
        return 0.0;
    }
    return 2.0 * std::sqrt(3.0) * OpenMesh::cross(b - a, c - a).norm() / edges;
}

}  // namespace

CollapseEngine::CollapseEngine(Mesh& mesh, const Structure& structure, const CollapseParams& params,
                               std::span<const std::uint8_t> locked_vertices,
                               const Progress* progress)
    : mesh_(mesh),
      structure_(structure),
      params_(params),
      use_structure_(params.metric == QuadricMetric::hierarchical),
      progress_(progress)
{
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
    for (auto f : mesh_.faces())
    {
        mesh_.property(region_of_, f) = face_region_[static_cast<std::size_t>(f.idx())];
    }
    mean_edge_m_ = mean_edge_length(mesh_);
    region_tolerance_m_ = params_.region_tolerance_ratio * mean_edge_m_;
    cos_max_normal_change_ = std::cos(params_.max_normal_change_deg * std::numbers::pi / 180.0);
    vertices_ = mesh_.n_vertices();
    faces_ = mesh_.n_faces();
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

void CollapseEngine::build_quadrics()
{
    quadrics_.assign(mesh_.n_vertices(), Quadric{});
    std::vector<Quadric> face_quadric(mesh_.n_faces());
    std::vector<double> face_area(mesh_.n_faces(), 0.0);
    for (auto f : mesh_.faces())
    {
        auto fv = mesh_.cfv_iter(f);
        const Vec3d a = mesh_.point(*fv);
        const Vec3d b = mesh_.point(*++fv);
        const Vec3d c = mesh_.point(*++fv);
        Vec3d n = OpenMesh::cross(b - a, c - a);
        const double twice_area = n.norm();
        const auto fi = static_cast<std::size_t>(f.idx());
        if (twice_area > 0.0)
        {
            n /= twice_area;
            face_area[fi] = 0.5 * twice_area;
            face_quadric[fi] = Quadric::from_plane(n, -OpenMesh::dot(n, a), face_area[fi]);
        }
    }
    for (auto v : mesh_.vertices())
    {
        Quadric& q = quadrics_[static_cast<std::size_t>(v.idx())];
        // Eq. (10): one planar region around the vertex -> that region's plane, weighted by the
        // area the face planes would have had; otherwise the Garland-Heckbert sum of face planes.
        int single_region = -2;
        double area = 0.0;
        for (auto f : mesh_.vf_range(v))
        {
            const int r = mesh_.property(region_of_, f);
            single_region = (single_region == -2 || single_region == r) ? r : -1;
            area += face_area[static_cast<std::size_t>(f.idx())];
        }
        if (use_structure_ && single_region >= 0)
        {
            const Plane& plane = structure_.regions[static_cast<std::size_t>(single_region)].plane;
            q = Quadric::from_plane(plane.normal, plane.d, area);
        }
        else
        {
            for (auto f : mesh_.vf_range(v))
            {
                q += face_quadric[static_cast<std::size_t>(f.idx())];
            }
        }
    }
    // Border quadrics keep holes and tile borders in shape: a plane through each border edge,
    // orthogonal to its face, weighted like a face of that edge's length squared.
    if (params_.boundary_weight > 0.0)
    {
        for (auto h : mesh_.halfedges())
        {
            if (!mesh_.is_boundary(h))
            {
                continue;
            }
            const HalfedgeHandle inner = mesh_.opposite_halfedge_handle(h);
            const FaceHandle f = mesh_.face_handle(inner);
            const Vec3d a = mesh_.point(mesh_.from_vertex_handle(h));
            const Vec3d b = mesh_.point(mesh_.to_vertex_handle(h));
            const Vec3d edge = b - a;
            Vec3d n = OpenMesh::cross(edge, mesh_.calc_face_normal(f));
            const double length = n.norm();
            if (!(length > 0.0))
            {
                continue;
            }
            n /= length;
            const Quadric border = Quadric::from_plane(n, -OpenMesh::dot(n, a),
                                                       params_.boundary_weight * edge.sqrnorm());
            quadrics_[static_cast<std::size_t>(mesh_.from_vertex_handle(h).idx())] += border;
            quadrics_[static_cast<std::size_t>(mesh_.to_vertex_handle(h).idx())] += border;
        }
    }
}

void CollapseEngine::vertex_regions(VertexHandle v, std::vector<int>& regions) const
{
    for (auto h : mesh_.voh_range(v))
    {
        const FaceHandle f = mesh_.face_handle(h);
        if (!f.is_valid())
        {
            continue;
        }
        const int r = face_region_[static_cast<std::size_t>(f.idx())];
        if (r >= 0 && std::find(regions.begin(), regions.end(), r) == regions.end())
        {
            regions.push_back(r);
        }
    }
}

CollapseEngine::Candidate CollapseEngine::evaluate(EdgeHandle e)
{
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    const VertexHandle vi = mesh_.from_vertex_handle(h);
    const VertexHandle vj = mesh_.to_vertex_handle(h);
    const Vec3d pi = mesh_.point(vi);
    const Vec3d pj = mesh_.point(vj);
    const Quadric q = quadrics_[static_cast<std::size_t>(vi.idx())] +
                      quadrics_[static_cast<std::size_t>(vj.idx())];
    const double edge_length = (pj - pi).norm();

    Vec3d options[8];
    int count = 0;
    const bool lock_i = is_locked(vi);
    const bool lock_j = is_locked(vj);
    if (lock_i && lock_j)
    {
        return Candidate{};
    }
    if (lock_i || lock_j)
    {
        options[count++] = lock_i ? pi : pj;
    }
    else
    {
        // Eq. (12) when the quadric pins a point down and it stays near the edge; the paper's
        // fallback (endpoints and midpoint) otherwise, and always as alternatives.
        Vec3d optimum;
        if (q.optimum(optimum) && (optimum - (pi + pj) * 0.5).norm() <= 2.0 * edge_length)
        {
            options[count++] = optimum;
        }
        options[count++] = pi;
        options[count++] = pj;
        options[count++] = (pi + pj) * 0.5;
    }

    // Region sets of both endpoints and their union (a vertex touches few regions: linear scans
    // win).
    std::vector<int>& regions_i = regions_scratch_i_;
    std::vector<int>& regions_j = regions_scratch_j_;
    std::vector<int>& regions = regions_scratch_;
    regions_i.clear();
    regions_j.clear();
    regions.clear();
    if (use_structure_ && !relax_regions_)
    {
        vertex_regions(vi, regions_i);
        vertex_regions(vj, regions_j);
        regions = regions_i;
        for (int r : regions_j)
        {
            if (std::find(regions.begin(), regions.end(), r) == regions.end())
            {
                regions.push_back(r);
            }
        }
    }
    // Contour and corner positions: a collapse touching two regions prefers their intersection
    // line, three or more their corner point (when close to the edge).
    if (!(lock_i || lock_j) && regions.size() == 2)
    {
        const auto line =
            intersect(structure_.regions[static_cast<std::size_t>(regions[0])].plane,
                      structure_.regions[static_cast<std::size_t>(regions[1])].plane, kMinSinAngle);
        if (line)
        {
            options[count++] = line->project(pi);
            options[count++] = line->project(pj);
            options[count++] = line->project((pi + pj) * 0.5);
        }
    }
    else if (!(lock_i || lock_j) && regions.size() >= 3)
    {
        Plane planes[8];
        const std::size_t n = std::min<std::size_t>(regions.size(), 8);
        for (std::size_t k = 0; k < n; ++k)
        {
            planes[k] = structure_.regions[static_cast<std::size_t>(regions[k])].plane;
        }
        const auto corner = corner_point(std::span<const Plane>(planes, n), kMinSinAngle);
        if (corner && (*corner - (pi + pj) * 0.5).norm() <= 2.0 * edge_length)
        {
            options[count++] = *corner;
        }
    }

    // A placement must stay on every region plane the two vertices touch, within the tolerance plus
    // the distance the vertices that belong to the region already have.
    double allowed[16];
    for (std::size_t k = 0; k < regions.size() && k < 16; ++k)
    {
        const Plane& plane = structure_.regions[static_cast<std::size_t>(regions[k])].plane;
        double own = 0.0;
        bool any = false;
        if (std::find(regions_i.begin(), regions_i.end(), regions[k]) != regions_i.end())
        {
            own = std::abs(plane.signed_distance(pi));
            any = true;
        }
        if (std::find(regions_j.begin(), regions_j.end(), regions[k]) != regions_j.end())
        {
            own = std::max(own, std::abs(plane.signed_distance(pj)));
            any = true;
        }
        allowed[k] = any ? own + region_tolerance_m_ : region_tolerance_m_;
    }

    Candidate best;
    best.cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count; ++k)
    {
        const Vec3d& p = options[k];
        bool on_planes = true;
        for (std::size_t r = 0; r < regions.size() && r < 16 && on_planes; ++r)
        {
            const Plane& plane = structure_.regions[static_cast<std::size_t>(regions[r])].plane;
            on_planes = std::abs(plane.signed_distance(p)) <= allowed[r];
        }
        if (!on_planes)
        {
            continue;
        }
        const double cost = q.evaluate(p);
        if (cost < best.cost)
        {
            best = Candidate{p, cost, true};
        }
    }
    return best;
}

void CollapseEngine::push(EdgeHandle e)
{
    const auto ei = static_cast<std::size_t>(e.idx());
    refused_[ei] = 0;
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
        heap_.remove(static_cast<std::uint32_t>(ei));
        defer(e);
        return;
    }
    placement_[ei] = candidate.position;
    heap_.set(static_cast<std::uint32_t>(ei), candidate.cost);
}

CollapseEngine::Validity CollapseEngine::faces_after(HalfedgeHandle h, const Vec3d& p) const
{
    // Every surviving face around from or to is (moved, a, b) with a, b its other corners in order;
    // it becomes (p, a, b). The two faces of the edge vanish but count for the quality before.
    const VertexHandle from = mesh_.from_vertex_handle(h);
    const VertexHandle to = mesh_.to_vertex_handle(h);
    const FaceHandle fl = mesh_.face_handle(h);
    const FaceHandle fr = mesh_.face_handle(mesh_.opposite_halfedge_handle(h));
    const bool check_quality = params_.min_triangle_quality > 0.0;
    double worst_before = 1.0;
    double worst_after = 1.0;
    for (VertexHandle moved : {from, to})
    {
        const Vec3d m = mesh_.point(moved);
        for (auto g : mesh_.voh_range(moved))
        {
            const FaceHandle f = mesh_.face_handle(g);
            if (!f.is_valid())
            {
                continue;
            }
            const Vec3d& a = mesh_.point(mesh_.to_vertex_handle(g));
            const Vec3d& b = mesh_.point(mesh_.to_vertex_handle(mesh_.next_halfedge_handle(g)));
            if (check_quality)
            {
                worst_before = std::min(worst_before, triangle_quality(m, a, b));
            }
            if (f == fl || f == fr)
            {
                continue;
            }
            const Vec3d n_before = OpenMesh::cross(a - m, b - m);
            const Vec3d n_after = OpenMesh::cross(a - p, b - p);
            const double len_before = n_before.norm();
            const double len_after = n_after.norm();
            // Near-degenerate results are refused whatever the neighbourhood had before.
            if (!(len_after > 0.0) || triangle_quality(p, a, b) < kMinQuality ||
                (len_before > 0.0 && OpenMesh::dot(n_before, n_after) <
                                         cos_max_normal_change_ * len_before * len_after))
            {
                return Validity::flip;
            }
            if (check_quality)
            {
                worst_after = std::min(worst_after, triangle_quality(p, a, b));
            }
        }
    }
    // A sliver is refused unless the neighbourhood already had one as bad.
    if (check_quality && worst_after < params_.min_triangle_quality && worst_after < worst_before)
    {
        return Validity::sliver;
    }
    return Validity::ok;
}

HalfedgeHandle CollapseEngine::check(EdgeHandle e, const Vec3d& p)
{
    HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    // Topology: OpenMesh's link condition and border rules, trying both directions.
    if (!mesh_.is_collapse_ok(h))
    {
        h = mesh_.opposite_halfedge_handle(h);
        if (!mesh_.is_collapse_ok(h))
        {
            ++report_.rejected.topology;
            return HalfedgeHandle();
        }
    }
    if (max_error_m_ > 0.0)
    {
        const Quadric q = quadrics_[static_cast<std::size_t>(mesh_.from_vertex_handle(h).idx())] +
                          quadrics_[static_cast<std::size_t>(mesh_.to_vertex_handle(h).idx())];
        if (q.error_m(p) > max_error_m_)
        {
            ++report_.rejected.error;
            return HalfedgeHandle();
        }
    }
    switch (faces_after(h, p))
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

void CollapseEngine::apply(HalfedgeHandle h, const Vec3d& p, double error_m)
{
    const VertexHandle from = mesh_.from_vertex_handle(h);
    const VertexHandle to = mesh_.to_vertex_handle(h);
    const bool boundary_edge = mesh_.is_boundary(mesh_.edge_handle(h));
    quadrics_[static_cast<std::size_t>(to.idx())] +=
        quadrics_[static_cast<std::size_t>(from.idx())];
    locked_[static_cast<std::size_t>(to.idx())] |= locked_[static_cast<std::size_t>(from.idx())];
    mesh_.collapse(h);
    mesh_.set_point(to, p);
    --vertices_;
    faces_ -= boundary_edge ? 1 : 2;
    ++report_.collapses;
    report_.max_error_m = std::max(report_.max_error_m, error_m);

    for (auto e : mesh_.ve_range(to))
    {
        push(e);
    }
}

void CollapseEngine::defer(EdgeHandle e)
{
    const auto ei = static_cast<std::size_t>(e.idx());
    if (refused_[ei] == 0)
    {
        refused_[ei] = 1;
        deferred_.push_back(e.idx());
    }
}

bool CollapseEngine::reached(std::size_t target) const
{
    return target > 0 && vertices_ <= target;
}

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
                OpenMesh::dot(na, nb) <= 0.0)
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
        if (triangle_quality(p, a, b) < kMinQuality ||
            OpenMesh::dot(OpenMesh::cross(a - m, b - m), OpenMesh::cross(a - p, b - p)) <= 0.0)
        {
            return false;
        }
    }
    return true;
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
            HalfedgeHandle shortest;
            HalfedgeHandle longest;
            double short_length = std::numeric_limits<double>::max();
            double long_length = 0.0;
            Vec3d corners[3];
            int k = 0;
            for (auto h : mesh_.fh_range(f))
            {
                corners[k++] = mesh_.point(mesh_.to_vertex_handle(h));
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
            if (triangle_quality(corners[0], corners[1], corners[2]) >= kMinQuality)
            {
                continue;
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
                if (mesh_.is_collapse_ok(h) && keeps_orientation(h, p))
                {
                    const VertexHandle kept = mesh_.to_vertex_handle(h);
                    const bool boundary_edge = mesh_.is_boundary(mesh_.edge_handle(h));
                    mesh_.collapse(h);
                    mesh_.set_point(kept, p);
                    --vertices_;
                    faces_ -= boundary_edge ? 1 : 2;
                    ++this_pass;
                }
            }
            else
            {
                const EdgeHandle e = mesh_.edge_handle(longest);
                if (mesh_.is_flip_ok(e))
                {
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

CollapseReport CollapseEngine::run(std::span<const std::size_t> snapshot_vertices)
{
    report_.degenerate_faces_repaired = repair_degenerate_faces();
    max_error_m_ = params_.max_error_m;
    build_quadrics();
    heap_.reset(mesh_.n_edges());
    refused_.assign(mesh_.n_edges(), 0);
    placement_.assign(mesh_.n_edges(), Vec3d(0, 0, 0));
    for (auto e : mesh_.edges())
    {
        push(e);
    }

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
            if (mesh_.status(e).deleted())
            {
                continue;  // merged away by a neighbouring collapse
            }
            const Vec3d p = placement_[ei];
            const HalfedgeHandle h = check(e, p);
            if (!h.is_valid())
            {
                defer(e);
                continue;
            }
            const Quadric q =
                quadrics_[static_cast<std::size_t>(mesh_.from_vertex_handle(h).idx())] +
                quadrics_[static_cast<std::size_t>(mesh_.to_vertex_handle(h).idx())];
            apply(h, p, q.error_m(p));
            report_.relaxed_collapses += relax_regions_ ? 1U : 0U;
            take_due_snapshots();
        }
    };
    // Refused collapses wait for the next round: once the heap runs dry they are evaluated again
    // with their updated cost, as long as the previous round changed the mesh. Re-queuing them
    // after every neighbouring collapse instead makes flat regions (where every cost is ~0) thrash.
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
                if (!mesh_.status(e).deleted() && refused_[static_cast<std::size_t>(index)] != 0)
                {
                    push(e);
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
    rounds();
    // An explicit target is a promise ("at most N vertices whenever validity allows"): when only
    // the region constraints stand in the way, go on without them. The quadrics still prefer the
    // planes.
    if (!done() && use_structure_ && (target_vertices_ > 0 || target_faces_ > 0))
    {
        relax_regions_ = true;
        deferred_.clear();
        for (auto e : mesh_.edges())
        {
            if (!mesh_.status(e).deleted())
            {
                push(e);
            }
        }
        rounds();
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
