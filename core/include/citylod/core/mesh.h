#pragma once
//! \file mesh.h
//! The mesh type of citylod: an OpenMesh triangle mesh with double-precision points.
//!
//! Positions are stored relative to a local origin (see mesh_origin()), so georeferenced
//! coordinates of 1e5..1e7 m keep sub-millimetre precision inside the algorithms; readers choose
//! the origin and writers add it back.

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace citylod
{

struct MeshTraits : public OpenMesh::DefaultTraits
{
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
    VertexAttributes(OpenMesh::Attributes::Status);
    EdgeAttributes(OpenMesh::Attributes::Status);
    HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
    FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};

using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Vec3d = OpenMesh::Vec3d;
using VertexHandle = OpenMesh::VertexHandle;
using FaceHandle = OpenMesh::FaceHandle;
using EdgeHandle = OpenMesh::EdgeHandle;
using HalfedgeHandle = OpenMesh::HalfedgeHandle;

//! A plane n.x + d = 0 with unit normal n.
struct Plane
{
    Vec3d normal{0.0, 0.0, 1.0};
    double d = 0.0;

    [[nodiscard]] double signed_distance(const Vec3d& p) const
    {
        return OpenMesh::dot(normal, p) + d;
    }
};

//! The local origin of the mesh: world position = point + origin. Stored as a mesh property so it
//! travels with every copy of the mesh.
[[nodiscard]] Vec3d mesh_origin(const Mesh& mesh);
void set_mesh_origin(Mesh& mesh, const Vec3d& origin);

//! Axis-aligned bounding box of the (local) points; min > max when the mesh has no vertices.
struct BoundingBox
{
    Vec3d min{1.0, 1.0, 1.0};
    Vec3d max{-1.0, -1.0, -1.0};

    [[nodiscard]] bool empty() const { return min[0] > max[0]; }
    [[nodiscard]] double diagonal() const { return empty() ? 0.0 : (max - min).norm(); }
    [[nodiscard]] Vec3d centre() const { return (min + max) * 0.5; }
};

[[nodiscard]] BoundingBox bounding_box(const Mesh& mesh);

//! Mean length of the mesh's (non-deleted) edges; 0 for a mesh without edges.
[[nodiscard]] double mean_edge_length(const Mesh& mesh);

//! Surface area of the (non-deleted) faces.
[[nodiscard]] double surface_area(const Mesh& mesh);

}  // namespace citylod
