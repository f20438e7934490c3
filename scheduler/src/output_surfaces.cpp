#include "detail/output_surfaces.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "citylod/core/polygon.h"

namespace citylod::scheduler
{

const char* to_cityjson_type(SurfaceClass surface)
{
    switch (surface)
    {
        case SurfaceClass::roof:
            return "RoofSurface";
        case SurfaceClass::wall:
            return "WallSurface";
        case SurfaceClass::ground:
            return "GroundSurface";
        case SurfaceClass::outer_ceiling:
            return "OuterCeilingSurface";
    }
    return "WallSurface";
}

namespace detail
{
namespace
{

Vec3d face_area_normal(const Mesh& mesh, FaceHandle face)
{
    auto fv = mesh.cfv_iter(face);
    const Vec3d a = mesh.point(*fv);
    const Vec3d b = mesh.point(*++fv);
    const Vec3d c = mesh.point(*++fv);
    return OpenMesh::cross(b - a, c - a) * 0.5;
}

std::int32_t region_of(const LodOutput& lod, FaceHandle face)
{
    return lod.face_region.empty() ? -1 : lod.face_region[face.idx()];
}

// Signed volume of the closed surface (divergence theorem over the triangles).
double signed_volume(const Mesh& mesh)
{
    double volume = 0.0;
    for (const auto face : mesh.faces())
    {
        auto fv = mesh.cfv_iter(face);
        const Vec3d a = mesh.point(*fv);
        const Vec3d b = mesh.point(*++fv);
        const Vec3d c = mesh.point(*++fv);
        volume += OpenMesh::dot(a, OpenMesh::cross(b, c));
    }
    return volume / 6.0;
}

bool single_closed_shell(const Mesh& mesh)
{
    for (const auto halfedge : mesh.halfedges())
    {
        if (mesh.is_boundary(halfedge))
        {
            return false;
        }
    }
    std::vector<char> seen(mesh.n_faces(), 0);
    std::vector<FaceHandle> stack{*mesh.faces_begin()};
    seen[static_cast<std::size_t>(stack.front().idx())] = 1;
    std::size_t reached = 1;
    while (!stack.empty())
    {
        const FaceHandle face = stack.back();
        stack.pop_back();
        for (const auto neighbour : mesh.ff_range(face))
        {
            auto& flag = seen[static_cast<std::size_t>(neighbour.idx())];
            if (!flag)
            {
                flag = 1;
                ++reached;
                stack.push_back(neighbour);
            }
        }
    }
    return reached == mesh.n_faces();
}

struct Component
{
    std::vector<FaceHandle> faces;
    std::int32_t region = -1;
};

// Edge-connected pieces of each region, in order of their smallest face index.
std::vector<Component> region_components(const Mesh& mesh, const LodOutput& lod,
                                         std::vector<std::int32_t>& component_of_face)
{
    std::vector<Component> components;
    component_of_face.assign(mesh.n_faces(), -1);
    for (const auto seed : mesh.faces())
    {
        const std::int32_t region = region_of(lod, seed);
        if (region < 0 || component_of_face[static_cast<std::size_t>(seed.idx())] >= 0)
        {
            continue;
        }
        const auto id = static_cast<std::int32_t>(components.size());
        Component component;
        component.region = region;
        std::vector<FaceHandle> stack{seed};
        component_of_face[static_cast<std::size_t>(seed.idx())] = id;
        while (!stack.empty())
        {
            const FaceHandle face = stack.back();
            stack.pop_back();
            component.faces.push_back(face);
            for (const auto neighbour : mesh.ff_range(face))
            {
                auto& slot = component_of_face[static_cast<std::size_t>(neighbour.idx())];
                if (slot < 0 && region_of(lod, neighbour) == region)
                {
                    slot = id;
                    stack.push_back(neighbour);
                }
            }
        }
        std::sort(component.faces.begin(), component.faces.end());
        components.push_back(std::move(component));
    }
    return components;
}

// The border loops of one component, following the faces' orientation; at a vertex where the
// component touches itself the walk turns inside the component, so each loop is closed.
std::vector<std::vector<std::uint32_t>> component_loops(
    const Mesh& mesh, const Component& component,
    const std::vector<std::int32_t>& component_of_face, std::int32_t id)
{
    const auto on_border = [&](HalfedgeHandle halfedge)
    {
        const FaceHandle other = mesh.face_handle(mesh.opposite_halfedge_handle(halfedge));
        return !other.is_valid() || component_of_face[static_cast<std::size_t>(other.idx())] != id;
    };
    std::unordered_set<int> visited;
    std::vector<std::vector<std::uint32_t>> loops;
    for (const FaceHandle face : component.faces)
    {
        for (const auto start : mesh.fh_range(face))
        {
            if (!on_border(start) || visited.count(start.idx()) != 0)
            {
                continue;
            }
            std::vector<std::uint32_t> loop;
            HalfedgeHandle halfedge = start;
            do
            {
                visited.insert(halfedge.idx());
                loop.push_back(static_cast<std::uint32_t>(mesh.from_vertex_handle(halfedge).idx()));
                HalfedgeHandle next = mesh.next_halfedge_handle(halfedge);
                while (!on_border(next))
                {
                    next = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(next));
                }
                halfedge = next;
            } while (halfedge != start && loop.size() <= mesh.n_halfedges());
            loops.push_back(std::move(loop));
        }
    }
    return loops;
}

Vec3d loop_normal(const Mesh& mesh, const std::vector<std::uint32_t>& loop)
{
    std::vector<Vec3d> points;
    points.reserve(loop.size());
    for (const std::uint32_t v : loop)
    {
        points.push_back(mesh.point(VertexHandle(static_cast<int>(v))));
    }
    return newell_normal(points);
}

// One polygon for the component, or nothing when its vertices leave the plane or its border is
// not one counter-clockwise outer ring with clockwise holes that share no vertex.
bool merge_component(const Mesh& mesh, const LodOutput& lod, const Component& component,
                     const std::vector<std::int32_t>& component_of_face, std::int32_t id,
                     const SurfaceParams& params, OutputPolygon& polygon, Vec3d& area_normal)
{
    area_normal = Vec3d(0.0, 0.0, 0.0);
    Vec3d centroid(0.0, 0.0, 0.0);
    double area = 0.0;
    for (const FaceHandle face : component.faces)
    {
        const Vec3d n = face_area_normal(mesh, face);
        const double a = n.norm();
        area_normal += n;
        Vec3d centre(0.0, 0.0, 0.0);
        for (const auto v : mesh.fv_range(face))
        {
            centre += mesh.point(v);
        }
        centroid += centre * (a / 3.0);
        area += a;
    }
    if (component.faces.size() == 1)
    {
        return false;  // a lone triangle is written as one anyway
    }
    const double length = area_normal.norm();
    if (!(length > 0.0) || !(area > 0.0))
    {
        return false;
    }
    Plane plane;
    if (!lod.region_planes.empty())
    {
        plane = lod.region_planes[static_cast<std::size_t>(component.region)];
    }
    else
    {
        plane.normal = area_normal / length;
        plane.d = -OpenMesh::dot(plane.normal, centroid / area);
    }
    std::vector<std::vector<std::uint32_t>> loops =
        component_loops(mesh, component, component_of_face, id);
    std::unordered_set<std::uint32_t> corners;
    std::size_t outer_count = 0;
    std::size_t outer = 0;
    for (std::size_t i = 0; i < loops.size(); ++i)
    {
        if (loops[i].size() < 3)
        {
            return false;
        }
        for (const std::uint32_t v : loops[i])
        {
            if (!corners.insert(v).second)
            {
                return false;  // pinched: a vertex on two loops, or twice on one
            }
            const double distance =
                plane.signed_distance(mesh.point(VertexHandle(static_cast<int>(v))));
            if (std::abs(distance) > params.planarity_tolerance_m)
            {
                return false;
            }
        }
        if (OpenMesh::dot(loop_normal(mesh, loops[i]), area_normal) > 0.0)
        {
            ++outer_count;
            outer = i;
        }
    }
    // Interior vertices must be on the plane too: they are dropped from the polygon.
    for (const FaceHandle face : component.faces)
    {
        for (const auto v : mesh.fv_range(face))
        {
            if (std::abs(plane.signed_distance(mesh.point(v))) > params.planarity_tolerance_m)
            {
                return false;
            }
        }
    }
    if (outer_count != 1)
    {
        return false;
    }
    std::rotate(loops.begin(), loops.begin() + static_cast<std::ptrdiff_t>(outer),
                loops.begin() + static_cast<std::ptrdiff_t>(outer) + 1);
    polygon.rings = std::move(loops);
    polygon.region = component.region;
    polygon.triangles = component.faces.size();
    return true;
}

double highest_z(const Mesh& mesh, const std::vector<std::vector<std::uint32_t>>& rings)
{
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& ring : rings)
    {
        for (const std::uint32_t v : ring)
        {
            top = std::max(top, mesh.point(VertexHandle(static_cast<int>(v)))[2]);
        }
    }
    return top;
}

}  // namespace

SurfaceClass classify_surface(const Vec3d& unit_normal, double height_above_ground_m,
                              const SurfaceParams& params)
{
    const double vertical_limit = std::sin(params.wall_max_tilt_deg * std::numbers::pi / 180.0);
    if (std::abs(unit_normal[2]) <= vertical_limit)
    {
        return SurfaceClass::wall;
    }
    if (unit_normal[2] > 0.0)
    {
        return SurfaceClass::roof;
    }
    return height_above_ground_m <= params.ground_tolerance_m ? SurfaceClass::ground
                                                              : SurfaceClass::outer_ceiling;
}

Status check_surface_params(const SurfaceParams& params)
{
    if (!(params.wall_max_tilt_deg >= 0.0 && params.wall_max_tilt_deg < 90.0))
    {
        return Status::error(Errc::bad_params,
                             "surfaces.wall_max_tilt_deg must be in [0, 90), got " +
                                 std::to_string(params.wall_max_tilt_deg));
    }
    if (!(params.ground_tolerance_m >= 0.0) || !std::isfinite(params.ground_tolerance_m))
    {
        return Status::error(Errc::bad_params,
                             "surfaces.ground_tolerance_m must be finite and >= 0, got " +
                                 std::to_string(params.ground_tolerance_m));
    }
    if (!(params.planarity_tolerance_m >= 0.0) || !std::isfinite(params.planarity_tolerance_m))
    {
        return Status::error(Errc::bad_params,
                             "surfaces.planarity_tolerance_m must be finite and >= 0, got " +
                                 std::to_string(params.planarity_tolerance_m));
    }
    return Status::success();
}

Status check_lod(const LodOutput& lod, const std::string& what)
{
    if (lod.mesh == nullptr)
    {
        return Status::error(Errc::bad_params, what + ": no mesh");
    }
    const Mesh& mesh = *lod.mesh;
    if (mesh.n_faces() == 0)
    {
        return Status::error(Errc::bad_params, what + ": the mesh has no face");
    }
    if (mesh.has_vertex_status() && mesh.has_face_status())
    {
        for (const auto face : mesh.all_faces())
        {
            if (mesh.status(face).deleted())
            {
                return Status::error(Errc::bad_params,
                                     what +
                                         ": the mesh has deleted faces (garbage_collection "
                                         "missing)");
            }
        }
    }
    for (const auto vertex : mesh.vertices())
    {
        const Vec3d& p = mesh.point(vertex);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                what + ": vertex " + std::to_string(vertex.idx()) + " has a non-finite coordinate");
        }
    }
    if (!lod.face_region.empty())
    {
        if (lod.face_region.size() != mesh.n_faces())
        {
            return Status::error(Errc::bad_params, what + ": face_region has " +
                                                       std::to_string(lod.face_region.size()) +
                                                       " entries for " +
                                                       std::to_string(mesh.n_faces()) + " faces");
        }
        for (const std::int32_t region : lod.face_region)
        {
            if (region < -1 ||
                (!lod.region_planes.empty() &&
                 static_cast<std::size_t>(std::max(region, 0)) >= lod.region_planes.size()))
            {
                return Status::error(Errc::bad_params, what + ": region id " +
                                                           std::to_string(region) +
                                                           " has no plane in region_planes");
            }
        }
    }
    return Status::success();
}

Status check_ids(const BuildingSource& buildings)
{
    std::unordered_set<std::string> ids;
    for (std::size_t i = 0; i < buildings.size(); ++i)
    {
        const std::string& id = buildings.id(i);
        if (id.empty())
        {
            return Status::error(Errc::bad_params, "a building has an empty id");
        }
        if (!ids.insert(id).second)
        {
            return Status::error(Errc::bad_params, "building id '" + id + "' is repeated");
        }
    }
    return Status::success();
}

Status check_building(const BuildingOutput& building)
{
    if (building.lods.empty())
    {
        return Status::error(Errc::bad_params, "building '" + building.id + "' has no LOD");
    }
    for (std::size_t k = 0; k < building.lods.size(); ++k)
    {
        const Status status =
            check_lod(building.lods[k], "building '" + building.id + "' LOD " + std::to_string(k));
        if (!status.ok())
        {
            return status;
        }
    }
    return Status::success();
}

double local_ground_z(const BuildingOutput& building, const LodOutput& lod, double georef_origin_z)
{
    const Mesh& mesh = *lod.mesh;
    if (std::isfinite(building.ground_z))
    {
        return building.ground_z - georef_origin_z - mesh_origin(mesh)[2];
    }
    return bounding_box(mesh).min[2];
}

SurfaceSet build_surfaces(const LodOutput& lod, double ground_z_local, const SurfaceParams& params)
{
    const Mesh& mesh = *lod.mesh;
    SurfaceSet set;
    set.face_class.assign(mesh.n_faces(), SurfaceClass::wall);
    set.closed = single_closed_shell(mesh);
    if (set.closed)
    {
        const double volume = signed_volume(mesh);
        set.closed = volume != 0.0;
        set.flipped = volume < 0.0;
    }
    const double sign = set.flipped ? -1.0 : 1.0;

    std::vector<std::int32_t> component_of_face;
    const std::vector<Component> components = region_components(mesh, lod, component_of_face);
    std::vector<char> merged(components.size(), 0);
    std::vector<OutputPolygon> merged_polygons(components.size());
    std::vector<SurfaceClass> component_class(components.size(), SurfaceClass::wall);
    for (std::size_t c = 0; c < components.size(); ++c)
    {
        Vec3d area_normal;
        if (merge_component(mesh, lod, components[c], component_of_face,
                            static_cast<std::int32_t>(c), params, merged_polygons[c], area_normal))
        {
            merged[c] = 1;
            const Vec3d unit = area_normal.normalized() * sign;
            component_class[c] = classify_surface(
                unit, highest_z(mesh, merged_polygons[c].rings) - ground_z_local, params);
            merged_polygons[c].surface = component_class[c];
        }
        else if (components[c].faces.size() > 1)
        {
            ++set.regions_split;
        }
    }

    // Polygons in order of their smallest face, so the output follows the mesh's face order.
    for (const auto face : mesh.faces())
    {
        const std::int32_t c = component_of_face[static_cast<std::size_t>(face.idx())];
        if (c >= 0 && merged[static_cast<std::size_t>(c)])
        {
            const auto& component = components[static_cast<std::size_t>(c)];
            set.face_class[static_cast<std::size_t>(face.idx())] =
                component_class[static_cast<std::size_t>(c)];
            if (component.faces.front() == face)
            {
                set.polygons.push_back(std::move(merged_polygons[static_cast<std::size_t>(c)]));
            }
            continue;
        }
        OutputPolygon triangle;
        triangle.region = region_of(lod, face);
        std::vector<std::uint32_t> ring;
        for (const auto v : mesh.fv_range(face))
        {
            ring.push_back(static_cast<std::uint32_t>(v.idx()));
        }
        triangle.rings.push_back(std::move(ring));
        const Vec3d normal = face_area_normal(mesh, face);
        const double length = normal.norm();
        const Vec3d unit = length > 0.0 ? normal * (sign / length) : Vec3d(0.0, 0.0, 0.0);
        triangle.surface =
            classify_surface(unit, highest_z(mesh, triangle.rings) - ground_z_local, params);
        set.face_class[static_cast<std::size_t>(face.idx())] = triangle.surface;
        set.polygons.push_back(std::move(triangle));
    }
    if (set.flipped)
    {
        for (OutputPolygon& polygon : set.polygons)
        {
            for (auto& ring : polygon.rings)
            {
                std::reverse(ring.begin(), ring.end());
            }
        }
    }
    return set;
}

}  // namespace detail
}  // namespace citylod::scheduler
