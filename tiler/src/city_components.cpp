// The `components` split: connected components after seam welding, clutter by area, and the
// optional ground split (soup_components.h, terrain.h).

#include <algorithm>
#include <cstdio>
#include <limits>
#include <numeric>

#include "detail/city_impl.h"

namespace citylod::tiler::detail
{
namespace
{

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i)
{
    while (parent[i] != i)
    {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

struct Aggregate
{
    double area = 0.0;
    std::size_t faces = 0;
    Box3 box = empty_box();
    std::vector<std::pair<std::uint32_t, std::int32_t>> parts;
};

// One seam member as pass 2 sees it: its tile component (-1: only ground faces) and whether its
// faces are of several components.
struct MemberInfo
{
    std::int32_t component = -1;
    bool mixed = false;
};

}  // namespace

Status CityImpl::index_components()
{
    std::vector<std::size_t> node_offset(tiles_.size() + 1, 0);
    std::vector<Aggregate> nodes;
    // Parallel to cluster_members_: what each member's tile says of it.
    std::vector<MemberInfo> members(cluster_members_.size());
    const std::size_t cluster_count = cluster_member_offsets_.size() - 1;
    for (std::size_t t = 0; t < tiles_.size(); ++t)
    {
        Result<std::shared_ptr<const TileData>> data = tile(t);
        if (!data)
        {
            return data.status;
        }
        const TileData& d = **data;
        const std::size_t count = d.component_offsets.size() - 1;
        node_offset[t + 1] = node_offset[t] + count;
        for (std::size_t c = 0; c < count; ++c)
        {
            Aggregate node;
            for (std::uint32_t k = d.component_offsets[c]; k < d.component_offsets[c + 1]; ++k)
            {
                const Triangle& tri = d.soup.triangles[d.component_faces[k]];
                const Vec3d& a = d.soup.points[tri[0]];
                const Vec3d& b = d.soup.points[tri[1]];
                const Vec3d& p = d.soup.points[tri[2]];
                node.area += triangle_area(a, b, p);
                grow(node.box, a);
                grow(node.box, b);
                grow(node.box, p);
            }
            node.faces = d.component_offsets[c + 1] - d.component_offsets[c];
            node.parts.push_back({static_cast<std::uint32_t>(t), static_cast<std::int32_t>(c)});
            nodes.push_back(std::move(node));
        }
        // The component of each seam vertex: any face of it (all its non-ground faces share one).
        std::vector<std::int32_t> vertex_component(d.soup.points.size(), -1);
        for (std::size_t f = 0; f < d.soup.triangles.size(); ++f)
        {
            if (d.component[f] >= 0)
            {
                for (std::uint32_t v : d.soup.triangles[f])
                {
                    vertex_component[v] = d.component[f];
                }
            }
        }
        for (const SeamVertex& welded : d.seam)
        {
            for (std::uint32_t m = cluster_member_offsets_[welded.cluster];
                 m < cluster_member_offsets_[welded.cluster + 1]; ++m)
            {
                if (cluster_members_[m].tile == t && cluster_members_[m].vertex == welded.vertex)
                {
                    members[m] = MemberInfo{vertex_component[welded.vertex],
                                            d.vertex_mixed[welded.vertex] != 0};
                }
            }
        }
    }

    std::vector<std::size_t> parent(nodes.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    for (std::size_t c = 0; c < cluster_count; ++c)
    {
        std::size_t first = std::numeric_limits<std::size_t>::max();
        for (std::uint32_t m = cluster_member_offsets_[c]; m < cluster_member_offsets_[c + 1]; ++m)
        {
            if (members[m].component < 0)
            {
                continue;
            }
            const std::size_t node = node_offset[cluster_members_[m].tile] +
                                     static_cast<std::size_t>(members[m].component);
            if (first == std::numeric_limits<std::size_t>::max())
            {
                first = node;
                continue;
            }
            const std::size_t a = find_root(parent, first);
            const std::size_t b = find_root(parent, node);
            if (a != b)
            {
                parent[std::max(a, b)] = std::min(a, b);
            }
        }
    }
    std::vector<Aggregate> groups;
    std::vector<std::size_t> group_of(nodes.size(), std::numeric_limits<std::size_t>::max());
    for (std::size_t n = 0; n < nodes.size(); ++n)
    {
        const std::size_t root = find_root(parent, n);
        if (group_of[root] == std::numeric_limits<std::size_t>::max())
        {
            group_of[root] = groups.size();
            groups.emplace_back();
        }
        Aggregate& group = groups[group_of[root]];
        group.area += nodes[n].area;
        group.faces += nodes[n].faces;
        grow(group.box, nodes[n].box);
        group.parts.insert(group.parts.end(), nodes[n].parts.begin(), nodes[n].parts.end());
    }

    std::vector<std::size_t> order;
    std::size_t clutter = 0;
    for (std::size_t g = 0; g < groups.size(); ++g)
    {
        if (groups[g].area >= clutter_area_)
        {
            order.push_back(g);
        }
        else
        {
            ++clutter;
        }
    }
    // Numbered by position (the lowest corner of the bbox, then area), which does not depend on
    // the tiling.
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b)
              {
                  const Box3& p = groups[a].box;
                  const Box3& q = groups[b].box;
                  if (p[0] != q[0])
                      return p[0] < q[0];
                  if (p[1] != q[1])
                      return p[1] < q[1];
                  if (p[2] != q[2])
                      return p[2] < q[2];
                  return groups[a].area > groups[b].area;
              });
    int width = 4;
    for (std::size_t n = order.size(); n >= 10000; n /= 10)
    {
        ++width;
    }
    component_building_.assign(tiles_.size(), {});
    for (std::size_t t = 0; t < tiles_.size(); ++t)
    {
        component_building_[t].assign(node_offset[t + 1] - node_offset[t], -1);
    }
    std::vector<BuildingEntry> all;
    for (std::size_t k = 0; k < order.size(); ++k)
    {
        Aggregate& group = groups[order[k]];
        std::sort(group.parts.begin(), group.parts.end());
        BuildingEntry entry;
        std::string digits = std::to_string(k);
        if (digits.size() < static_cast<std::size_t>(width))
        {
            digits.insert(0, static_cast<std::size_t>(width) - digits.size(), '0');
        }
        entry.ref.id = "c" + digits;
        entry.box = group.box;
        entry.parts = group.parts;
        for (const auto& [t, c] : group.parts)
        {
            component_building_[t][static_cast<std::size_t>(c)] = static_cast<std::int32_t>(k);
            if (entry.tiles.empty() || entry.tiles.back() != t)
            {
                entry.tiles.push_back(t);
                entry.ref.source_tiles.push_back(tiles_[t].name);
            }
        }
        std::sort(entry.ref.source_tiles.begin(), entry.ref.source_tiles.end());
        for (std::size_t i = 0; i < 3; ++i)
        {
            entry.ref.bbox[i] = group.box[i] + georef_.origin[i];
            entry.ref.bbox[i + 3] = group.box[i + 3] + georef_.origin[i];
        }
        const double cx = 0.5 * (group.box[0] + group.box[3]);
        const double cy = 0.5 * (group.box[1] + group.box[4]);
        entry.ref.reference_point = {cx + georef_.origin[0], cy + georef_.origin[1],
                                     entry.ref.bbox[2]};
        entry.ref.owner_tile = owner_tile(cx, cy);
        entry.ref.face_estimate = group.faces;
        all.push_back(std::move(entry));
    }
    if (clutter > 0)
    {
        warnings_.push_back(
            spec_.input.string() + ": " + std::to_string(clutter) + " components smaller than " +
            std::to_string(clutter_area_) + " m2 taken as clutter (" +
            (spec_.keep_small_components ? "kept in the tile remainders" : "dropped") + ")");
    }
    cluster_shared_.assign(cluster_count, false);
    for (std::size_t c = 0; c < cluster_count; ++c)
    {
        std::int32_t owner = std::numeric_limits<std::int32_t>::min();
        for (std::uint32_t m = cluster_member_offsets_[c]; m < cluster_member_offsets_[c + 1]; ++m)
        {
            const MemberInfo& info = members[m];
            const std::int32_t o =
                info.component < 0 ? -1
                                   : component_building_[cluster_members_[m].tile]
                                                        [static_cast<std::size_t>(info.component)];
            if (info.mixed || (owner != std::numeric_limits<std::int32_t>::min() && o != owner))
            {
                cluster_shared_[c] = true;
            }
            owner = o;
        }
    }
    // The members were for this pass only; what the loaders need is one bit per cluster.
    std::vector<std::uint32_t>().swap(cluster_member_offsets_);
    std::vector<SeamMember>().swap(cluster_members_);
    all_ = std::move(all);
    return Status::success();
}

Result<BuildingMesh> CityImpl::load_component_building(const BuildingEntry& entry) const
{
    BuildingSoup soup;
    for (const std::uint32_t t : entry.tiles)
    {
        Result<std::shared_ptr<const TileData>> data = tile(t);
        if (!data)
        {
            return data.status;
        }
        const TileData& d = **data;
        for (const auto& [part_tile, c] : entry.parts)
        {
            if (part_tile != t)
            {
                continue;
            }
            const auto cu = static_cast<std::size_t>(c);
            for (std::uint32_t k = d.component_offsets[cu]; k < d.component_offsets[cu + 1]; ++k)
            {
                const Triangle& tri = d.soup.triangles[d.component_faces[k]];
                soup.add_triangle(d.soup.points[tri[0]], d.soup.points[tri[1]],
                                  d.soup.points[tri[2]]);
                for (std::uint32_t v : tri)
                {
                    bool shared = d.vertex_mixed[v] != 0;
                    if (!shared)
                    {
                        const std::int64_t cluster = seam_cluster(d.seam, v);
                        shared = cluster >= 0 && cluster_shared_[static_cast<std::size_t>(cluster)];
                    }
                    if (shared)
                    {
                        soup.lock(d.soup.points[v]);
                    }
                }
            }
        }
    }
    return soup.finish("building " + entry.ref.id, georef_.origin, false);
}

Result<BuildingMesh> CityImpl::load_component_remainder(std::size_t t) const
{
    Result<std::shared_ptr<const TileData>> data = tile(t);
    if (!data)
    {
        return data.status;
    }
    const TileData& d = **data;
    BuildingSoup soup;
    for (std::size_t f = 0; f < d.soup.triangles.size(); ++f)
    {
        const std::int32_t c = d.component[f];
        const bool in_remainder =
            c < 0 || (spec_.keep_small_components &&
                      component_building_[t][static_cast<std::size_t>(c)] < 0);
        if (!in_remainder)
        {
            continue;
        }
        const Triangle& tri = d.soup.triangles[f];
        soup.add_triangle(d.soup.points[tri[0]], d.soup.points[tri[1]], d.soup.points[tri[2]]);
        for (std::uint32_t v : tri)
        {
            if (d.vertex_mixed[v] != 0)
            {
                soup.lock(d.soup.points[v]);
            }
        }
    }
    for (const SeamVertex& welded : d.seam)
    {
        soup.lock(d.soup.points[welded.vertex]);
    }
    return soup.finish("remainder of " + tiles_[t].name, georef_.origin, true);
}

}  // namespace citylod::tiler::detail
