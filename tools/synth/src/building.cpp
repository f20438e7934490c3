#include "citylod/synth/building.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <unordered_map>

#include <OpenMesh/Core/System/omstream.hh>

#include "citylod/core/polygon.h"
#include "citylod/synth/model.h"

#include "coarse.h"
#include "random.h"

namespace citylod::synth
{
namespace
{

struct IndexedModel
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<int> triangle_polygon;
    std::size_t degenerate = 0;
};

bool is_curved(const PolygonModel& model, int surface)
{
    return model.surfaces[static_cast<std::size_t>(surface)].kind != SurfaceKind::plane;
}

IndexedModel triangulate(const PolygonModel& model, bool weld_parts)
{
    IndexedModel out;
    std::map<std::array<double, 4>, std::uint32_t> index_of;
    const auto vertex = [&](const Vec3d& p, int part)
    {
        const std::array<double, 4> key{p[0], p[1], p[2],
                                        weld_parts ? 0.0 : static_cast<double>(part)};
        auto [it, inserted] = index_of.emplace(key, static_cast<std::uint32_t>(out.points.size()));
        if (inserted)
        {
            out.points.push_back(p);
        }
        return it->second;
    };
    for (std::size_t k = 0; k < model.polygons.size(); ++k)
    {
        const ModelPolygon& polygon = model.polygons[k];
        for (const auto& t : triangulate_polygon(polygon.loop))
        {
            const Vec3d& a = polygon.loop[t[0]];
            const Vec3d& b = polygon.loop[t[1]];
            const Vec3d& c = polygon.loop[t[2]];
            if (OpenMesh::cross(b - a, c - a).sqrnorm() == 0.0)
            {
                ++out.degenerate;
                continue;
            }
            out.triangles.push_back(
                {vertex(a, polygon.part), vertex(b, polygon.part), vertex(c, polygon.part)});
            out.triangle_polygon.push_back(static_cast<int>(k));
        }
    }
    return out;
}

// Builds the coarse mesh, then bisects the longest edge until every edge is at most its target
// length (Rivara's longest-edge bisection): adaptive, so a chimney does not force a fine ground,
// conforming, and with bounded angles. A midpoint on an edge of a curved patch goes onto its
// surface. With a vertex target, every edge is a candidate and the longest go first.
Mesh densify(const IndexedModel& indexed, const PolygonModel& model, const DensifyOptions& options,
             OpenMesh::FPropHandleT<int>& polygon_of, std::size_t& detached)
{
    Mesh mesh;
    mesh.add_property(polygon_of);
    std::vector<VertexHandle> handles;
    handles.reserve(indexed.points.size());
    for (const Vec3d& p : indexed.points)
    {
        handles.push_back(mesh.add_vertex(p));
    }
    // OpenMesh reports every refused face on its error stream; refusals are expected with real
    // data and counted in DenseModel::detached_triangles instead.
    omerr().disable();
    for (std::size_t t = 0; t < indexed.triangles.size(); ++t)
    {
        const auto& tri = indexed.triangles[t];
        FaceHandle f = mesh.add_face(handles[tri[0]], handles[tri[1]], handles[tri[2]]);
        if (!f.is_valid())
        {
            // Real data can be non-manifold; keep the triangle, detached, rather than drop area.
            f = mesh.add_face(mesh.add_vertex(indexed.points[tri[0]]),
                              mesh.add_vertex(indexed.points[tri[1]]),
                              mesh.add_vertex(indexed.points[tri[2]]));
            ++detached;
        }
        mesh.property(polygon_of, f) = indexed.triangle_polygon[t];
    }
    omerr().enable();
    if (options.target_vertices > 0 && mesh.n_vertices() > options.target_vertices)
    {
        throw std::invalid_argument("vertex target below the coarse model's vertex count");
    }

    const auto surface_of = [&](FaceHandle f)
    { return model.polygons[static_cast<std::size_t>(mesh.property(polygon_of, f))].surface; };
    const auto target_of = [&](EdgeHandle e)
    {
        double target = std::numeric_limits<double>::max();
        for (int side = 0; side < 2; ++side)
        {
            const FaceHandle f = mesh.face_handle(mesh.halfedge_handle(e, side));
            if (f.is_valid())
            {
                const double own =
                    model.surface_edge_length.empty()
                        ? 0.0
                        : model.surface_edge_length[static_cast<std::size_t>(surface_of(f))];
                target = std::min(target, own > 0.0 ? own : options.edge_length_m);
            }
        }
        return target;
    };
    const bool count_mode = options.target_vertices > 0;

    using Entry = std::pair<double, int>;  // (length, edge index); longest first, then lowest index
    const auto later = [](const Entry& a, const Entry& b)
    { return a.first < b.first || (a.first == b.first && a.second > b.second); };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> heap(later);
    const auto push = [&](EdgeHandle e)
    {
        const double length = mesh.calc_edge_length(e);
        if (count_mode || length > target_of(e))
        {
            heap.emplace(length, e.idx());
        }
    };
    for (auto e : mesh.edges())
    {
        push(e);
    }
    while (!heap.empty() && (!count_mode || mesh.n_vertices() < options.target_vertices))
    {
        const auto [length, index] = heap.top();
        heap.pop();
        const EdgeHandle e(index);
        if (mesh.calc_edge_length(e) != length)
        {
            continue;  // stale entry
        }
        const HalfedgeHandle h0 = mesh.halfedge_handle(e, 0);
        const VertexHandle a = mesh.from_vertex_handle(h0);
        const VertexHandle b = mesh.to_vertex_handle(h0);
        Vec3d p = (mesh.point(a) + mesh.point(b)) * 0.5;
        for (const HalfedgeHandle h : {h0, mesh.halfedge_handle(e, 1)})
        {
            const FaceHandle f = mesh.face_handle(h);
            if (f.is_valid())
            {
                const int s = surface_of(f);
                if (is_curved(model, s))
                {
                    p = project_onto(model.surfaces[static_cast<std::size_t>(s)], p);
                    break;
                }
            }
        }
        const VertexHandle m = mesh.add_vertex(p);
        mesh.split_copy(e, m);
        for (auto ve : mesh.ve_range(m))
        {
            push(ve);
        }
    }
    mesh.update_face_normals();
    return mesh;
}

// Distance from v to the line through the opposite edge of each incident face: moving v by less
// than this keeps every incident triangle the right way up.
double min_altitude(const Mesh& mesh, VertexHandle v)
{
    double best = std::numeric_limits<double>::max();
    for (auto h : mesh.voh_range(v))
    {
        if (mesh.is_boundary(h))
        {
            continue;
        }
        const Vec3d p = mesh.point(v);
        const Vec3d a = mesh.point(mesh.to_vertex_handle(h));
        const Vec3d b = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
        const Vec3d ab = b - a;
        const double length = ab.norm();
        if (length > 0.0)
        {
            best = std::min(best, OpenMesh::cross(p - a, ab).norm() / length);
        }
    }
    return best;
}

// Slides vertices inside their facet (or along their crease) so the triangulation is irregular
// while the surface stays exactly the truth. Corners, borders and plane/curve junctions stay put.
void jitter(Mesh& mesh, OpenMesh::FPropHandleT<int> polygon_of, const PolygonModel& model,
            double ratio, Random& random)
{
    if (ratio <= 0.0)
    {
        return;
    }
    for (auto v : mesh.vertices())
    {
        if (mesh.is_boundary(v))
        {
            continue;
        }
        std::vector<int> surfaces;
        std::vector<Vec3d> normals;
        for (auto f : mesh.vf_range(v))
        {
            const int s =
                model.polygons[static_cast<std::size_t>(mesh.property(polygon_of, f))].surface;
            // Area-weighted normal per surface: a sliver's own normal can point anywhere.
            auto fv = mesh.cfv_iter(f);
            const Vec3d a = mesh.point(*fv);
            const Vec3d b = mesh.point(*++fv);
            const Vec3d c = mesh.point(*++fv);
            const Vec3d weighted = OpenMesh::cross(b - a, c - a);
            const auto known = std::find(surfaces.begin(), surfaces.end(), s);
            if (known == surfaces.end())
            {
                surfaces.push_back(s);
                normals.push_back(weighted);
            }
            else
            {
                normals[static_cast<std::size_t>(known - surfaces.begin())] += weighted;
            }
        }
        bool usable = true;
        for (Vec3d& n : normals)
        {
            const double length = n.norm();
            usable = usable && length > 0.0 && std::isfinite(length);
            n = length > 0.0 ? n / length : n;
        }
        const double step = ratio * min_altitude(mesh, v) * random.uniform();
        const double angle = 2.0 * std::numbers::pi * random.uniform();
        Vec3d direction(0, 0, 0);
        if (!usable || !std::isfinite(step))
        {
            continue;
        }
        if (surfaces.size() == 1)
        {
            const Vec3d n = normals[0];
            Vec3d t1 = std::abs(n[0]) < 0.9 ? OpenMesh::cross(n, Vec3d(1, 0, 0))
                                            : OpenMesh::cross(n, Vec3d(0, 1, 0));
            t1.normalize();
            const Vec3d t2 = OpenMesh::cross(n, t1);
            direction = t1 * std::cos(angle) + t2 * std::sin(angle);
        }
        else if (surfaces.size() == 2 && !is_curved(model, surfaces[0]) &&
                 !is_curved(model, surfaces[1]))
        {
            direction = OpenMesh::cross(normals[0], normals[1]);
            const double length = direction.norm();
            if (length < 1e-6)
            {
                continue;
            }
            direction *= (angle < std::numbers::pi ? 1.0 : -1.0) / length;
        }
        else
        {
            continue;
        }
        Vec3d p = mesh.point(v) + direction * step;
        const int s = surfaces[0];
        if (surfaces.size() == 1 && is_curved(model, s))
        {
            p = project_onto(model.surfaces[static_cast<std::size_t>(s)], p);
        }
        mesh.set_point(v, p);
    }
    mesh.update_face_normals();
}

std::vector<Vec3d> vertex_normals(const Mesh& mesh)
{
    std::vector<Vec3d> normals(mesh.n_vertices(), Vec3d(0, 0, 0));
    for (auto f : mesh.faces())
    {
        // Unnormalised face normals weight each face by its area.
        auto fv = mesh.cfv_iter(f);
        const Vec3d a = mesh.point(*fv);
        const Vec3d b = mesh.point(*++fv);
        const Vec3d c = mesh.point(*++fv);
        const Vec3d n = OpenMesh::cross(b - a, c - a);
        for (auto v : mesh.fv_range(f))
        {
            normals[static_cast<std::size_t>(v.idx())] += n;
        }
    }
    return normals;
}

// A key for the corner hash: cell coordinates packed into one integer.
std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z)
{
    return (static_cast<std::uint64_t>(x) * 73856093ULL) ^
           (static_cast<std::uint64_t>(y) * 19349663ULL) ^
           (static_cast<std::uint64_t>(z) * 83492791ULL);
}

std::array<std::int64_t, 3> cell_of(const Vec3d& p, const Vec3d& low, double cell)
{
    return {static_cast<std::int64_t>(std::floor((p[0] - low[0]) / cell)),
            static_cast<std::int64_t>(std::floor((p[1] - low[1]) / cell)),
            static_cast<std::int64_t>(std::floor((p[2] - low[2]) / cell))};
}

}  // namespace

const char* to_string(Shape shape)
{
    switch (shape)
    {
        case Shape::plane:
            return "plane";
        case Shape::flat:
            return "flat";
        case Shape::gable:
            return "gable";
        case Shape::hip:
            return "hip";
        case Shape::l_shape:
            return "l_shape";
        case Shape::dormers:
            return "dormers";
        case Shape::tower:
            return "tower";
        case Shape::dome:
            return "dome";
        case Shape::block:
            return "block";
        case Shape::torus:
            return "torus";
        case Shape::faceted_torus:
            return "faceted_torus";
    }
    return "unknown";
}

bool shape_from_string(const std::string& name, Shape& shape)
{
    for (Shape s :
         {Shape::plane, Shape::flat, Shape::gable, Shape::hip, Shape::l_shape, Shape::dormers,
          Shape::tower, Shape::dome, Shape::block, Shape::torus, Shape::faceted_torus})
    {
        if (name == to_string(s))
        {
            shape = s;
            return true;
        }
    }
    return false;
}

PolygonModel shape_model(Shape shape)
{
    switch (shape)
    {
        case Shape::plane:
            return detail::make_plane_patch();
        case Shape::flat:
            return detail::make_flat_box();
        case Shape::gable:
            return detail::make_gable_house();
        case Shape::hip:
            return detail::make_hip_house();
        case Shape::l_shape:
            return detail::make_l_shape();
        case Shape::dormers:
            return detail::make_dormer_house();
        case Shape::tower:
            return detail::make_tower();
        case Shape::dome:
            return detail::make_dome();
        case Shape::block:
            return detail::make_block();
        case Shape::torus:
            return detail::make_torus();
        case Shape::faceted_torus:
            return detail::make_faceted_torus();
    }
    throw std::invalid_argument("unknown synthetic shape");
}

void make_conforming(PolygonModel& model, double relative_tolerance, double absolute_tolerance)
{
    std::vector<Vec3d> corners;
    for (const auto& polygon : model.polygons)
    {
        corners.insert(corners.end(), polygon.loop.begin(), polygon.loop.end());
    }
    if (corners.empty())
    {
        return;
    }
    std::sort(corners.begin(), corners.end(),
              [](const Vec3d& a, const Vec3d& b) {
                  return a[0] < b[0] ||
                         (a[0] == b[0] && (a[1] < b[1] || (a[1] == b[1] && a[2] < b[2])));
              });
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());

    // Corners hashed into cubic cells about as large as the model's typical corner spacing.
    Vec3d low = corners[0];
    Vec3d high = corners[0];
    for (const Vec3d& p : corners)
    {
        low.minimize(p);
        high.maximize(p);
    }
    const double diagonal = (high - low).norm();
    const double cell =
        std::max(diagonal / std::max(1.0, std::cbrt(static_cast<double>(corners.size()))), 1e-6);
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    for (std::size_t i = 0; i < corners.size(); ++i)
    {
        const auto c = cell_of(corners[i], low, cell);
        grid[cell_key(c[0], c[1], c[2])].push_back(static_cast<std::uint32_t>(i));
    }

    std::vector<std::uint32_t> candidates;
    for (auto& polygon : model.polygons)
    {
        std::vector<Vec3d> loop;
        const std::size_t n = polygon.loop.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const Vec3d& a = polygon.loop[i];
            const Vec3d& b = polygon.loop[(i + 1) % n];
            loop.push_back(a);
            const Vec3d ab = b - a;
            const double length2 = ab.sqrnorm();
            if (length2 == 0.0)
            {
                continue;
            }
            const double reach = std::max(absolute_tolerance,
                                          relative_tolerance * std::max(1.0, std::sqrt(length2)));
            Vec3d lo = a;
            Vec3d hi = a;
            lo.minimize(b);
            hi.maximize(b);
            const auto c0 = cell_of(lo - Vec3d(reach, reach, reach), low, cell);
            const auto c1 = cell_of(hi + Vec3d(reach, reach, reach), low, cell);
            candidates.clear();
            for (std::int64_t x = c0[0]; x <= c1[0]; ++x)
            {
                for (std::int64_t y = c0[1]; y <= c1[1]; ++y)
                {
                    for (std::int64_t z = c0[2]; z <= c1[2]; ++z)
                    {
                        const auto it = grid.find(cell_key(x, y, z));
                        if (it != grid.end())
                        {
                            candidates.insert(candidates.end(), it->second.begin(),
                                              it->second.end());
                        }
                    }
                }
            }
            // Hash collisions can list a corner twice; the same point is inserted once below.
            std::sort(candidates.begin(), candidates.end());
            candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
            std::vector<std::pair<double, Vec3d>> inside;
            for (const std::uint32_t index : candidates)
            {
                const Vec3d& p = corners[index];
                const double t = OpenMesh::dot(p - a, ab) / length2;
                if (t <= 1e-9 || t >= 1.0 - 1e-9)
                {
                    continue;
                }
                if ((a + ab * t - p).sqrnorm() < reach * reach)
                {
                    inside.emplace_back(t, p);
                }
            }
            std::sort(inside.begin(), inside.end(),
                      [](const auto& x, const auto& y)
                      {
                          return x.first < y.first ||
                                 (x.first == y.first && std::lexicographical_compare(
                                                            x.second.data(), x.second.data() + 3,
                                                            y.second.data(), y.second.data() + 3));
                      });
            for (std::size_t k = 0; k < inside.size(); ++k)
            {
                if (k == 0 || (inside[k].second - inside[k - 1].second).sqrnorm() > 0.0)
                {
                    loop.push_back(inside[k].second);
                }
            }
        }
        polygon.loop = std::move(loop);
    }
}

DenseModel densify_model(const PolygonModel& model, const DensifyOptions& options)
{
    DenseModel dense;
    dense.planes.resize(static_cast<std::size_t>(model.plane_count));
    if (model.planes.size() == dense.planes.size())
    {
        for (std::size_t p = 0; p < dense.planes.size(); ++p)
        {
            dense.planes[p].plane = model.planes[p];
        }
    }
    else
    {
        std::vector<bool> plane_set(dense.planes.size(), false);
        for (const auto& polygon : model.polygons)
        {
            const int plane = model.surface_plane[static_cast<std::size_t>(polygon.surface)];
            if (plane < 0 || plane_set[static_cast<std::size_t>(plane)])
            {
                continue;
            }
            TruthPlane& truth = dense.planes[static_cast<std::size_t>(plane)];
            truth.plane.normal = newell_normal(polygon.loop).normalized();
            truth.plane.d = -OpenMesh::dot(truth.plane.normal, polygon.loop[0]);
            plane_set[static_cast<std::size_t>(plane)] = true;
        }
    }

    const IndexedModel indexed = triangulate(model, options.weld_parts);
    dense.degenerate_triangles = indexed.degenerate;
    OpenMesh::FPropHandleT<int> polygon_of;
    dense.mesh = densify(indexed, model, options, polygon_of, dense.detached_triangles);
    Random jitter_random(options.seed);
    jitter(dense.mesh, polygon_of, model, options.jitter_ratio, jitter_random);

    dense.face_plane.resize(dense.mesh.n_faces());
    dense.face_part.resize(dense.mesh.n_faces());
    for (auto f : dense.mesh.faces())
    {
        const ModelPolygon& polygon =
            model.polygons[static_cast<std::size_t>(dense.mesh.property(polygon_of, f))];
        const int plane = model.surface_plane[static_cast<std::size_t>(polygon.surface)];
        dense.face_plane[static_cast<std::size_t>(f.idx())] = plane;
        dense.face_part[static_cast<std::size_t>(f.idx())] = polygon.part;
        if (plane >= 0)
        {
            dense.planes[static_cast<std::size_t>(plane)].area_m2 += dense.mesh.calc_face_area(f);
        }
    }
    dense.mesh.remove_property(polygon_of);
    dense.mean_edge_length_m = mean_edge_length(dense.mesh);
    return dense;
}

void add_normal_noise(Mesh& mesh, double sigma, std::uint64_t seed)
{
    if (sigma <= 0.0)
    {
        return;
    }
    Random random(seed);
    const std::vector<Vec3d> normals = vertex_normals(mesh);
    for (auto v : mesh.vertices())
    {
        const Vec3d& n = normals[static_cast<std::size_t>(v.idx())];
        const double length = n.norm();
        const double offset = sigma * random.gaussian();
        if (length > 0.0)
        {
            mesh.set_point(v, mesh.point(v) + n * (offset / length));
        }
    }
    mesh.update_face_normals();
}

void add_outliers(Mesh& mesh, std::size_t count, double offset, std::uint64_t seed)
{
    const std::size_t n = mesh.n_vertices();
    if (count == 0 || n == 0)
    {
        return;
    }
    count = std::min(count, n);
    // Partial Fisher-Yates: the first `count` entries become a seeded sample without repeats.
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        order[i] = static_cast<std::uint32_t>(i);
    }
    Random random(seed);
    for (std::size_t i = 0; i < count; ++i)
    {
        const std::size_t j = i + static_cast<std::size_t>(random.next() % (n - i));
        std::swap(order[i], order[j]);
    }
    const std::vector<Vec3d> normals = vertex_normals(mesh);
    for (std::size_t i = 0; i < count; ++i)
    {
        const VertexHandle v(static_cast<int>(order[i]));
        const Vec3d& normal = normals[order[i]];
        const double length = normal.norm();
        const double sign = random.uniform() < 0.5 ? -1.0 : 1.0;
        if (length > 0.0)
        {
            mesh.set_point(v, mesh.point(v) + normal * (sign * offset / length));
        }
    }
    mesh.update_face_normals();
}

BuildingSpec paper_torus_spec(std::uint64_t seed)
{
    BuildingSpec spec;
    spec.shape = Shape::faceted_torus;
    spec.noise_ratio = 0.3;
    spec.target_vertices = 2686;
    spec.seed = seed;
    return spec;
}

SyntheticBuilding make_building(const BuildingSpec& spec)
{
    assert(spec.edge_length_m > 0.0 && spec.noise_ratio >= 0.0);
    PolygonModel model = shape_model(spec.shape);
    make_conforming(model);
    DenseModel dense =
        densify_model(model, DensifyOptions{.edge_length_m = spec.edge_length_m,
                                            .jitter_ratio = spec.jitter_ratio,
                                            .seed = spec.seed * 2 + 1,
                                            .target_vertices = spec.target_vertices});
    SyntheticBuilding building;
    building.clean = std::move(dense.mesh);
    building.planes = std::move(dense.planes);
    building.face_plane = std::move(dense.face_plane);
    building.mean_edge_length_m = dense.mean_edge_length_m;
    building.noisy = building.clean;
    add_normal_noise(building.noisy, spec.noise_ratio * building.mean_edge_length_m,
                     spec.seed * 2 + 2);
    add_outliers(building.noisy, spec.outlier_count,
                 spec.outlier_offset_ratio * building.mean_edge_length_m, spec.seed * 2 + 3);
    return building;
}

}  // namespace citylod::synth
