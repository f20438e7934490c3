#pragma once
// Post-conditions of the stages, checked with assert in debug builds: assert does not evaluate its
// argument under NDEBUG, so release builds pay nothing. Each check is one pass over the mesh, small
// next to the stage it follows.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

inline bool points_finite(const Mesh& mesh)
{
    for (auto v : mesh.vertices())
    {
        const Vec3d& p = mesh.point(v);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        {
            return false;
        }
    }
    return true;
}

//! Every live face is a triangle of three distinct live vertices whose halfedges link up.
inline bool faces_are_linked_triangles(const Mesh& mesh)
{
    for (auto f : mesh.faces())
    {
        const HalfedgeHandle h0 = mesh.halfedge_handle(f);
        const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
        const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
        if (mesh.next_halfedge_handle(h2) != h0 || mesh.face_handle(h1) != f ||
            mesh.face_handle(h2) != f)
        {
            return false;
        }
        const VertexHandle a = mesh.to_vertex_handle(h0);
        const VertexHandle b = mesh.to_vertex_handle(h1);
        const VertexHandle c = mesh.to_vertex_handle(h2);
        if (a == b || b == c || a == c || mesh.status(a).deleted() || mesh.status(b).deleted() ||
            mesh.status(c).deleted())
        {
            return false;
        }
    }
    return true;
}

//! Region labels are -1 (ungrouped) or a region index.
inline bool labels_in_range(std::span<const std::int32_t> labels, std::size_t regions)
{
    for (const std::int32_t label : labels)
    {
        if (label < -1 || (label >= 0 && static_cast<std::size_t>(label) >= regions))
        {
            return false;
        }
    }
    return true;
}

}  // namespace citylod::detail
