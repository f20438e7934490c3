#include "citylod/synth/building.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <numbers>
#include <queue>
#include <stdexcept>

#include "citylod/core/polygon.h"

#include "coarse.h"
#include "random.h"

namespace citylod::synth
{
namespace
{

using detail::CoarseModel;

struct IndexedModel
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<int> triangle_surface;
};

CoarseModel coarse_model(Shape shape)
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
    }
    throw std::invalid_argument("unknown synthetic shape");
}

// Inserts every model vertex that lies inside a polygon edge into that edge, so polygons meet
// vertex-to-vertex (no T-junctions) wherever one polygon's corner touches another's side.
void make_conforming(CoarseModel& model)
{
    std::vector<Vec3d> corners;
    for (const auto& polygon : model.polygons)
    {
        corners.insert(corners.end(), polygon.loop.begin(), polygon.loop.end());
    }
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
            std::vector<std::pair<double, Vec3d>> inside;
            for (const Vec3d& p : corners)
            {
                const double t = OpenMesh::dot(p - a, ab) / length2;
                if (t <= 1e-9 || t >= 1.0 - 1e-9)
                {
                    continue;
                }
                if ((a + ab * t - p).sqrnorm() < 1e-18 * std::max(1.0, length2))
                {
                    inside.emplace_back(t, p);
                }
            }
            std::sort(inside.begin(), inside.end(),
                      [](const auto& x, const auto& y) { return x.first < y.first; });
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

IndexedModel triangulate(const CoarseModel& model)
{
    IndexedModel out;
    std::map<std::array<double, 3>, std::uint32_t> index_of;
    const auto vertex = [&](const Vec3d& p)
    {
        const std::array<double, 3> key{p[0], p[1], p[2]};
        auto [it, inserted] = index_of.emplace(key, static_cast<std::uint32_t>(out.points.size()));
        if (inserted)
        {
            out.points.push_back(p);
        }
        return it->second;
    };
    for (const auto& polygon : model.polygons)
    {
        for (const auto& t : triangulate_polygon(polygon.loop))
        {
            out.triangles.push_back({vertex(polygon.loop[t[0]]), vertex(polygon.loop[t[1]]),
                                     vertex(polygon.loop[t[2]])});
            out.triangle_surface.push_back(polygon.surface);
        }
    }
    return out;
}

// Builds the coarse mesh, then bisects the longest edge until every edge is at most the target
// length (Rivara's longest-edge bisection): adaptive, so a chimney does not force a fine ground,
// conforming, and with bounded angles. A midpoint on an edge of a curved patch goes onto its
// surface.
Mesh densify(const IndexedModel& model, const CoarseModel& coarse, double target_m,
             OpenMesh::FPropHandleT<int>& surface_of)
{
    Mesh mesh;
    mesh.add_property(surface_of);
    std::vector<VertexHandle> handles;
    handles.reserve(model.points.size());
    for (const Vec3d& p : model.points)
    {
        handles.push_back(mesh.add_vertex(p));
    }
    for (std::size_t t = 0; t < model.triangles.size(); ++t)
    {
        const auto& tri = model.triangles[t];
        const FaceHandle f = mesh.add_face(handles[tri[0]], handles[tri[1]], handles[tri[2]]);
        if (!f.is_valid())
        {
            throw std::logic_error("synthetic building is not manifold");
        }
        mesh.property(surface_of, f) = model.triangle_surface[t];
    }

    using Entry = std::pair<double, int>;  // (length, edge index); longest first, then lowest index
    const auto later = [](const Entry& a, const Entry& b)
    { return a.first < b.first || (a.first == b.first && a.second > b.second); };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> heap(later);
    const auto push = [&](EdgeHandle e)
    {
        const double length = mesh.calc_edge_length(e);
        if (length > target_m)
        {
            heap.emplace(length, e.idx());
        }
    };
    for (auto e : mesh.edges())
    {
        push(e);
    }
    while (!heap.empty())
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
                const int s = mesh.property(surface_of, f);
                if (coarse.surface_plane[static_cast<std::size_t>(s)] < 0)
                {
                    p = detail::project_onto(coarse.surfaces[static_cast<std::size_t>(s)], p);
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
void jitter(Mesh& mesh, OpenMesh::FPropHandleT<int> surface_of, const CoarseModel& coarse,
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
            const int s = mesh.property(surface_of, f);
            if (std::find(surfaces.begin(), surfaces.end(), s) == surfaces.end())
            {
                surfaces.push_back(s);
                normals.push_back(mesh.calc_face_normal(f));
            }
        }
        const double step = ratio * min_altitude(mesh, v) * random.uniform();
        const double angle = 2.0 * std::numbers::pi * random.uniform();
        Vec3d direction(0, 0, 0);
        if (surfaces.size() == 1)
        {
            const Vec3d n = normals[0];
            Vec3d t1 = std::abs(n[0]) < 0.9 ? OpenMesh::cross(n, Vec3d(1, 0, 0))
                                            : OpenMesh::cross(n, Vec3d(0, 1, 0));
            t1.normalize();
            const Vec3d t2 = OpenMesh::cross(n, t1);
            direction = t1 * std::cos(angle) + t2 * std::sin(angle);
        }
        else if (surfaces.size() == 2 &&
                 coarse.surface_plane[static_cast<std::size_t>(surfaces[0])] >= 0 &&
                 coarse.surface_plane[static_cast<std::size_t>(surfaces[1])] >= 0)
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
        if (surfaces.size() == 1 && coarse.surface_plane[static_cast<std::size_t>(s)] < 0)
        {
            p = detail::project_onto(coarse.surfaces[static_cast<std::size_t>(s)], p);
        }
        mesh.set_point(v, p);
    }
    mesh.update_face_normals();
}

void add_normal_noise(Mesh& mesh, double sigma, Random& random)
{
    if (sigma <= 0.0)
    {
        return;
    }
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
    for (auto v : mesh.vertices())
    {
        Vec3d n = normals[static_cast<std::size_t>(v.idx())];
        const double length = n.norm();
        const double offset = sigma * random.gaussian();
        if (length > 0.0)
        {
            mesh.set_point(v, mesh.point(v) + n * (offset / length));
        }
    }
    mesh.update_face_normals();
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
    }
    return "unknown";
}

bool shape_from_string(const std::string& name, Shape& shape)
{
    for (Shape s : {Shape::plane, Shape::flat, Shape::gable, Shape::hip, Shape::l_shape,
                    Shape::dormers, Shape::tower, Shape::dome, Shape::block, Shape::torus})
    {
        if (name == to_string(s))
        {
            shape = s;
            return true;
        }
    }
    return false;
}

SyntheticBuilding make_building(const BuildingSpec& spec)
{
    assert(spec.edge_length_m > 0.0 && spec.noise_ratio >= 0.0);
    CoarseModel coarse = coarse_model(spec.shape);
    make_conforming(coarse);

    SyntheticBuilding building;
    building.planes.resize(static_cast<std::size_t>(coarse.plane_count));
    std::vector<bool> plane_set(building.planes.size(), false);
    for (const auto& polygon : coarse.polygons)
    {
        const int plane = coarse.surface_plane[static_cast<std::size_t>(polygon.surface)];
        if (plane < 0)
        {
            continue;
        }
        const Vec3d newell = newell_normal(polygon.loop);
        TruthPlane& truth = building.planes[static_cast<std::size_t>(plane)];
        if (!plane_set[static_cast<std::size_t>(plane)])
        {
            truth.plane.normal = newell.normalized();
            truth.plane.d = -OpenMesh::dot(truth.plane.normal, polygon.loop[0]);
            plane_set[static_cast<std::size_t>(plane)] = true;
        }
    }

    const IndexedModel model = triangulate(coarse);
    OpenMesh::FPropHandleT<int> surface_of;
    building.clean = densify(model, coarse, spec.edge_length_m, surface_of);
    Random jitter_random(spec.seed * 2 + 1);
    jitter(building.clean, surface_of, coarse, spec.jitter_ratio, jitter_random);

    building.face_plane.resize(building.clean.n_faces());
    for (auto f : building.clean.faces())
    {
        const int plane =
            coarse.surface_plane[static_cast<std::size_t>(building.clean.property(surface_of, f))];
        building.face_plane[static_cast<std::size_t>(f.idx())] = plane;
        if (plane >= 0)
        {
            building.planes[static_cast<std::size_t>(plane)].area_m2 +=
                building.clean.calc_face_area(f);
        }
    }
    building.clean.remove_property(surface_of);
    building.mean_edge_length_m = mean_edge_length(building.clean);
    building.noisy = building.clean;
    Random noise_random(spec.seed * 2 + 2);
    add_normal_noise(building.noisy, spec.noise_ratio * building.mean_edge_length_m, noise_random);
    return building;
}

}  // namespace citylod::synth
