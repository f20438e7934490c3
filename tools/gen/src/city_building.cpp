// Buildings of a tiled city: synthetic shapes and CityJSON buildings, opened at the bottom, with
// their footprint outline, and the rigid moves that place them.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "citylod/core/polygon.h"

#include "city_model.h"
#include "geos_ops.h"

namespace citylod::gen::detail
{
namespace
{

bool faces_down(const std::vector<Vec3d>& loop)
{
    const Vec3d n = newell_normal(loop);
    const double length = n.norm();
    return length > 0.0 && n[2] / length < -0.999;
}

Ring2 to_2d(const Ring3& ring)
{
    Ring2 out;
    out.reserve(ring.size());
    for (const Vec3d& p : ring)
    {
        out.push_back({p[0], p[1]});
    }
    return out;
}

// Sutherland-Hodgman against the half-plane sign * (p[axis] - c) >= 0; the area of the clipped
// loop is right for concave loops too.
Ring2 clip_half_plane(const Ring2& ring, int axis, double c, double sign)
{
    Ring2 out;
    const std::size_t n = ring.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        const Point2& a = ring[i];
        const Point2& b = ring[(i + 1) % n];
        const double da = sign * (a[static_cast<std::size_t>(axis)] - c);
        const double db = sign * (b[static_cast<std::size_t>(axis)] - c);
        if (da >= 0.0)
        {
            out.push_back(a);
        }
        if ((da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0))
        {
            const double t = da / (da - db);
            out.push_back({a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t});
        }
    }
    return out;
}

// Replaces every polygon by its ear-clipping triangles. Done in the frame the model was made in,
// where collinear corners are exactly collinear: after a rotation or a large shift they are not,
// and the ear clipper would cut slivers of zero area from them.
void triangulate_in_place(synth::PolygonModel& model)
{
    std::vector<synth::ModelPolygon> triangles;
    for (const auto& polygon : model.polygons)
    {
        for (const auto& t : triangulate_polygon(polygon.loop))
        {
            const Vec3d& a = polygon.loop[t[0]];
            const Vec3d& b = polygon.loop[t[1]];
            const Vec3d& c = polygon.loop[t[2]];
            if (OpenMesh::cross(b - a, c - a).sqrnorm() > 0.0)
            {
                triangles.push_back({{a, b, c}, polygon.surface, polygon.part});
            }
        }
    }
    model.polygons = std::move(triangles);
}

// The boundary loops of an open model at its lowest level, counter-clockwise from above: walls
// run along their lower border counter-clockwise (outward normals), so chaining the border edges
// in the walls' direction gives the footprint.
Result<std::vector<Ring3>> bottom_loops(const synth::PolygonModel& model, const std::string& id)
{
    using Key = std::array<double, 3>;
    const auto key = [](const Vec3d& p) { return Key{p[0], p[1], p[2]}; };
    std::map<std::pair<Key, Key>, int> directed;
    double low = std::numeric_limits<double>::max();
    for (const auto& polygon : model.polygons)
    {
        const std::size_t n = polygon.loop.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            ++directed[{key(polygon.loop[i]), key(polygon.loop[(i + 1) % n])}];
            low = std::min(low, polygon.loop[i][2]);
        }
    }
    // Several border edges may leave one corner (two loops touching there): any pairing closes.
    std::multimap<Key, Key> next;
    for (const auto& [edge, count] : directed)
    {
        const bool bottom = edge.first[2] < low + 0.05 && edge.second[2] < low + 0.05;
        if (count == 1 && directed.find({edge.second, edge.first}) == directed.end() && bottom)
        {
            next.emplace(edge.first, edge.second);
        }
    }
    std::vector<Ring3> loops;
    while (!next.empty())
    {
        Ring3 ring;
        const Key start = next.begin()->first;
        Key at = start;
        while (true)
        {
            ring.emplace_back(at[0], at[1], at[2]);
            const auto it = next.find(at);
            if (it == next.end())
            {
                return Status::error(Errc::parse_error,
                                     "building " + id + ": its lower border does not close");
            }
            at = it->second;
            next.erase(it);
            if (at == start)
            {
                break;
            }
        }
        if (ring.size() >= 3)
        {
            loops.push_back(std::move(ring));
        }
    }
    if (loops.empty())
    {
        return Status::error(Errc::parse_error,
                             "building " + id + ": no ground surface and no open lower border");
    }
    return loops;
}

}  // namespace

void remove_polygons(synth::PolygonModel& model, const std::vector<bool>& drop)
{
    synth::PolygonModel out;
    std::vector<bool> used(model.surfaces.size(), false);
    for (std::size_t k = 0; k < model.polygons.size(); ++k)
    {
        if (!drop[k])
        {
            used[static_cast<std::size_t>(model.polygons[k].surface)] = true;
        }
    }
    std::vector<int> new_surface(model.surfaces.size(), -1);
    std::map<int, int> new_plane;
    for (std::size_t s = 0; s < model.surfaces.size(); ++s)
    {
        if (!used[s])
        {
            continue;
        }
        new_surface[s] = static_cast<int>(out.surfaces.size());
        out.surfaces.push_back(model.surfaces[s]);
        out.surface_edge_length.push_back(
            model.surface_edge_length.empty() ? 0.0 : model.surface_edge_length[s]);
        const int plane = model.surface_plane[s];
        if (plane < 0)
        {
            out.surface_plane.push_back(-1);
            continue;
        }
        const auto [it, inserted] = new_plane.emplace(plane, out.plane_count);
        if (inserted)
        {
            ++out.plane_count;
            if (!model.planes.empty())
            {
                out.planes.push_back(model.planes[static_cast<std::size_t>(plane)]);
            }
        }
        out.surface_plane.push_back(it->second);
    }
    for (std::size_t k = 0; k < model.polygons.size(); ++k)
    {
        if (!drop[k])
        {
            synth::ModelPolygon polygon = std::move(model.polygons[k]);
            polygon.surface = new_surface[static_cast<std::size_t>(polygon.surface)];
            out.polygons.push_back(std::move(polygon));
        }
    }
    model = std::move(out);
}

CityBuilding synthetic_building(synth::Shape shape)
{
    CityBuilding building;
    building.shape = synth::to_string(shape);
    building.model = synth::shape_model(shape);
    synth::make_conforming(building.model);
    double low = std::numeric_limits<double>::max();
    double high = std::numeric_limits<double>::lowest();
    for (const auto& polygon : building.model.polygons)
    {
        for (const Vec3d& p : polygon.loop)
        {
            low = std::min(low, p[2]);
            high = std::max(high, p[2]);
        }
    }
    std::vector<bool> drop(building.model.polygons.size(), false);
    for (std::size_t k = 0; k < building.model.polygons.size(); ++k)
    {
        const auto& loop = building.model.polygons[k].loop;
        const bool at_foot =
            std::all_of(loop.begin(), loop.end(), [&](const Vec3d& p) { return p[2] == low; });
        if (at_foot && faces_down(loop))
        {
            drop[k] = true;
            building.footprint.emplace_back(loop.rbegin(), loop.rend());
        }
    }
    remove_polygons(building.model, drop);
    triangulate_in_place(building.model);
    building.attributes = {{"shape", building.shape}, {"height_m", std::to_string(high - low)}};
    return building;
}

Result<CityBuilding> cityjson_building(const CityJsonBuilding& source, const Vec3d& model_origin,
                                       const Vec3d& frame_origin)
{
    CityBuilding building;
    building.id = source.id;
    building.shape = "cityjson";
    building.model = source.model;
    building.attributes = source.attributes;
    std::vector<bool> drop(building.model.polygons.size(), false);
    for (std::size_t k = 0; k < drop.size(); ++k)
    {
        drop[k] = source.polygon_semantic[k] == SurfaceSemantic::ground;
    }
    if (std::none_of(drop.begin(), drop.end(), [](bool d) { return d; }))
    {
        // No semantics: the downward faces at the foot of the building are its ground.
        double low = std::numeric_limits<double>::max();
        for (const auto& polygon : building.model.polygons)
        {
            for (const Vec3d& p : polygon.loop)
            {
                low = std::min(low, p[2]);
            }
        }
        for (std::size_t k = 0; k < drop.size(); ++k)
        {
            const auto& loop = building.model.polygons[k].loop;
            drop[k] =
                faces_down(loop) && std::all_of(loop.begin(), loop.end(),
                                                [&](const Vec3d& p) { return p[2] < low + 0.05; });
        }
    }
    std::vector<Ring3> ground;
    for (std::size_t k = 0; k < drop.size(); ++k)
    {
        if (drop[k])
        {
            const auto& loop = building.model.polygons[k].loop;
            ground.emplace_back(loop.rbegin(), loop.rend());
        }
    }
    if (ground.empty())
    {
        // An open bottom (3dfier's LoD1 solids have no floor): the footprint is the loop of the
        // walls' lower borders.
        synth::PolygonModel open = building.model;
        triangulate_in_place(open);
        auto loops = bottom_loops(open, source.id);
        if (!loops)
        {
            return loops.status;
        }
        building.footprint = std::move(*loops);
    }
    else if (ground.size() == 1)
    {
        building.footprint = ground;
    }
    else
    {
        std::vector<Ring2> flat;
        std::map<Point2, double> height;
        for (const Ring3& ring : ground)
        {
            flat.push_back(to_2d(ring));
            for (const Vec3d& p : ring)
            {
                height.emplace(Point2{p[0], p[1]}, p[2]);
            }
        }
        auto merged = union_outlines(flat, "building " + source.id);
        if (!merged)
        {
            return merged.status;
        }
        for (const Ring2& ring : *merged)
        {
            Ring3 outline;
            for (const Point2& p : ring)
            {
                const auto it = height.find(p);
                double z = 0.0;
                if (it != height.end())
                {
                    z = it->second;
                }
                else
                {
                    // A corner the union made: the height of the nearest ground corner.
                    double best = std::numeric_limits<double>::max();
                    for (const auto& [q, qz] : height)
                    {
                        const double d = std::hypot(q[0] - p[0], q[1] - p[1]);
                        if (d < best)
                        {
                            best = d;
                            z = qz;
                        }
                    }
                }
                outline.emplace_back(p[0], p[1], z);
            }
            building.footprint.push_back(std::move(outline));
        }
    }
    remove_polygons(building.model, drop);
    triangulate_in_place(building.model);
    // Into the city frame, everything by the same shift (equal points stay equal).
    const Vec3d shift = model_origin - frame_origin;
    for (auto& polygon : building.model.polygons)
    {
        for (Vec3d& p : polygon.loop)
        {
            p += shift;
        }
    }
    for (Ring3& ring : building.footprint)
    {
        for (Vec3d& p : ring)
        {
            p += shift;
        }
    }
    for (Plane& plane : building.model.planes)
    {
        plane.d -= OpenMesh::dot(plane.normal, shift);
    }
    return building;
}

void move_building(CityBuilding& building, const Vec3d& pivot, double yaw, const Vec3d& offset)
{
    // Quarter turns are exact, so axis-aligned walls stay axis-aligned.
    const bool quarter = yaw == 0.5 * std::numbers::pi;
    const double c = quarter ? 0.0 : std::cos(yaw);
    const double s = quarter ? 1.0 : std::sin(yaw);
    const auto move = [&](const Vec3d& p)
    {
        if (yaw == 0.0)
        {
            return p + offset;
        }
        const double x = p[0] - pivot[0];
        const double y = p[1] - pivot[1];
        return Vec3d(pivot[0] + c * x - s * y + offset[0], pivot[1] + s * x + c * y + offset[1],
                     p[2] + offset[2]);
    };
    for (auto& polygon : building.model.polygons)
    {
        for (Vec3d& p : polygon.loop)
        {
            p = move(p);
        }
    }
    for (Ring3& ring : building.footprint)
    {
        for (Vec3d& p : ring)
        {
            p = move(p);
        }
    }
    for (auto& surface : building.model.surfaces)
    {
        surface.centre = move(surface.centre);
    }
    for (Plane& plane : building.model.planes)
    {
        const Vec3d on_plane = move(plane.normal * -plane.d);
        if (yaw != 0.0)
        {
            plane.normal = Vec3d(c * plane.normal[0] - s * plane.normal[1],
                                 s * plane.normal[0] + c * plane.normal[1], plane.normal[2]);
        }
        plane.d = -OpenMesh::dot(plane.normal, on_plane);
    }
}

Vec3d footprint_centroid(const CityBuilding& building)
{
    double area = 0.0;
    double cx = 0.0;
    double cy = 0.0;
    for (const Ring3& ring : building.footprint)
    {
        const std::size_t n = ring.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const Vec3d& a = ring[i];
            const Vec3d& b = ring[(i + 1) % n];
            const double w = a[0] * b[1] - b[0] * a[1];
            area += w;
            cx += (a[0] + b[0]) * w;
            cy += (a[1] + b[1]) * w;
        }
    }
    if (area == 0.0)
    {
        return building.footprint.empty() ? Vec3d(0, 0, 0) : building.footprint[0][0];
    }
    return Vec3d(cx / (3.0 * area), cy / (3.0 * area), 0.0);
}

double footprint_radius(const CityBuilding& building, const Vec3d& centre)
{
    double radius = 0.0;
    for (const Ring3& ring : building.footprint)
    {
        for (const Vec3d& p : ring)
        {
            radius = std::max(radius, std::hypot(p[0] - centre[0], p[1] - centre[1]));
        }
    }
    return radius;
}

double footprint_area_in_quadrant(const CityBuilding& building, const Vec3d& corner, double sx,
                                  double sy)
{
    double area = 0.0;
    for (const Ring3& ring : building.footprint)
    {
        const Ring2 part =
            clip_half_plane(clip_half_plane(to_2d(ring), 0, corner[0], sx), 1, corner[1], sy);
        area += part.size() >= 3 ? std::abs(signed_area(part)) : 0.0;
    }
    return area;
}

}  // namespace citylod::gen::detail
