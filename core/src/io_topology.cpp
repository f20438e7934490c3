// Topology repair of build_mesh: consistent orientation and a 2-manifold by vertex splits only.
//
// Half-edge h = 3 f + s of triangle f runs from its corner s to corner s + 1 (mod 3). Two
// half-edges on the same undirected edge may be linked ("twins"): an edge with two faces links
// them, an edge with more faces (non-manifold) links only the first consistently oriented pair in
// face order and leaves the others cut off. A breadth-first search over the links orients each
// component; a link whose faces cannot agree (a Moebius-like strip) is cut as well. Then the
// corners of each vertex are walked across the links: they fall into one class per fan of faces,
// and each class becomes its own vertex. No face is ever dropped.
//
//        c               The three faces on edge a-b: f0 and f1 are a consistent pair and stay
//       / \              linked; f2 is cut off and gets its own copies a', b' of the edge's ends
//  d---a---b---e         (unless it is joined to the others around a or b through other edges,
//       \ /              which the final conflict check catches).
//        f2

#include <algorithm>
#include <utility>

#include "detail/io_build.h"
#include "detail/io_edges.h"

namespace citylod::detail
{
namespace
{

class TopologyRepair
{
public:
    TopologyRepair(std::span<const Triangle> triangles, std::size_t vertex_count,
                   LoadReport& report)
        : triangles_(triangles), vertex_count_(vertex_count), report_(report)
    {
    }

    RepairedTopology run()
    {
        const VertexCorners vc = vertex_corners(triangles_, vertex_count_);
        link_edges(vc);
        orient();
        RepairedTopology result;
        // Without cut edges every final edge keeps the faces of one input edge, which are at most
        // two and consistently oriented: nothing can conflict. With cuts, a cut-off face can still
        // reach a kept face's vertex copies around both ends of the edge; such faces are split off
        // further until none is left.
        const bool may_conflict = report_.non_manifold_edges + report_.non_orientable_edges > 0;
        while (true)
        {
            split_vertices(vc, result);
            if (!may_conflict || !cut_conflicts(result))
            {
                break;
            }
        }
        if (!may_conflict)
        {
            final_twins(result);
        }
        return result;
    }

private:
    // The half-edge of face f on the undirected edge {a, b}.
    [[nodiscard]] std::uint32_t halfedge_on(std::uint32_t f, std::uint32_t a, std::uint32_t b) const
    {
        const Triangle& t = triangles_[f];
        for (std::uint32_t s = 0; s < 3; ++s)
        {
            const std::uint32_t from = t[s];
            const std::uint32_t to = t[next_slot(s)];
            if ((from == a && to == b) || (from == b && to == a))
            {
                return 3 * f + s;
            }
        }
        return kNoIndex;
    }

    void link(std::uint32_t h, std::uint32_t g)
    {
        twin_[h] = g;
        twin_[g] = h;
    }

    void cut(std::uint32_t h)
    {
        const std::uint32_t g = twin_[h];
        if (g != kNoIndex)
        {
            twin_[g] = kNoIndex;
            twin_[h] = kNoIndex;
        }
    }

    void link_edges(const VertexCorners& vc)
    {
        twin_.assign(3 * triangles_.size(), kNoIndex);
        for_each_edge(triangles_, vc,
                      [&](std::uint32_t /*v*/, std::span<const EdgeUse> uses)
                      {
                          if (uses.size() == 2)
                          {
                              link(uses[0].halfedge, uses[1].halfedge);
                          }
                          else if (uses.size() > 2)
                          {
                              ++report_.non_manifold_edges;
                              link_first_consistent_pair(uses);
                          }
                      });
    }

    void link_first_consistent_pair(std::span<const EdgeUse> uses)
    {
        for (std::size_t i = 0; i < uses.size(); ++i)
        {
            for (std::size_t j = i + 1; j < uses.size(); ++j)
            {
                if (uses[i].forward != uses[j].forward)
                {
                    link(uses[i].halfedge, uses[j].halfedge);
                    return;
                }
            }
        }
        // All faces run the same way along the edge: keep the first two, orientation will flip one.
        link(uses[0].halfedge, uses[1].halfedge);
    }

    // Breadth-first over the links, component by component in face order; the minority of each
    // component is flipped so that the input's prevailing orientation survives.
    void orient()
    {
        const std::size_t face_count = triangles_.size();
        flipped_.assign(face_count, 0);
        std::vector<std::uint8_t> visited(face_count, 0);
        std::vector<std::uint32_t> order;
        order.reserve(face_count);
        for (std::size_t seed = 0; seed < face_count; ++seed)
        {
            if (visited[seed] != 0)
            {
                continue;
            }
            const std::size_t begin = order.size();
            visited[seed] = 1;
            order.push_back(static_cast<std::uint32_t>(seed));
            for (std::size_t head = begin; head < order.size(); ++head)
            {
                const std::uint32_t f = order[head];
                for (std::uint32_t s = 0; s < 3; ++s)
                {
                    const std::uint32_t h = 3 * f + s;
                    const std::uint32_t g_half = twin_[h];
                    if (g_half == kNoIndex)
                    {
                        continue;
                    }
                    const std::uint32_t g = face_of(g_half);
                    // Both half-edges starting at the same vertex: the faces run the same way.
                    const bool same_way = triangles_[f][s] == triangles_[g][slot_of(g_half)];
                    const auto wanted =
                        static_cast<std::uint8_t>(same_way ? 1U - flipped_[f] : flipped_[f]);
                    if (visited[g] == 0)
                    {
                        visited[g] = 1;
                        flipped_[g] = wanted;
                        order.push_back(g);
                    }
                    else if (flipped_[g] != wanted)
                    {
                        cut(h);
                        ++report_.non_orientable_edges;
                    }
                }
            }
            std::size_t flips = 0;
            for (std::size_t i = begin; i < order.size(); ++i)
            {
                flips += flipped_[order[i]];
            }
            const std::size_t size = order.size() - begin;
            if (2 * flips > size)
            {
                for (std::size_t i = begin; i < order.size(); ++i)
                {
                    flipped_[order[i]] = static_cast<std::uint8_t>(1U - flipped_[order[i]]);
                }
                flips = size - flips;
            }
            report_.faces_flipped += flips;
        }
    }

    // Gives each fan of faces around a vertex its own vertex: the corners of a vertex reached from
    // one another across links form one fan. The fan met first (lowest face) keeps the vertex's
    // place; the others are appended.
    void split_vertices(const VertexCorners& vc, RepairedTopology& result)
    {
        const std::size_t face_count = triangles_.size();
        std::size_t primary_count = 0;
        for (std::size_t v = 0; v < vertex_count_; ++v)
        {
            primary_count += vc.of(v).empty() ? 0U : 1U;
        }
        result.vertex_source.assign(primary_count, kNoIndex);
        result.triangles.resize(face_count);
        std::size_t non_manifold = 0;
        std::uint32_t next_primary = 0;
        std::vector<std::uint32_t> fan;
        std::vector<std::uint32_t> stack;
        for (std::size_t v = 0; v < vertex_count_; ++v)
        {
            const std::span<const std::uint32_t> corners = vc.of(v);
            fan.assign(corners.size(), kNoIndex);
            std::size_t fans = 0;
            for (std::size_t i = 0; i < corners.size(); ++i)
            {
                if (fan[i] != kNoIndex)
                {
                    continue;
                }
                const auto id = static_cast<std::uint32_t>(fans == 0 ? next_primary++
                                                                     : result.vertex_source.size());
                if (fans == 0)
                {
                    result.vertex_source[id] = static_cast<std::uint32_t>(v);
                }
                else
                {
                    result.vertex_source.push_back(static_cast<std::uint32_t>(v));
                }
                ++fans;
                fan[i] = id;
                stack.assign(1, static_cast<std::uint32_t>(i));
                while (!stack.empty())
                {
                    const std::uint32_t corner = corners[stack.back()];
                    stack.pop_back();
                    const std::uint32_t f = face_of(corner);
                    const std::uint32_t k = slot_of(corner);
                    // The two half-edges of f at v, and across their links the neighbouring
                    // corners.
                    for (const std::uint32_t h : {3 * f + k, 3 * f + prev_slot(k)})
                    {
                        if (twin_[h] == kNoIndex)
                        {
                            continue;
                        }
                        const std::uint32_t g = face_of(twin_[h]);
                        // The corners are in face order, and g has exactly one corner at v.
                        const auto it = std::lower_bound(corners.begin(), corners.end(), g,
                                                         [](std::uint32_t c, std::uint32_t face)
                                                         { return face_of(c) < face; });
                        const auto p = static_cast<std::size_t>(it - corners.begin());
                        if (fan[p] == kNoIndex)
                        {
                            fan[p] = id;
                            stack.push_back(static_cast<std::uint32_t>(p));
                        }
                    }
                }
            }
            for (std::size_t i = 0; i < corners.size(); ++i)
            {
                result.triangles[face_of(corners[i])][slot_of(corners[i])] = fan[i];
            }
            non_manifold += fans > 1 ? 1U : 0U;
        }
        report_.non_manifold_vertices = non_manifold;
        report_.vertices_added_by_split = result.vertex_source.size() - primary_count;

        std::size_t links = 0;
        for (std::uint32_t twin : twin_)
        {
            links += twin != kNoIndex ? 1U : 0U;
        }
        result.edge_bound = 3 * face_count - links / 2;
        for (std::size_t f = 0; f < face_count; ++f)
        {
            if (flipped_[f] != 0)
            {
                std::swap(result.triangles[f][1], result.triangles[f][2]);
            }
        }
    }

    // The links in the numbering of the final (possibly flipped) triangles: flipping (c0, c1, c2)
    // to (c0, c2, c1) turns its half-edge s into half-edge 2 - s.
    void final_twins(RepairedTopology& result)
    {
        for (std::uint32_t& twin : twin_)
        {
            if (twin != kNoIndex)
            {
                const std::uint32_t f = face_of(twin);
                twin = flipped_[f] != 0 ? 3 * f + 2 - slot_of(twin) : twin;
            }
        }
        for (std::size_t f = 0; f < triangles_.size(); ++f)
        {
            if (flipped_[f] != 0)
            {
                std::swap(twin_[3 * f], twin_[3 * f + 2]);
            }
        }
        result.twin = std::move(twin_);
    }

    // Finds final edges that would still carry more than two faces, or two faces running the same
    // way, and cuts the offending faces' links around one end of the edge; true when it cut any.
    bool cut_conflicts(const RepairedTopology& result)
    {
        const VertexCorners final_vc =
            vertex_corners(result.triangles, result.vertex_source.size());
        std::vector<std::uint32_t> offenders;
        for_each_edge(
            result.triangles, final_vc,
            [&](std::uint32_t v, std::span<const EdgeUse> uses)
            {
                if (uses.size() < 2 || (uses.size() == 2 && uses[0].forward != uses[1].forward))
                {
                    return;
                }
                const std::uint32_t a = result.vertex_source[v];
                const std::uint32_t b = result.vertex_source[uses[0].other];
                // Keep a linked pair if the edge has one, else the first face; the others are
                // offenders.
                std::uint32_t keep_a = face_of(uses[0].halfedge);
                std::uint32_t keep_b = kNoIndex;
                for (const EdgeUse& use : uses)
                {
                    const std::uint32_t f = face_of(use.halfedge);
                    const std::uint32_t h = halfedge_on(f, a, b);
                    if (twin_[h] != kNoIndex)
                    {
                        keep_a = f;
                        keep_b = face_of(twin_[h]);
                        break;
                    }
                }
                for (const EdgeUse& use : uses)
                {
                    const std::uint32_t f = face_of(use.halfedge);
                    if (f != keep_a && f != keep_b)
                    {
                        offenders.push_back(f);
                        offenders.push_back(std::min(a, b));
                    }
                }
            });
        for (std::size_t i = 0; i < offenders.size(); i += 2)
        {
            const std::uint32_t f = offenders[i];
            const Triangle& t = triangles_[f];
            const std::uint32_t k =
                t[0] == offenders[i + 1] ? 0U : (t[1] == offenders[i + 1] ? 1U : 2U);
            // Cutting both links at that corner makes it a fan of its own: a new vertex copy.
            cut(3 * f + k);
            cut(3 * f + prev_slot(k));
        }
        if (offenders.empty())
        {
            return false;
        }
        // Every round isolates at least one more corner (an isolated corner cannot conflict), so
        // this ends; the bound only guards the build time. Leftovers would be detached by
        // build_mesh.
        return ++conflict_rounds_ < kMaxConflictRounds;
    }

    static constexpr int kMaxConflictRounds = 64;

    std::span<const Triangle> triangles_;
    std::size_t vertex_count_;
    LoadReport& report_;
    std::vector<std::uint32_t> twin_;
    std::vector<std::uint8_t> flipped_;
    int conflict_rounds_ = 0;
};

}  // namespace

RepairedTopology repair_topology(std::span<const Triangle> triangles, std::size_t vertex_count,
                                 LoadReport& report)
{
    TopologyRepair repair(triangles, vertex_count, report);
    return repair.run();
}

}  // namespace citylod::detail
