// CityJSON buildings as exact polygon models with truth planes.

#include "citylod/gen/cityjson.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "citylod/core/polygon.h"

#include "geos_ops.h"
#include "snap.h"

namespace citylod::gen
{
namespace
{

using nlohmann::json;

struct RawSurface
{
    std::vector<std::vector<std::uint32_t>> rings;  // CityJSON vertex indices
    SurfaceSemantic semantic = SurfaceSemantic::none;
};

struct ParseError
{
    std::string detail;
};

SurfaceSemantic semantic_of(const std::string& type)
{
    if (type == "RoofSurface")
    {
        return SurfaceSemantic::roof;
    }
    if (type == "WallSurface")
    {
        return SurfaceSemantic::wall;
    }
    if (type == "GroundSurface")
    {
        return SurfaceSemantic::ground;
    }
    return SurfaceSemantic::other;
}

double lod_value(const json& lod)
{
    if (lod.is_number())
    {
        return lod.get<double>();
    }
    if (lod.is_string())
    {
        try
        {
            return std::stod(lod.get<std::string>());
        }
        catch (const std::exception&)
        {
            return -1.0;
        }
    }
    return -1.0;
}

std::string lod_text(const json& lod)
{
    return lod.is_string() ? lod.get<std::string>() : lod.dump();
}

// The semantic value of a surface: `values` nests like the boundaries down to the surface level.
SurfaceSemantic semantic_at(const json& geometry, const std::vector<std::size_t>& path)
{
    const auto semantics = geometry.find("semantics");
    if (semantics == geometry.end() || !semantics->is_object())
    {
        return SurfaceSemantic::none;
    }
    const auto surfaces = semantics->find("surfaces");
    const auto values = semantics->find("values");
    if (surfaces == semantics->end() || values == semantics->end() || !surfaces->is_array())
    {
        return SurfaceSemantic::none;
    }
    const json* node = &*values;
    for (const std::size_t index : path)
    {
        if (!node->is_array() || index >= node->size())
        {
            return SurfaceSemantic::none;
        }
        node = &(*node)[index];
    }
    if (!node->is_number_unsigned() && !node->is_number_integer())
    {
        return SurfaceSemantic::none;
    }
    const auto which = node->get<std::int64_t>();
    if (which < 0 || static_cast<std::size_t>(which) >= surfaces->size())
    {
        return SurfaceSemantic::none;
    }
    const json& surface = (*surfaces)[static_cast<std::size_t>(which)];
    const auto type = surface.find("type");
    return type != surface.end() && type->is_string() ? semantic_of(type->get<std::string>())
                                                      : SurfaceSemantic::other;
}

void read_surface(const json& surface, const json& geometry, std::vector<std::size_t> path,
                  std::size_t vertex_count, const std::string& where, std::vector<RawSurface>& out)
{
    if (!surface.is_array())
    {
        throw ParseError{where + ": a surface is not an array of rings"};
    }
    RawSurface raw;
    for (const json& ring : surface)
    {
        if (!ring.is_array())
        {
            throw ParseError{where + ": a ring is not an array of vertex indices"};
        }
        std::vector<std::uint32_t> indices;
        for (const json& index : ring)
        {
            if (!index.is_number_unsigned() || index.get<std::uint64_t>() >= vertex_count)
            {
                throw ParseError{where + ": vertex index " + index.dump() + " out of range (" +
                                 std::to_string(vertex_count) + " vertices)"};
            }
            indices.push_back(static_cast<std::uint32_t>(index.get<std::uint64_t>()));
        }
        raw.rings.push_back(std::move(indices));
    }
    raw.semantic = semantic_at(geometry, path);
    out.push_back(std::move(raw));
}

void read_geometry(const json& geometry, std::size_t vertex_count, const std::string& where,
                   std::vector<RawSurface>& out)
{
    const std::string type = geometry.value("type", "");
    const json& boundaries = geometry.at("boundaries");
    const auto surfaces_of = [&](const json& list, std::vector<std::size_t> prefix)
    {
        for (std::size_t s = 0; s < list.size(); ++s)
        {
            std::vector<std::size_t> path = prefix;
            path.push_back(s);
            read_surface(list[s], geometry, path, vertex_count, where, out);
        }
    };
    if (type == "MultiSurface" || type == "CompositeSurface")
    {
        surfaces_of(boundaries, {});
    }
    else if (type == "Solid")
    {
        for (std::size_t shell = 0; shell < boundaries.size(); ++shell)
        {
            surfaces_of(boundaries[shell], {shell});
        }
    }
    else if (type == "MultiSolid" || type == "CompositeSolid")
    {
        for (std::size_t solid = 0; solid < boundaries.size(); ++solid)
        {
            for (std::size_t shell = 0; shell < boundaries[solid].size(); ++shell)
            {
                surfaces_of(boundaries[solid][shell], {solid, shell});
            }
        }
    }
}

bool supported_geometry(const json& geometry)
{
    const std::string type = geometry.value("type", "");
    return type == "MultiSurface" || type == "CompositeSurface" || type == "Solid" ||
           type == "MultiSolid" || type == "CompositeSolid";
}

std::string crs_of(const json& root)
{
    const auto metadata = root.find("metadata");
    if (metadata == root.end() || !metadata->is_object())
    {
        return {};
    }
    const auto system = metadata->find("referenceSystem");
    if (system == metadata->end() || !system->is_string())
    {
        return {};
    }
    // "https://www.opengis.net/def/crs/EPSG/0/7415" or "urn:ogc:def:crs:EPSG::7415".
    const std::string text = system->get<std::string>();
    const auto epsg = text.find("EPSG");
    if (epsg == std::string::npos)
    {
        return text;
    }
    const auto digits = text.find_last_not_of("0123456789");
    return digits + 1 < text.size() ? "EPSG:" + text.substr(digits + 1) : text;
}

std::string scalar_text(const json& value)
{
    if (value.is_string())
    {
        return value.get<std::string>();
    }
    return value.dump();
}

// Union-find over surfaces.
struct Groups
{
    std::vector<std::size_t> parent;
    explicit Groups(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0U); }
    std::size_t find(std::size_t x)
    {
        while (parent[x] != x)
        {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    void join(std::size_t a, std::size_t b)
    {
        a = find(a);
        b = find(b);
        if (a != b)
        {
            parent[std::max(a, b)] = std::min(a, b);
        }
    }
};

struct Surface
{
    std::vector<std::vector<std::uint32_t>> rings;  // canonical vertex ids
    SurfaceSemantic semantic = SurfaceSemantic::none;
    Vec3d newell{0, 0, 0};  // of the outer ring, minus the holes' (twice the area, outward)
    Vec3d centroid{0, 0, 0};
};

double distance_to(const Plane& plane, const std::vector<Vec3d>& points,
                   const std::vector<std::uint32_t>& ring)
{
    double worst = 0.0;
    for (const std::uint32_t v : ring)
    {
        worst = std::max(worst, std::abs(plane.signed_distance(points[v])));
    }
    return worst;
}

Plane plane_of(const Surface& surface)
{
    Plane plane;
    plane.normal = surface.newell.normalized();
    plane.d = -OpenMesh::dot(plane.normal, surface.centroid);
    return plane;
}

std::vector<Vec3d> ring_points(const std::vector<Vec3d>& points,
                               const std::vector<std::uint32_t>& ring)
{
    std::vector<Vec3d> out;
    out.reserve(ring.size());
    for (const std::uint32_t v : ring)
    {
        out.push_back(points[v]);
    }
    return out;
}

// Builds the exact model of one building from its surfaces (positions relative to the origin).
CityJsonBuilding build_model(const std::string& id, std::vector<RawSurface> raw,
                             const std::vector<Vec3d>& world, const Vec3d& origin,
                             const CityJsonOptions& options)
{
    CityJsonBuilding building;
    building.id = id;
    building.surfaces = raw.size();

    // Canonical vertices: equal positions are one vertex.
    std::map<std::array<double, 3>, std::uint32_t> canonical;
    std::vector<Vec3d> points;
    std::map<std::uint32_t, std::uint32_t> id_of;
    const auto canonical_id = [&](std::uint32_t index)
    {
        const auto known = id_of.find(index);
        if (known != id_of.end())
        {
            return known->second;
        }
        const Vec3d p = world[index] - origin;
        const auto [it, inserted] = canonical.emplace(std::array<double, 3>{p[0], p[1], p[2]},
                                                      static_cast<std::uint32_t>(points.size()));
        if (inserted)
        {
            points.push_back(p);
        }
        id_of.emplace(index, it->second);
        return it->second;
    };

    // Clean rings, then close T-junctions with synth's conforming step on every ring.
    synth::PolygonModel rings_model;
    std::vector<std::pair<std::size_t, std::size_t>> ring_owner;  // (surface, ring)
    std::vector<SurfaceSemantic> semantics;
    std::vector<std::size_t> ring_count;
    for (RawSurface& surface : raw)
    {
        std::size_t kept = 0;
        for (std::size_t r = 0; r < surface.rings.size(); ++r)
        {
            std::vector<std::uint32_t> ring;
            for (const std::uint32_t index : surface.rings[r])
            {
                const std::uint32_t v = canonical_id(index);
                if (ring.empty() || ring.back() != v)
                {
                    ring.push_back(v);
                }
            }
            while (ring.size() > 1 && ring.front() == ring.back())
            {
                ring.pop_back();
            }
            if (ring.size() < 3)
            {
                if (r == 0)
                {
                    break;  // no outer ring: the surface is dropped
                }
                continue;
            }
            if (rings_model.surfaces.empty())
            {
                rings_model.add_unlabelled_plane();
            }
            rings_model.polygons.push_back({ring_points(points, ring), 0, 0});
            ring_owner.emplace_back(semantics.size(), kept++);
        }
        if (kept == 0)
        {
            ++building.surfaces_dropped;
            continue;
        }
        semantics.push_back(surface.semantic);
        ring_count.push_back(kept);
    }
    synth::make_conforming(rings_model, 0.0, options.conforming_tolerance_m);

    std::vector<Surface> surfaces(semantics.size());
    for (std::size_t k = 0; k < rings_model.polygons.size(); ++k)
    {
        std::vector<std::uint32_t> ring;
        for (const Vec3d& p : rings_model.polygons[k].loop)
        {
            ring.push_back(canonical.at({p[0], p[1], p[2]}));
        }
        surfaces[ring_owner[k].first].rings.push_back(std::move(ring));
    }
    std::vector<Surface> kept_surfaces;
    std::vector<SurfaceSemantic> kept_semantics;
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        Surface& surface = surfaces[s];
        surface.semantic = semantics[s];
        const std::vector<Vec3d> outer = ring_points(points, surface.rings[0]);
        surface.newell = newell_normal(outer);
        for (std::size_t r = 1; r < surface.rings.size(); ++r)
        {
            const Vec3d hole = newell_normal(ring_points(points, surface.rings[r]));
            // A hole counts against the area whichever way it is written.
            surface.newell -= OpenMesh::dot(hole, surface.newell) >= 0.0 ? hole : -hole;
        }
        Vec3d sum(0, 0, 0);
        for (const Vec3d& p : outer)
        {
            sum += p;
        }
        surface.centroid = sum / static_cast<double>(outer.size());
        if (surface.newell.norm() < 1e-12)
        {
            ++building.surfaces_dropped;
            continue;
        }
        kept_surfaces.push_back(std::move(surface));
    }
    surfaces = std::move(kept_surfaces);

    // Adjacent coplanar surfaces form one truth plane.
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_surfaces;
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        for (const auto& ring : surfaces[s].rings)
        {
            for (std::size_t i = 0; i < ring.size(); ++i)
            {
                edge_surfaces[std::minmax(ring[i], ring[(i + 1) % ring.size()])].push_back(s);
            }
        }
    }
    const double cos_angle = std::cos(options.coplanar_angle_deg * std::acos(-1.0) / 180.0);
    Groups groups(surfaces.size());
    for (const auto& [edge, list] : edge_surfaces)
    {
        for (std::size_t i = 0; i < list.size(); ++i)
        {
            for (std::size_t j = i + 1; j < list.size(); ++j)
            {
                const Surface& a = surfaces[list[i]];
                const Surface& b = surfaces[list[j]];
                if (groups.find(list[i]) == groups.find(list[j]) ||
                    OpenMesh::dot(a.newell.normalized(), b.newell.normalized()) < cos_angle)
                {
                    continue;
                }
                const Plane pa = plane_of(a);
                const Plane pb = plane_of(b);
                bool close = true;
                for (const auto& ring : a.rings)
                {
                    close = close && distance_to(pb, points, ring) <= options.coplanar_distance_m;
                }
                for (const auto& ring : b.rings)
                {
                    close = close && distance_to(pa, points, ring) <= options.coplanar_distance_m;
                }
                if (close)
                {
                    groups.join(list[i], list[j]);
                }
            }
        }
    }
    std::map<std::size_t, int> plane_of_root;
    std::vector<int> surface_plane(surfaces.size());
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        const auto [it, inserted] =
            plane_of_root.emplace(groups.find(s), static_cast<int>(plane_of_root.size()));
        surface_plane[s] = it->second;
    }
    // Area-weighted fit: Newell vectors are twice the area along the normal.
    std::vector<Vec3d> normal_sum(plane_of_root.size(), Vec3d(0, 0, 0));
    std::vector<Vec3d> centroid_sum(plane_of_root.size(), Vec3d(0, 0, 0));
    std::vector<double> weight(plane_of_root.size(), 0.0);
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        const auto p = static_cast<std::size_t>(surface_plane[s]);
        const double area = surfaces[s].newell.norm();
        normal_sum[p] += surfaces[s].newell;
        centroid_sum[p] += surfaces[s].centroid * area;
        weight[p] += area;
    }
    std::vector<Plane> planes(plane_of_root.size());
    for (std::size_t p = 0; p < planes.size(); ++p)
    {
        planes[p].normal = normal_sum[p].normalized();
        planes[p].d = -OpenMesh::dot(planes[p].normal, centroid_sum[p] / weight[p]);
    }

    // Every vertex onto the planes of its surfaces.
    std::vector<std::set<int>> vertex_planes(points.size());
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        for (const auto& ring : surfaces[s].rings)
        {
            for (const std::uint32_t v : ring)
            {
                vertex_planes[v].insert(surface_plane[s]);
            }
        }
    }
    std::vector<Vec3d> snapped = points;
    for (std::size_t v = 0; v < points.size(); ++v)
    {
        std::vector<Plane> own;
        for (const int p : vertex_planes[v])
        {
            own.push_back(planes[static_cast<std::size_t>(p)]);
        }
        snapped[v] = detail::snap_to_planes(points[v], own, options.max_snap_m);
        building.max_snap_move_m =
            std::max(building.max_snap_move_m, (snapped[v] - points[v]).norm());
        for (const Plane& plane : own)
        {
            building.max_plane_residual_m = std::max(building.max_plane_residual_m,
                                                     std::abs(plane.signed_distance(snapped[v])));
        }
    }

    // The model: one planar surface per truth plane; holes by constrained Delaunay.
    synth::PolygonModel& model = building.model;
    for (std::size_t p = 0; p < planes.size(); ++p)
    {
        model.add_plane();
    }
    model.planes = planes;
    for (std::size_t s = 0; s < surfaces.size(); ++s)
    {
        const Surface& surface = surfaces[s];
        const int plane = surface_plane[s];
        const Vec3d& n = planes[static_cast<std::size_t>(plane)].normal;
        if (surface.rings.size() == 1)
        {
            model.add(ring_points(snapped, surface.rings[0]), plane, n);
            building.polygon_semantic.push_back(surface.semantic);
            continue;
        }
        ++building.surfaces_with_holes;
        Vec3d u = std::abs(n[0]) < 0.9 ? OpenMesh::cross(n, Vec3d(1, 0, 0))
                                       : OpenMesh::cross(n, Vec3d(0, 1, 0));
        u.normalize();
        const Vec3d w = OpenMesh::cross(n, u);
        std::vector<detail::Ring2> flat;
        std::vector<Vec3d> all;
        for (const auto& ring : surface.rings)
        {
            detail::Ring2 r;
            for (const std::uint32_t v : ring)
            {
                r.push_back({OpenMesh::dot(snapped[v], u), OpenMesh::dot(snapped[v], w)});
                all.push_back(snapped[v]);
            }
            flat.push_back(std::move(r));
        }
        auto triangles = detail::constrained_triangulation(flat, "building " + id);
        if (!triangles)
        {
            // Not a valid polygon with holes: keep the outer ring, so no area goes missing.
            model.add(ring_points(snapped, surface.rings[0]), plane, n);
            building.polygon_semantic.push_back(surface.semantic);
            continue;
        }
        for (const auto& t : *triangles)
        {
            model.add({all[t[0]], all[t[1]], all[t[2]]}, plane, n);
            building.polygon_semantic.push_back(surface.semantic);
        }
    }
    return building;
}

}  // namespace

Status validate(const CityJsonOptions& options)
{
    if (!(options.coplanar_angle_deg >= 0.0 && options.coplanar_angle_deg < 45.0))
    {
        return Status::error(Errc::bad_params, "coplanar_angle_deg: must be in [0, 45)");
    }
    if (!(options.coplanar_distance_m >= 0.0) || !(options.conforming_tolerance_m >= 0.0) ||
        !(options.max_snap_m >= 0.0))
    {
        return Status::error(Errc::bad_params, "tolerances: must be >= 0");
    }
    return Status::success();
}

Result<CityJsonModel> read_cityjson(const std::filesystem::path& path,
                                    const CityJsonOptions& options)
{
    if (const Status valid = validate(options); !valid)
    {
        return valid;
    }
    const std::string where = path.string();
    std::ifstream file(path, std::ios::binary);
    if (!file || std::filesystem::is_directory(path))
    {
        return Status::error(Errc::io_error, where + ": cannot open");
    }
    json root;
    try
    {
        root = json::parse(file);
    }
    catch (const json::exception& error)
    {
        return Status::error(Errc::parse_error, where + ": not JSON (" + error.what() + ")");
    }
    try
    {
        if (!root.is_object() || root.value("type", "") != "CityJSON")
        {
            return Status::error(Errc::parse_error,
                                 where + ": not CityJSON (no \"type\": \"CityJSON\")");
        }
        CityJsonModel model;
        model.version = root.value("version", "");
        if (model.version.rfind("1.", 0) != 0 && model.version.rfind("2.", 0) != 0)
        {
            return Status::error(Errc::parse_error,
                                 where + ": unsupported CityJSON version '" + model.version + "'");
        }
        model.crs = crs_of(root);
        std::array<double, 3> scale{1.0, 1.0, 1.0};
        std::array<double, 3> translate{0.0, 0.0, 0.0};
        if (const auto transform = root.find("transform"); transform != root.end())
        {
            scale = transform->at("scale").get<std::array<double, 3>>();
            translate = transform->at("translate").get<std::array<double, 3>>();
        }
        const json& vertices = root.at("vertices");
        std::vector<Vec3d> world;
        world.reserve(vertices.size());
        for (std::size_t i = 0; i < vertices.size(); ++i)
        {
            const json& v = vertices[i];
            if (!v.is_array() || v.size() != 3)
            {
                return Status::error(Errc::parse_error, where + ": /vertices/" + std::to_string(i) +
                                                            ": not an [x, y, z] triple");
            }
            world.emplace_back(v[0].get<double>() * scale[0] + translate[0],
                               v[1].get<double>() * scale[1] + translate[1],
                               v[2].get<double>() * scale[2] + translate[2]);
        }
        const json& objects = root.at("CityObjects");

        std::vector<std::string> ids;
        if (!options.building_ids.empty())
        {
            for (const std::string& id : options.building_ids)
            {
                const auto it = objects.find(id);
                if (it == objects.end() || it->value("type", "").rfind("Building", 0) != 0)
                {
                    return Status::error(Errc::bad_params,
                                         where + ": no building with id '" + id + "'");
                }
                ids.push_back(id);
            }
            std::sort(ids.begin(), ids.end());
        }
        else
        {
            for (const auto& [id, object] : objects.items())
            {
                const auto parents = object.find("parents");
                if (object.value("type", "") == "Building" &&
                    (parents == object.end() || parents->empty()))
                {
                    ids.push_back(id);
                }
            }
            std::sort(ids.begin(), ids.end());
        }
        if (options.max_buildings > 0 && ids.size() > options.max_buildings)
        {
            ids.resize(options.max_buildings);
        }

        struct Selected
        {
            std::string id;
            std::vector<RawSurface> surfaces;
            std::string lod;
            std::vector<std::pair<std::string, std::string>> attributes;
        };
        std::vector<Selected> selected;
        Vec3d low(std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max());
        Vec3d high = -low;
        for (const std::string& id : ids)
        {
            Selected building{id, {}, {}, {}};
            std::vector<std::string> stack{id};
            std::set<std::string> seen;
            double best_lod = -1.0;
            while (!stack.empty())
            {
                const std::string current = stack.back();
                stack.pop_back();
                if (!seen.insert(current).second || objects.find(current) == objects.end())
                {
                    continue;
                }
                const json& object = objects.at(current);
                if (const auto children = object.find("children"); children != object.end())
                {
                    for (auto child = children->rbegin(); child != children->rend(); ++child)
                    {
                        stack.push_back(child->get<std::string>());
                    }
                }
                const auto geometries = object.find("geometry");
                if (geometries == object.end())
                {
                    continue;
                }
                const json* finest = nullptr;
                double finest_lod = -1.0;
                for (const json& geometry : *geometries)
                {
                    const double lod = lod_value(geometry.value("lod", json()));
                    if (supported_geometry(geometry) && lod > finest_lod)
                    {
                        finest = &geometry;
                        finest_lod = lod;
                    }
                }
                if (finest == nullptr)
                {
                    continue;
                }
                read_geometry(*finest, world.size(),
                              where + ": /CityObjects/" + current + "/geometry", building.surfaces);
                if (finest_lod > best_lod)
                {
                    best_lod = finest_lod;
                    building.lod = lod_text(finest->at("lod"));
                }
            }
            if (const auto attributes = objects.at(id).find("attributes");
                attributes != objects.at(id).end() && attributes->is_object())
            {
                for (const auto& [name, value] : attributes->items())
                {
                    if (value.is_primitive() && !value.is_null())
                    {
                        building.attributes.emplace_back(name, scalar_text(value));
                    }
                }
            }
            if (building.surfaces.empty())
            {
                continue;  // a building without supported geometry: nothing to model
            }
            for (const RawSurface& surface : building.surfaces)
            {
                for (const auto& ring : surface.rings)
                {
                    for (const std::uint32_t v : ring)
                    {
                        low.minimize(world[v]);
                        high.maximize(world[v]);
                    }
                }
            }
            selected.push_back(std::move(building));
        }
        if (selected.empty())
        {
            return Status::error(Errc::parse_error,
                                 where + ": no building with a surface geometry");
        }
        const Vec3d centre = (low + high) * 0.5;
        model.origin = Vec3d(std::round(centre[0]), std::round(centre[1]), std::round(centre[2]));
        for (Selected& building : selected)
        {
            CityJsonBuilding built = build_model(building.id, std::move(building.surfaces), world,
                                                 model.origin, options);
            built.lod = building.lod;
            built.attributes = std::move(building.attributes);
            if (!built.model.polygons.empty())
            {
                model.buildings.push_back(std::move(built));
            }
        }
        return model;
    }
    catch (const ParseError& error)
    {
        return Status::error(Errc::parse_error, error.detail);
    }
    catch (const json::exception& error)
    {
        return Status::error(Errc::parse_error,
                             where + ": malformed CityJSON (" + std::string(error.what()) + ")");
    }
}

synth::SyntheticBuilding densify_buildings(const CityJsonModel& model,
                                           const synth::BuildingSpec& spec)
{
    synth::PolygonModel all;
    for (std::size_t b = 0; b < model.buildings.size(); ++b)
    {
        const synth::PolygonModel& part = model.buildings[b].model;
        const int surface_offset = static_cast<int>(all.surfaces.size());
        for (std::size_t s = 0; s < part.surfaces.size(); ++s)
        {
            all.surfaces.push_back(part.surfaces[s]);
            const int plane = part.surface_plane[s];
            all.surface_plane.push_back(plane < 0 ? -1 : plane + all.plane_count);
            all.surface_edge_length.push_back(0.0);
        }
        all.planes.insert(all.planes.end(), part.planes.begin(), part.planes.end());
        all.plane_count += part.plane_count;
        for (const auto& polygon : part.polygons)
        {
            all.polygons.push_back(
                {polygon.loop, polygon.surface + surface_offset, static_cast<int>(b)});
        }
    }
    synth::DenseModel dense =
        synth::densify_model(all, synth::DensifyOptions{.edge_length_m = spec.edge_length_m,
                                                        .jitter_ratio = spec.jitter_ratio,
                                                        .seed = spec.seed * 2 + 1,
                                                        .weld_parts = false});
    synth::SyntheticBuilding out;
    out.clean = std::move(dense.mesh);
    set_mesh_origin(out.clean, model.origin);
    out.planes = std::move(dense.planes);
    out.face_plane = std::move(dense.face_plane);
    out.mean_edge_length_m = dense.mean_edge_length_m;
    out.noisy = out.clean;
    synth::add_normal_noise(out.noisy, spec.noise_ratio * out.mean_edge_length_m,
                            spec.seed * 2 + 2);
    synth::add_outliers(out.noisy, spec.outlier_count,
                        spec.outlier_offset_ratio * out.mean_edge_length_m, spec.seed * 2 + 3);
    return out;
}

}  // namespace citylod::gen
