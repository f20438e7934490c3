#pragma once
// Edge adjacency of a triangle list without a hash map: the corners of each vertex (a counting
// sort), and the undirected edges gathered per lower vertex. Linear in the corners plus a small
// sort per vertex star, and cache friendly when nearby faces use nearby vertices, as in real files.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "detail/io_build.h"

namespace citylod::detail
{

inline std::uint32_t face_of(std::uint32_t h)
{
    return h / 3U;
}
inline std::uint32_t slot_of(std::uint32_t h)
{
    return h % 3U;
}
inline std::uint32_t next_slot(std::uint32_t s)
{
    return s == 2U ? 0U : s + 1U;
}
inline std::uint32_t prev_slot(std::uint32_t s)
{
    return s == 0U ? 2U : s - 1U;
}

//! Corners of each vertex (corner 3 f + k is corner k of triangle f), in face order.
struct VertexCorners
{
    std::vector<std::uint32_t> offsets;
    std::vector<std::uint32_t> corners;

    [[nodiscard]] std::size_t vertex_count() const { return offsets.size() - 1; }
    [[nodiscard]] std::span<const std::uint32_t> of(std::size_t v) const
    {
        return {corners.data() + offsets[v], corners.data() + offsets[v + 1]};
    }
};

inline VertexCorners vertex_corners(std::span<const Triangle> triangles, std::size_t vertex_count)
{
    VertexCorners vc;
    vc.offsets.assign(vertex_count + 1, 0);
    for (const Triangle& t : triangles)
    {
        for (std::uint32_t v : t)
        {
            ++vc.offsets[v + 1];
        }
    }
    std::partial_sum(vc.offsets.begin(), vc.offsets.end(), vc.offsets.begin());
    vc.corners.resize(3 * triangles.size());
    std::vector<std::uint32_t> fill(vc.offsets.begin(), vc.offsets.end() - 1);
    for (std::size_t f = 0; f < triangles.size(); ++f)
    {
        for (std::uint32_t k = 0; k < 3; ++k)
        {
            vc.corners[fill[triangles[f][k]]++] = static_cast<std::uint32_t>(3 * f + k);
        }
    }
    return vc;
}

//! One use of the undirected edge (v, other), v < other, by half-edge h = 3 f + s of triangle f,
//! which runs from its corner s to corner s + 1.
struct EdgeUse
{
    std::uint32_t other;
    std::uint32_t halfedge;
    bool forward;  //!< h runs from v to other
};

//! Calls visit(v, uses) for every undirected edge (v, w), v < w, with its uses in face order.
template <class Visit>
void for_each_edge(std::span<const Triangle> triangles, const VertexCorners& vc, Visit&& visit)
{
    std::vector<EdgeUse> uses;
    for (std::size_t v = 0; v < vc.vertex_count(); ++v)
    {
        uses.clear();
        for (std::uint32_t corner : vc.of(v))
        {
            const std::uint32_t f = face_of(corner);
            const std::uint32_t k = slot_of(corner);
            const std::uint32_t next = triangles[f][next_slot(k)];
            const std::uint32_t prev = triangles[f][prev_slot(k)];
            if (next > v)
            {
                uses.push_back({next, 3 * f + k, true});
            }
            if (prev > v)
            {
                uses.push_back({prev, 3 * f + prev_slot(k), false});
            }
        }
        std::sort(uses.begin(), uses.end(),
                  [](const EdgeUse& a, const EdgeUse& b)
                  { return a.other != b.other ? a.other < b.other : a.halfedge < b.halfedge; });
        for (std::size_t i = 0; i < uses.size();)
        {
            std::size_t j = i + 1;
            while (j < uses.size() && uses[j].other == uses[i].other)
            {
                ++j;
            }
            visit(static_cast<std::uint32_t>(v), std::span<const EdgeUse>(uses.data() + i, j - i));
            i = j;
        }
    }
}

}  // namespace citylod::detail
