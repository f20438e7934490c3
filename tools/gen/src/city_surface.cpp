#include "city_surface.h"

#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "citylod/core/polygon.h"

#include "geos_ops.h"

namespace citylod::gen::detail
{
namespace
{

// Plane equations of a model whose planes are implicit (synthetic shapes): from the first polygon
// of each plane, as synth does.
std::vector<Plane> explicit_planes(const synth::PolygonModel& model)
{
    if (model.planes.size() == static_cast<std::size_t>(model.plane_count))
    {
        return model.planes;
    }
    std::vector<Plane> planes(static_cast<std::size_t>(model.plane_count));
    std::vector<bool> set(planes.size(), false);
    for (const auto& polygon : model.polygons)
    {
        const int plane = model.surface_plane[static_cast<std::size_t>(polygon.surface)];
        if (plane < 0 || set[static_cast<std::size_t>(plane)])
        {
            continue;
        }
        Plane& p = planes[static_cast<std::size_t>(plane)];
        p.normal = newell_normal(polygon.loop).normalized();
        p.d = -OpenMesh::dot(p.normal, polygon.loop[0]);
        set[static_cast<std::size_t>(plane)] = true;
    }
    return planes;
}

// Terrain height at \p p: inverse squared distance weighting of the footprint corners.
double terrain_height(const std::vector<Vec3d>& corners, double x, double y)
{
    double weight = 0.0;
    double sum = 0.0;
    for (const Vec3d& c : corners)
    {
        const double d2 = (c[0] - x) * (c[0] - x) + (c[1] - y) * (c[1] - y);
        const double w = 1.0 / std::max(d2, 1e-6);
        weight += w;
        sum += w * c[2];
    }
    return weight > 0.0 ? sum / weight : 0.0;
}

}  // namespace

Result<CitySurface> assemble_city(const std::vector<CityBuilding>& buildings, const Extent& extent,
                                  const TiledCitySpec& spec)
{
    CitySurface city;
    synth::PolygonModel& model = city.model;
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        const synth::PolygonModel& part = buildings[b].model;
        const int surface_offset = static_cast<int>(model.surfaces.size());
        city.plane_begin.push_back(model.plane_count);
        city.plane_count.push_back(part.plane_count);
        for (std::size_t s = 0; s < part.surfaces.size(); ++s)
        {
            model.surfaces.push_back(part.surfaces[s]);
            const int plane = part.surface_plane[s];
            model.surface_plane.push_back(plane < 0 ? -1 : plane + model.plane_count);
            model.surface_edge_length.push_back(
                part.surface_edge_length.empty() ? 0.0 : part.surface_edge_length[s]);
        }
        for (const Plane& plane : explicit_planes(part))
        {
            model.planes.push_back(plane);
        }
        model.plane_count += part.plane_count;
        for (const auto& polygon : part.polygons)
        {
            model.polygons.push_back(
                {polygon.loop, polygon.surface + surface_offset, static_cast<int>(b)});
        }
    }

    // Ground: the extent with a hole at every footprint ring.
    std::vector<Ring2> rings{{{extent[0], extent[1]},
                              {extent[2], extent[1]},
                              {extent[2], extent[3]},
                              {extent[0], extent[3]}}};
    std::vector<Vec3d> points3;
    std::vector<Vec3d> corners;
    bool flat = true;
    double ground_z = 0.0;
    bool first = true;
    for (const CityBuilding& building : buildings)
    {
        for (const Ring3& ring : building.footprint)
        {
            Ring2 flat_ring;
            for (const Vec3d& p : ring)
            {
                flat_ring.push_back({p[0], p[1]});
                corners.push_back(p);
                if (first)
                {
                    ground_z = p[2];
                    first = false;
                }
                flat = flat && p[2] == ground_z;
            }
            rings.push_back(std::move(flat_ring));
        }
    }
    for (std::size_t k = 0; k < 4; ++k)
    {
        const Point2& p = rings[0][k];
        points3.emplace_back(p[0], p[1], flat ? ground_z : terrain_height(corners, p[0], p[1]));
    }
    points3.insert(points3.end(), corners.begin(), corners.end());
    // Touching or overlapping footprints (row houses) make the holes invalid: the ground is then
    // the extent minus their union, its corners the footprints' own except where the union made
    // new ones (those take the nearest footprint height).
    std::vector<std::array<std::uint32_t, 3>> triangles;
    if (polygon_is_valid(rings))
    {
        auto direct = constrained_triangulation(rings, "city ground");
        if (!direct)
        {
            return Status::error(Errc::bad_params, "buildings: " + direct.status.detail);
        }
        triangles = std::move(*direct);
    }
    else
    {
        const std::vector<Ring2> holes(rings.begin() + 1, rings.end());
        auto pieces = triangulate_difference(rings[0], holes, "city ground");
        if (!pieces)
        {
            return Status::error(Errc::bad_params, "buildings: " + pieces.status.detail);
        }
        std::map<Point2, std::uint32_t> index_of;
        for (std::size_t k = 0; k < points3.size(); ++k)
        {
            index_of.emplace(Point2{points3[k][0], points3[k][1]}, static_cast<std::uint32_t>(k));
        }
        for (const auto& piece : *pieces)
        {
            std::array<std::uint32_t, 3> tri{};
            for (std::size_t k = 0; k < 3; ++k)
            {
                const Point2& p = piece[k];
                const auto it = index_of.find(p);
                if (it != index_of.end())
                {
                    tri[k] = it->second;
                    continue;
                }
                double z = ground_z;
                double best = std::numeric_limits<double>::max();
                for (const Vec3d& c : corners)
                {
                    const double d = std::hypot(c[0] - p[0], c[1] - p[1]);
                    if (d < best)
                    {
                        best = d;
                        z = c[2];
                    }
                }
                tri[k] = static_cast<std::uint32_t>(points3.size());
                index_of.emplace(p, tri[k]);
                points3.emplace_back(p[0], p[1], z);
            }
            triangles.push_back(tri);
        }
    }
    const double ground_edge =
        spec.ground_edge_length_m > 0.0 ? spec.ground_edge_length_m : spec.edge_length_m;
    const Vec3d up(0.0, 0.0, 1.0);
    int ground_surface = -1;
    if (flat)
    {
        ground_surface = model.add_plane();
        city.ground_plane = model.plane_count - 1;
        model.planes.push_back(Plane{up, -ground_z});
        model.surface_edge_length.back() = ground_edge;
    }
    for (const auto& t : triangles)
    {
        int surface = ground_surface;
        if (!flat)
        {
            surface = model.add_unlabelled_plane();
            model.surface_edge_length.back() = ground_edge;
        }
        model.add({points3[t[0]], points3[t[1]], points3[t[2]]}, surface, up, -1);
    }
    return city;
}

}  // namespace citylod::gen::detail
