#pragma once
// What every fuzz target asserts about the core's answers. A violated invariant aborts with a line
// naming it, which libFuzzer reports as a crash and saves the input.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::fuzz
{

[[noreturn]] inline void violated(const std::string& what)
{
    std::fprintf(stderr, "invariant violated: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

inline bool finite(const Vec3d& p)
{
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

//! A failure is one line naming the input: "<name>: ..." or "<name>:<line>: ...".
inline void check_failure(const Status& status, std::string_view name)
{
    if (status.ok())
    {
        violated("a failed result carries Errc::ok");
    }
    if (status.detail.find('\n') != std::string::npos)
    {
        violated("error message spans several lines: " + status.detail);
    }
    if (status.detail.rfind(std::string(name) + ":", 0) != 0)
    {
        violated("error message does not start with the input's name: " + status.detail);
    }
}

//! The non-deleted part of \p mesh is a clean triangle mesh: finite points, three distinct valid
//! corners per face, a consistent halfedge structure, every edge in at most two faces (oppositely
//! oriented), manifold vertices, no duplicate face and, when \p unit_normals, a unit face normal.
inline void check_mesh(const Mesh& mesh, bool unit_normals, bool allow_isolated)
{
    if (!finite(mesh_origin(mesh)))
    {
        violated("mesh origin is not finite");
    }
    const auto vertex_count = static_cast<int>(mesh.n_vertices());
    for (auto v : mesh.vertices())
    {
        if (!finite(mesh.point(v)))
        {
            violated("vertex " + std::to_string(v.idx()) + " is not finite");
        }
        if (mesh.is_isolated(v))
        {
            if (!allow_isolated)
            {
                violated("vertex " + std::to_string(v.idx()) + " is isolated");
            }
            continue;
        }
        if (!mesh.is_manifold(v))
        {
            violated("vertex " + std::to_string(v.idx()) + " is non-manifold");
        }
        int boundary_out = 0;
        for (auto h : mesh.voh_range(v))
        {
            boundary_out += mesh.is_boundary(h) ? 1 : 0;
        }
        if (boundary_out > 1)
        {
            violated("vertex " + std::to_string(v.idx()) + " joins several fans");
        }
    }
    for (auto h : mesh.halfedges())
    {
        if (mesh.prev_halfedge_handle(mesh.next_halfedge_handle(h)) != h ||
            mesh.from_vertex_handle(mesh.next_halfedge_handle(h)) != mesh.to_vertex_handle(h) ||
            mesh.to_vertex_handle(mesh.opposite_halfedge_handle(h)) != mesh.from_vertex_handle(h) ||
            mesh.face_handle(mesh.next_halfedge_handle(h)) != mesh.face_handle(h))
        {
            violated("halfedge " + std::to_string(h.idx()) + " is inconsistently linked");
        }
    }
    // Directed edge -> face: a second face on the same directed edge, or a third on an undirected
    // one, is a non-manifold or inconsistently oriented edge.
    std::map<std::pair<int, int>, int> directed;
    std::set<std::array<int, 3>> corner_sets;
    for (auto f : mesh.faces())
    {
        std::array<int, 3> corners{};
        int valence = 0;
        for (auto v : mesh.fv_range(f))
        {
            if (valence == 3)
            {
                violated("face " + std::to_string(f.idx()) + " has more than 3 corners");
            }
            if (!v.is_valid() || v.idx() >= vertex_count || mesh.status(v).deleted())
            {
                violated("face " + std::to_string(f.idx()) + " has an invalid corner");
            }
            corners[static_cast<std::size_t>(valence++)] = v.idx();
        }
        if (valence != 3 || corners[0] == corners[1] || corners[1] == corners[2] ||
            corners[0] == corners[2])
        {
            violated("face " + std::to_string(f.idx()) +
                     " is not a triangle of 3 distinct corners");
        }
        for (std::size_t i = 0; i < 3; ++i)
        {
            const std::pair<int, int> edge{corners[i], corners[(i + 1) % 3]};
            if (!directed.emplace(edge, f.idx()).second)
            {
                violated("directed edge " + std::to_string(edge.first) + "-" +
                         std::to_string(edge.second) + " is in two faces (non-manifold edge)");
            }
        }
        std::sort(corners.begin(), corners.end());
        if (!corner_sets.insert(corners).second)
        {
            violated("face " + std::to_string(f.idx()) + " duplicates an earlier face");
        }
        if (unit_normals)
        {
            const Vec3d n = mesh.normal(f);
            if (!finite(n) || std::abs(n.norm() - 1.0) > 1e-6)
            {
                violated("face " + std::to_string(f.idx()) + " has no unit normal");
            }
        }
    }
}

}  // namespace citylod::fuzz
