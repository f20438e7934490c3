#include "detail/building_soup.h"

#include <bit>
#include <cmath>

#include "detail/tile_soup.h"

namespace citylod::tiler::detail
{

std::size_t PositionHash::operator()(const PositionKey& k) const
{
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
    h ^= k.y + 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= k.z + 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h ^ (h >> 29));
}

PositionKey position_key(const Vec3d& p)
{
    // + 0.0 makes -0.0 and 0.0 one key.
    return PositionKey{std::bit_cast<std::uint64_t>(p[0] + 0.0),
                       std::bit_cast<std::uint64_t>(p[1] + 0.0),
                       std::bit_cast<std::uint64_t>(p[2] + 0.0)};
}

std::uint32_t BuildingSoup::vertex(const Vec3d& p)
{
    const auto [it, inserted] =
        index_.try_emplace(position_key(p), static_cast<std::uint32_t>(points_.size()));
    if (inserted)
    {
        points_.push_back(p);
    }
    return it->second;
}

void BuildingSoup::add_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const std::uint32_t ia = vertex(a);
    const std::uint32_t ib = vertex(b);
    const std::uint32_t ic = vertex(c);
    if (ia == ib || ib == ic || ia == ic)
    {
        return;  // collapsed by the weld: no area
    }
    indices_.insert(indices_.end(), {ia, ib, ic});
}

void BuildingSoup::lock(const Vec3d& p)
{
    locked_.insert(position_key(p));
}

Result<BuildingMesh> BuildingSoup::finish(const std::string& name,
                                          const std::array<double, 3>& crs_offset,
                                          bool allow_empty) const
{
    BuildingMesh out;
    if (indices_.empty())
    {
        if (!allow_empty)
        {
            return Status::error(Errc::empty_mesh, name + ": no faces");
        }
        set_mesh_origin(out.mesh, Vec3d(crs_offset[0], crs_offset[1], crs_offset[2]));
        return out;
    }
    Box3 box = empty_box();
    for (const Vec3d& p : points_)
    {
        grow(box, p);
    }
    const Vec3d origin(std::round(0.5 * (box[0] + box[3])) + 0.0,
                       std::round(0.5 * (box[1] + box[4])) + 0.0,
                       std::round(0.5 * (box[2] + box[5])) + 0.0);
    PolygonSoup soup;
    soup.points.reserve(points_.size());
    std::unordered_map<PositionKey, std::uint32_t, PositionHash> local_index;
    std::vector<char> locked(points_.size(), 0);
    for (std::size_t i = 0; i < points_.size(); ++i)
    {
        soup.points.push_back(points_[i] - origin);
        local_index.emplace(position_key(soup.points.back()), static_cast<std::uint32_t>(i));
        locked[i] = locked_.count(position_key(points_[i])) != 0 ? 1 : 0;
    }
    soup.indices = indices_;
    soup.offsets.reserve(indices_.size() / 3 + 1);
    for (std::size_t f = 1; f <= indices_.size() / 3; ++f)
    {
        soup.offsets.push_back(static_cast<std::uint32_t>(3 * f));
    }
    Result<LoadedMesh> built =
        build_mesh(soup, name, ReadOptions{.weld_tolerance_m = 0.0, .recentre = false});
    if (!built)
    {
        if (allow_empty && built.status.code == Errc::empty_mesh)
        {
            set_mesh_origin(out.mesh, Vec3d(crs_offset[0], crs_offset[1], crs_offset[2]));
            return out;
        }
        return built.status;
    }
    out.mesh = std::move(built->mesh);
    out.report = built->report;
    out.locked_vertices.assign(out.mesh.n_vertices(), 0);
    for (auto v : out.mesh.vertices())
    {
        const auto found = local_index.find(position_key(out.mesh.point(v)));
        if (found != local_index.end())
        {
            out.locked_vertices[static_cast<std::size_t>(v.idx())] = locked[found->second];
        }
    }
    set_mesh_origin(out.mesh, origin + Vec3d(crs_offset[0], crs_offset[1], crs_offset[2]));
    return out;
}

}  // namespace citylod::tiler::detail
