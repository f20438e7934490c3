#include "detail/soup_components.h"

#include <cmath>
#include <numbers>
#include <numeric>

namespace citylod::tiler::detail
{
namespace
{

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t i)
{
    while (parent[i] != i)
    {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

}  // namespace

std::vector<std::int32_t> soup_components(const TileSoup& soup, const std::vector<char>& keep,
                                          std::int32_t& count)
{
    std::vector<std::uint32_t> parent(soup.points.size());
    std::iota(parent.begin(), parent.end(), 0U);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    {
        if (keep[f] == 0)
        {
            continue;
        }
        const Triangle& t = soup.triangles[f];
        for (int k = 1; k < 3; ++k)
        {
            const std::uint32_t a = find_root(parent, t[0]);
            const std::uint32_t b = find_root(parent, t[static_cast<std::size_t>(k)]);
            if (a != b)
            {
                parent[std::max(a, b)] = std::min(a, b);
            }
        }
    }
    std::vector<std::int32_t> label_of_root(soup.points.size(), -1);
    std::vector<std::int32_t> component(soup.triangles.size(), -1);
    count = 0;
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    {
        if (keep[f] == 0)
        {
            continue;
        }
        const std::uint32_t root = find_root(parent, soup.triangles[f][0]);
        if (label_of_root[root] < 0)
        {
            label_of_root[root] = count++;
        }
        component[f] = label_of_root[root];
    }
    return component;
}

std::vector<char> ground_faces(const TileSoup& soup, const TerrainGrid& terrain,
                               const GroundRule& rule)
{
    const double min_cos = std::cos(rule.max_slope_deg * std::numbers::pi / 180.0);
    std::vector<char> ground(soup.triangles.size(), 0);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    {
        const Triangle& t = soup.triangles[f];
        const Vec3d& a = soup.points[t[0]];
        const Vec3d& b = soup.points[t[1]];
        const Vec3d& c = soup.points[t[2]];
        const Vec3d n = OpenMesh::cross(b - a, c - a);
        const double length = n.norm();
        if (!(length > 0.0) || std::abs(n[2]) < min_cos * length)
        {
            continue;
        }
        bool low = true;
        for (const Vec3d* p : {&a, &b, &c})
        {
            low = low && (*p)[2] <= terrain.height((*p)[0], (*p)[1]) + rule.height_m;
        }
        ground[f] = low ? 1 : 0;
    }
    return ground;
}

}  // namespace citylod::tiler::detail
