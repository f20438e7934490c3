// The collapse engine's costs: vertex quadrics (eq. 10), region sets and the placement candidates
// of an edge (eq. 12, contour lines and corners) under the region constraint.

#include <algorithm>
#include <limits>
#include <utility>

#include "detail/collapse_engine.h"
#include "detail/plane_geometry.h"

namespace citylod::detail
{
namespace
{

// Added to every cost: the quadric of an edge inside a planar region is ~0 whatever the placement,
// so its order would be left to rounding and the collapses would grow fans of long slivers around
// a few vertices (valences in the hundreds, most candidates refused as flips). Charging an extra
// error of 1% of the edge length orders such edges shortest first; it matters only where the
// quadric error is below that, i.e. where it is noise.
constexpr double kTieBreak = 0.01;

double tie_break(double weight, double squared_length)
{
    return weight * (kTieBreak * kTieBreak) * squared_length;
}

}  // namespace

void CollapseEngine::build_quadrics()
{
    const std::size_t vertices = mesh_.n_vertices();
    if (start_.quadrics.size() == vertices)
    {
        // Handed over by an earlier phase: only the region summaries are the mesh's own.
        quadrics_ = std::move(start_.quadrics);
        vertex_region_.assign(vertices, kNoRegion);
        for (auto v : mesh_.vertices())
        {
            vertex_region_[static_cast<std::size_t>(v.idx())] = region_summary(v);
        }
    }
    else
    {
        accumulate_quadrics();
    }
    weight_.resize(vertices);
    for (std::size_t v = 0; v < vertices; ++v)
    {
        weight_[v] = quadrics_[v].weight;
    }
}

void CollapseEngine::accumulate_quadrics()
{
    // One pass over the faces adds each face plane to its three corners and gathers what eq. (10)
    // needs per vertex (whether all its faces lie in one region, and their area); no per-face
    // quadric array (130 MB of cold memory for a block of 1.5M faces).
    const std::size_t vertices = mesh_.n_vertices();
    quadrics_.assign(vertices, Quadric{});
    vertex_region_.assign(vertices, kNoRegion);
    std::vector<int> single_region(vertices, -2);  // -2: no face yet, -1: several regions
    std::vector<double> area(vertices, 0.0);
    for (auto f : mesh_.faces())
    {
        const HalfedgeHandle h0 = mesh_.halfedge_handle(f);
        const HalfedgeHandle h1 = mesh_.next_halfedge_handle(h0);
        const HalfedgeHandle h2 = mesh_.next_halfedge_handle(h1);
        const VertexHandle corners[3] = {mesh_.to_vertex_handle(h0), mesh_.to_vertex_handle(h1),
                                         mesh_.to_vertex_handle(h2)};
        const V3 a = load(point(corners[0]));
        const V3 b = load(point(corners[1]));
        const V3 c = load(point(corners[2]));
        V3 normal = cross(b - a, c - a);
        const double twice_area = std::sqrt(sqrnorm(normal));
        Quadric face_quadric;
        double face_area = 0.0;
        if (twice_area > 0.0)
        {
            normal = V3{normal.x / twice_area, normal.y / twice_area, normal.z / twice_area};
            face_area = 0.5 * twice_area;
            face_quadric = Quadric::from_plane(to_vec(normal), -dot(normal, a), face_area);
        }
        const int r = face_region(f);
        for (const VertexHandle v : corners)
        {
            const auto vi = static_cast<std::size_t>(v.idx());
            quadrics_[vi] += face_quadric;
            area[vi] += face_area;
            single_region[vi] = (single_region[vi] == -2 || single_region[vi] == r) ? r : -1;
            int& summary = vertex_region_[vi];
            if (r >= 0 && summary != r)
            {
                summary = summary == kNoRegion ? r : kSeveralRegions;
            }
        }
    }
    // Eq. (10): one planar region around the vertex -> that region's plane, weighted by the area
    // the face planes would have had; otherwise the Garland-Heckbert sum of face planes.
    if (use_structure_)
    {
        for (std::size_t v = 0; v < vertices; ++v)
        {
            if (single_region[v] >= 0)
            {
                const Plane& plane =
                    structure_.regions[static_cast<std::size_t>(single_region[v])].plane;
                quadrics_[v] = Quadric::from_plane(plane.normal, plane.d, area[v]);
            }
        }
    }
    // Border quadrics keep holes and tile borders in shape: a plane through each border edge,
    // orthogonal to its face, weighted like a face of that edge's length squared.
    if (params_.boundary_weight > 0.0)
    {
        for (auto h : mesh_.halfedges())
        {
            // Halfedges carry no status: those of edges deleted by the degenerate-face repair are
            // still iterated, with no face on either side.
            if (!mesh_.is_boundary(h) || collapse_.deleted(mesh_.edge_handle(h)))
            {
                continue;
            }
            const HalfedgeHandle inner = mesh_.opposite_halfedge_handle(h);
            const FaceHandle f = mesh_.face_handle(inner);
            const Vec3d a = mesh_.point(mesh_.from_vertex_handle(h));
            const Vec3d b = mesh_.point(mesh_.to_vertex_handle(h));
            const Vec3d edge = b - a;
            const int r = use_structure_ ? face_region(f) : -1;
            Vec3d n = OpenMesh::cross(
                edge, r >= 0 ? structure_.regions[static_cast<std::size_t>(r)].plane.normal
                             : mesh_.calc_face_normal(f));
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

int CollapseEngine::region_summary(VertexHandle v) const
{
    int summary = kNoRegion;
    for_each_outgoing(mesh_, v,
                      [&](HalfedgeHandle h)
                      {
                          const FaceHandle f = mesh_.face_handle(h);
                          if (!f.is_valid())
                          {
                              return;
                          }
                          const int r = face_region(f);
                          if (r >= 0 && summary != r)
                          {
                              summary = summary == kNoRegion ? r : kSeveralRegions;
                          }
                      });
    return summary;
}

void CollapseEngine::vertex_regions(VertexHandle v, RegionSet& regions) const
{
    const int summary = vertex_region_[static_cast<std::size_t>(v.idx())];
    if (summary >= 0)
    {
        regions.add(summary);
        return;
    }
    if (summary == kNoRegion)
    {
        return;
    }
    for_each_outgoing(mesh_, v,
                      [&](HalfedgeHandle h)
                      {
                          const FaceHandle f = mesh_.face_handle(h);
                          if (f.is_valid() && face_region(f) >= 0)
                          {
                              regions.add_unique(face_region(f));
                          }
                      });
}

CollapseEngine::Candidate CollapseEngine::evaluate(EdgeHandle e)
{
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    const VertexHandle vi = mesh_.from_vertex_handle(h);
    const VertexHandle vj = mesh_.to_vertex_handle(h);
    const bool lock_i = is_locked(vi);
    const bool lock_j = is_locked(vj);
    if (lock_i && lock_j)
    {
        return Candidate{};
    }
    const Quadric q = quadric(vi) + quadric(vj);
    const V3 pi = load(point(vi));
    const V3 pj = load(point(vj));
    const V3 mid = (pi + pj) * 0.5;
    const double edge_length = std::sqrt(sqrnorm(pj - pi));

    V3 options[8];
    int count = 0;
    if (lock_i || lock_j)
    {
        options[count++] = lock_i ? pi : pj;
    }
    else
    {
        // Eq. (12) when the quadric pins a point down and it stays near the edge; the paper's
        // fallback (endpoints and midpoint) otherwise, and always as alternatives.
        Vec3d optimum;
        if (q.optimum(optimum) && std::sqrt(sqrnorm(load(optimum) - mid)) <= 2.0 * edge_length)
        {
            options[count++] = load(optimum);
        }
        options[count++] = pi;
        options[count++] = pj;
        options[count++] = mid;
    }

    // Region sets of both endpoints and their union, in that order (vertices touch few regions).
    // regions starts as vi's set: its first from_i entries are those of vi.
    RegionSet regions;
    RegionSet regions_j;
    if (use_structure_ && !relax_regions_)
    {
        vertex_regions(vi, regions);
        vertex_regions(vj, regions_j);
    }
    const int from_i = regions.size;
    for (int k = 0; k < regions_j.size; ++k)
    {
        regions.add_unique(regions_j.ids[k]);
    }
    const auto plane_of = [&](int region) -> const Plane&
    { return structure_.regions[static_cast<std::size_t>(region)].plane; };
    // Contour and corner positions: a collapse touching two regions prefers their intersection
    // line, three or more their corner point (when close to the edge).
    if (!(lock_i || lock_j) && regions.size == 2)
    {
        const auto line =
            intersect(plane_of(regions.ids[0]), plane_of(regions.ids[1]), kMinSinAngle);
        if (line)
        {
            const V3 origin = load(line->origin);
            const V3 direction = load(line->direction);
            for (const V3& p : {pi, pj, mid})
            {
                options[count++] = origin + direction * dot(p - origin, direction);
            }
        }
    }
    else if (!(lock_i || lock_j) && regions.size >= 3)
    {
        Plane planes[8];
        const auto n = static_cast<std::size_t>(std::min(regions.size, 8));
        for (std::size_t k = 0; k < n; ++k)
        {
            planes[k] = plane_of(regions.ids[k]);
        }
        const auto corner = corner_point(std::span<const Plane>(planes, n), kMinSinAngle);
        if (corner && std::sqrt(sqrnorm(load(*corner) - mid)) <= 2.0 * edge_length)
        {
            options[count++] = load(*corner);
        }
    }

    // A placement must stay on every region plane the two vertices touch, within the tolerance plus
    // the distance the vertices that belong to the region already have.
    constexpr int kChecked = 16;
    V3 normals[kChecked];
    double offsets[kChecked];
    double allowed[kChecked];
    const int checked = std::min(regions.size, kChecked);
    for (int k = 0; k < checked; ++k)
    {
        const Plane& plane = plane_of(regions.ids[k]);
        normals[k] = load(plane.normal);
        offsets[k] = plane.d;
        double own = 0.0;
        bool any = false;
        if (k < from_i)
        {
            own = std::abs(dot(normals[k], pi) + offsets[k]);
            any = true;
        }
        if (regions_j.contains(regions.ids[k]))
        {
            own = std::max(own, std::abs(dot(normals[k], pj) + offsets[k]));
            any = true;
        }
        allowed[k] = any ? own + region_tolerance_m_ : region_tolerance_m_;
    }

    Candidate best;
    best.cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count; ++k)
    {
        const V3& p = options[k];
        bool on_planes = true;
        for (int r = 0; r < checked && on_planes; ++r)
        {
            on_planes = std::abs(dot(normals[r], p) + offsets[r]) <= allowed[r];
        }
        if (!on_planes)
        {
            continue;
        }
        const double cost = q.evaluate(p.x, p.y, p.z);
        if (cost < best.cost)
        {
            best = Candidate{to_vec(p), cost, true};
        }
    }
    best.cost += tie_break(q.weight, sqrnorm(pj - pi));
    return best;
}

double CollapseEngine::key_bound(EdgeHandle e) const
{
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    const VertexHandle vi = mesh_.from_vertex_handle(h);
    const VertexHandle vj = mesh_.to_vertex_handle(h);
    return tie_break(
        weight_[static_cast<std::size_t>(vi.idx())] + weight_[static_cast<std::size_t>(vj.idx())],
        sqrnorm(load(point(vj)) - load(point(vi))));
}

}  // namespace citylod::detail
