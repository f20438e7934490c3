#include "citylod/core/mesh.h"

namespace citylod
{
namespace
{
constexpr const char* kOriginProperty = "citylod:origin";
}  // namespace

Vec3d mesh_origin(const Mesh& mesh)
{
    OpenMesh::MPropHandleT<Vec3d> handle;
    if (!mesh.get_property_handle(handle, kOriginProperty))
    {
        return Vec3d(0.0, 0.0, 0.0);
    }
    return mesh.property(handle);
}

void set_mesh_origin(Mesh& mesh, const Vec3d& origin)
{
    OpenMesh::MPropHandleT<Vec3d> handle;
    if (!mesh.get_property_handle(handle, kOriginProperty))
    {
        mesh.add_property(handle, kOriginProperty);
    }
    mesh.property(handle) = origin;
}

BoundingBox bounding_box(const Mesh& mesh)
{
    BoundingBox box;
    bool first = true;
    for (auto v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (first)
        {
            box.min = box.max = p;
            first = false;
            continue;
        }
        box.min.minimize(p);
        box.max.maximize(p);
    }
    return box;
}

double mean_edge_length(const Mesh& mesh)
{
    double sum = 0.0;
    std::size_t count = 0;
    for (auto e : mesh.edges())
    {
        sum += mesh.calc_edge_length(e);
        ++count;
    }
    return count == 0 ? 0.0 : sum / static_cast<double>(count);
}

double surface_area(const Mesh& mesh)
{
    double area = 0.0;
    for (auto f : mesh.faces())
    {
        area += mesh.calc_face_area(f);
    }
    return area;
}

}  // namespace citylod
