#include "detail/seam_weld.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace citylod::tiler::detail
{
namespace
{

// A border vertex in the sweep: tile in the high half, index in the tile's border in the low half,
// so key order is (tile, vertex) order (borders list their vertices ascending).
using SeamKey = std::uint64_t;

SeamKey seam_key(std::size_t tile, std::size_t k)
{
    return (static_cast<SeamKey>(tile) << 32) | static_cast<SeamKey>(k);
}

std::size_t seam_key_tile(SeamKey key)
{
    return static_cast<std::size_t>(key >> 32);
}

std::size_t seam_key_index(SeamKey key)
{
    return static_cast<std::size_t>(key & 0xFFFFFFFFULL);
}

using SeamCell = std::tuple<std::int64_t, std::int64_t, std::int64_t>;

// A held tile's border vertices on a grid of tolerance-sized cells, as one sorted array (a hash
// map of vectors cost more than the border itself).
struct HeldTile
{
    TileBorder border;
    std::vector<std::pair<SeamCell, std::uint32_t>> cells;
    bool retired = false;
    std::size_t open_vertices = 0;  //!< its vertices in clusters not final yet
    std::vector<SeamVertex> welded;
};

class SeamSweep
{
public:
    SeamSweep(std::span<const Box3> boxes, double tolerance, const SeamTileSink& emit_tile,
              const SeamClusterSink& emit_cluster)
        : boxes_(boxes), tolerance_(tolerance), emit_tile_(emit_tile), emit_cluster_(emit_cluster)
    {
    }

    void enter(std::size_t tile, TileBorder border)
    {
        retire_before(boxes_[tile][0]);
        if (border.vertices.empty())
        {
            emit_tile_(tile, {});
            return;
        }
        HeldTile& held = held_[tile];
        held.border = std::move(border);
        held.cells.reserve(held.border.positions.size());
        for (std::size_t k = 0; k < held.border.positions.size(); ++k)
        {
            held.cells.push_back(
                {cell_of(held.border.positions[k]), static_cast<std::uint32_t>(k)});
        }
        std::sort(held.cells.begin(), held.cells.end());
        for (std::size_t other : active_)
        {
            if (reach(boxes_[other], boxes_[tile]))
            {
                pair(other, tile);
            }
        }
        active_.push_back(tile);
        held_vertices_ += held.border.vertices.size();
        stats_.peak_tiles_held = std::max(stats_.peak_tiles_held, held_.size());
        stats_.peak_vertices_held = std::max(stats_.peak_vertices_held, held_vertices_);
    }

    SeamWeldStats finish()
    {
        retire_before(std::numeric_limits<double>::infinity());
        return stats_;
    }

private:
    SeamCell cell_of(const Vec3d& p) const
    {
        return {static_cast<std::int64_t>(std::floor(p[0] / tolerance_)),
                static_cast<std::int64_t>(std::floor(p[1] / tolerance_)),
                static_cast<std::int64_t>(std::floor(p[2] / tolerance_))};
    }

    // Whether a vertex of one box can be within the tolerance of a vertex of the other.
    bool reach(const Box3& a, const Box3& b) const
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            if (a[axis] - tolerance_ > b[axis + 3] || b[axis] - tolerance_ > a[axis + 3])
            {
                return false;
            }
        }
        return true;
    }

    bool near_box(const Vec3d& p, const Box3& box) const
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            if (p[axis] < box[axis] - tolerance_ || p[axis] > box[axis + 3] + tolerance_)
            {
                return false;
            }
        }
        return true;
    }

    // The nearest vertex of \p held within the tolerance of \p p (ties: the lower index), or -1.
    std::int64_t nearest(const HeldTile& held, const Vec3d& p) const
    {
        const double tol2 = tolerance_ * tolerance_;
        const auto [cx, cy, cz] = cell_of(p);
        std::pair<double, std::int64_t> best{std::numeric_limits<double>::infinity(), -1};
        for (std::int64_t dz = -1; dz <= 1; ++dz)
        {
            for (std::int64_t dy = -1; dy <= 1; ++dy)
            {
                for (std::int64_t dx = -1; dx <= 1; ++dx)
                {
                    const SeamCell cell{cx + dx, cy + dy, cz + dz};
                    auto it = std::lower_bound(held.cells.begin(), held.cells.end(),
                                               std::pair<SeamCell, std::uint32_t>{cell, 0});
                    for (; it != held.cells.end() && it->first == cell; ++it)
                    {
                        const double d2 = (held.border.positions[it->second] - p).sqrnorm();
                        if (d2 <= tol2)
                        {
                            best = std::min(best, std::pair<double, std::int64_t>{d2, it->second});
                        }
                    }
                }
            }
        }
        return best.second;
    }

    // Mutually nearest vertices of two tiles join one cluster.
    void pair(std::size_t a, std::size_t b)
    {
        const HeldTile& ta = held_.at(a);
        const HeldTile& tb = held_.at(b);
        std::vector<std::int64_t> b_nearest_in_a(tb.border.positions.size(), -1);
        for (std::size_t j = 0; j < tb.border.positions.size(); ++j)
        {
            if (near_box(tb.border.positions[j], boxes_[a]))
            {
                b_nearest_in_a[j] = nearest(ta, tb.border.positions[j]);
            }
        }
        for (std::size_t i = 0; i < ta.border.positions.size(); ++i)
        {
            if (!near_box(ta.border.positions[i], boxes_[b]))
            {
                continue;
            }
            const std::int64_t j = nearest(tb, ta.border.positions[i]);
            if (j < 0)
            {
                continue;
            }
            if (b_nearest_in_a[static_cast<std::size_t>(j)] == static_cast<std::int64_t>(i))
            {
                unite(seam_key(a, i), seam_key(b, static_cast<std::size_t>(j)));
            }
        }
    }

    SeamKey find(SeamKey key)
    {
        auto it = parent_.find(key);
        if (it == parent_.end())
        {
            return key;
        }
        SeamKey root = key;
        while (true)
        {
            const SeamKey up = parent_.at(root);
            if (up == root)
            {
                break;
            }
            root = up;
        }
        while (key != root)
        {
            SeamKey& up = parent_.at(key);
            key = up;
            up = root;
        }
        return root;
    }

    void join_cluster(SeamKey key)
    {
        if (parent_.emplace(key, key).second)
        {
            ++held_.at(seam_key_tile(key)).open_vertices;
            members_[key] = {key};
        }
    }

    void unite(SeamKey a, SeamKey b)
    {
        join_cluster(a);
        join_cluster(b);
        const SeamKey ra = find(a);
        const SeamKey rb = find(b);
        if (ra == rb)
        {
            return;
        }
        const SeamKey root = std::min(ra, rb);
        const SeamKey other = std::max(ra, rb);
        parent_[other] = root;
        std::vector<SeamKey>& into = members_.at(root);
        std::vector<SeamKey>& from = members_.at(other);
        into.insert(into.end(), from.begin(), from.end());
        members_.erase(other);
    }

    // Active tiles that no tile from \p x on can reach leave the sweep; the clusters all of whose
    // tiles have left are final.
    void retire_before(double x)
    {
        std::vector<std::size_t> leaving;
        std::erase_if(active_,
                      [&](std::size_t tile)
                      {
                          const bool leaves = boxes_[tile][3] + tolerance_ < x;
                          if (leaves)
                          {
                              leaving.push_back(tile);
                          }
                          return leaves;
                      });
        for (std::size_t tile : leaving)
        {
            held_.at(tile).retired = true;
        }
        std::vector<std::size_t> flush;
        for (std::size_t tile : leaving)
        {
            HeldTile& held = held_.at(tile);
            std::vector<SeamKey> roots;
            for (std::size_t k = 0; k < held.border.vertices.size() && held.open_vertices > 0; ++k)
            {
                const SeamKey key = seam_key(tile, k);
                if (parent_.count(key) != 0)
                {
                    roots.push_back(find(key));
                }
            }
            std::sort(roots.begin(), roots.end());
            roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
            for (SeamKey root : roots)
            {
                finish_cluster(root, flush);
            }
            flush.push_back(tile);
        }
        // In tile order within one step, so the sinks see the same sequence on every run.
        std::sort(flush.begin(), flush.end());
        flush.erase(std::unique(flush.begin(), flush.end()), flush.end());
        for (std::size_t tile : flush)
        {
            auto it = held_.find(tile);
            if (it != held_.end() && it->second.retired && it->second.open_vertices == 0)
            {
                std::sort(it->second.welded.begin(), it->second.welded.end(),
                          [](const SeamVertex& p, const SeamVertex& q)
                          { return p.vertex < q.vertex; });
                held_vertices_ -= it->second.border.vertices.size();
                emit_tile_(tile, std::move(it->second.welded));
                held_.erase(it);
            }
        }
    }

    void finish_cluster(SeamKey root, std::vector<std::size_t>& flush)
    {
        std::vector<SeamKey> members = std::move(members_.at(root));
        for (SeamKey key : members)
        {
            if (!held_.at(seam_key_tile(key)).retired)
            {
                members_.at(root) = std::move(members);
                return;
            }
        }
        members_.erase(root);
        std::sort(members.begin(), members.end());
        bool same_tile_twice = false;
        for (std::size_t m = 1; m < members.size(); ++m)
        {
            same_tile_twice =
                same_tile_twice || seam_key_tile(members[m]) == seam_key_tile(members[m - 1]);
        }
        if (same_tile_twice)
        {
            ++stats_.ambiguous_clusters;
        }
        else
        {
            const auto cluster = static_cast<std::uint32_t>(stats_.clusters++);
            Vec3d sum(0.0, 0.0, 0.0);
            std::vector<SeamMember> listed;
            listed.reserve(members.size());
            for (SeamKey key : members)
            {
                const HeldTile& held = held_.at(seam_key_tile(key));
                sum += held.border.positions[seam_key_index(key)];
                listed.push_back(SeamMember{static_cast<std::uint32_t>(seam_key_tile(key)),
                                            held.border.vertices[seam_key_index(key)]});
            }
            const Vec3d position = sum / static_cast<double>(members.size());
            for (const SeamMember& member : listed)
            {
                held_.at(member.tile).welded.push_back({member.vertex, cluster, position});
            }
            if (emit_cluster_)
            {
                emit_cluster_(cluster, listed);
            }
        }
        for (SeamKey key : members)
        {
            parent_.erase(key);
            --held_.at(seam_key_tile(key)).open_vertices;
            flush.push_back(seam_key_tile(key));
        }
    }

    std::span<const Box3> boxes_;
    double tolerance_;
    const SeamTileSink& emit_tile_;
    const SeamClusterSink& emit_cluster_;
    SeamWeldStats stats_;
    std::unordered_map<std::size_t, HeldTile> held_;
    std::size_t held_vertices_ = 0;
    std::vector<std::size_t> active_;  //!< held tiles a later tile may still reach
    // Union-find over the vertices in clusters not final yet (singletons are not stored).
    std::unordered_map<SeamKey, SeamKey> parent_;
    std::unordered_map<SeamKey, std::vector<SeamKey>> members_;  //!< per root
};

}  // namespace

SeamWeldStats weld_seams(std::span<const Box3> boxes, double tolerance_m, const BorderReader& read,
                         const SeamTileSink& emit_tile, const SeamClusterSink& emit_cluster)
{
    std::vector<std::size_t> order(boxes.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (!(tolerance_m > 0.0) || boxes.size() < 2)
    {
        for (std::size_t tile : order)
        {
            emit_tile(tile, {});
        }
        return {};
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return boxes[a][0] < boxes[b][0]; });
    SeamSweep sweep(boxes, tolerance_m, emit_tile, emit_cluster);
    for (std::size_t tile : order)
    {
        sweep.enter(tile, box_is_empty(boxes[tile]) ? TileBorder{} : read(tile));
    }
    return sweep.finish();
}

std::int64_t seam_cluster(std::span<const SeamVertex> seam, std::uint32_t vertex)
{
    const auto found =
        std::lower_bound(seam.begin(), seam.end(), vertex,
                         [](const SeamVertex& s, std::uint32_t v) { return s.vertex < v; });
    if (found == seam.end() || found->vertex != vertex)
    {
        return -1;
    }
    return static_cast<std::int64_t>(found->cluster);
}

}  // namespace citylod::tiler::detail
