#include "tile_clip.h"

#include <map>
#include <utility>

namespace citylod::gen::detail
{

double face_area(const Soup& soup, std::size_t face)
{
    const auto& f = soup.faces[face];
    const Vec3d& a = soup.points[f[0]];
    return 0.5 * OpenMesh::cross(soup.points[f[1]] - a, soup.points[f[2]] - a).norm();
}

void split_at(Soup& soup, int axis, double c)
{
    const auto side = [&](std::uint32_t v)
    {
        const double d = soup.points[v][axis] - c;
        return d < 0.0 ? -1 : (d > 0.0 ? 1 : 0);
    };
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> cut_of;
    const auto cut = [&](std::uint32_t a, std::uint32_t b)
    {
        const auto key = std::minmax(a, b);
        const auto it = cut_of.find(key);
        if (it != cut_of.end())
        {
            return it->second;
        }
        const Vec3d& p = soup.points[key.first];
        const Vec3d& q = soup.points[key.second];
        const double t = (c - p[axis]) / (q[axis] - p[axis]);
        Vec3d m = p + (q - p) * t;
        m[axis] = c;
        const auto index = static_cast<std::uint32_t>(soup.points.size());
        soup.points.push_back(m);
        cut_of.emplace(key, index);
        return index;
    };

    const std::size_t count = soup.faces.size();
    for (std::size_t f = 0; f < count; ++f)
    {
        const std::array<std::uint32_t, 3> tri = soup.faces[f];
        const std::array<int, 3> s{side(tri[0]), side(tri[1]), side(tri[2])};
        const bool below = s[0] < 0 || s[1] < 0 || s[2] < 0;
        const bool above = s[0] > 0 || s[1] > 0 || s[2] > 0;
        if (!below || !above)
        {
            continue;
        }
        const int part = soup.face_part[f];
        const auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t d)
        {
            soup.faces.push_back({a, b, d});
            soup.face_part.push_back(part);
        };
        // Rotate (keeping the orientation) so corner 0 is the special one: on the line, or alone
        // on its side.
        int k = 0;
        if (s[0] == 0 || s[1] == 0 || s[2] == 0)
        {
            while (s[static_cast<std::size_t>(k)] != 0)
            {
                ++k;
            }
            const std::uint32_t a = tri[static_cast<std::size_t>(k)];
            const std::uint32_t b = tri[static_cast<std::size_t>((k + 1) % 3)];
            const std::uint32_t d = tri[static_cast<std::size_t>((k + 2) % 3)];
            const std::uint32_t m = cut(b, d);
            soup.faces[f] = {a, b, m};
            add(a, m, d);
            continue;
        }
        for (k = 0; k < 3; ++k)
        {
            const int here = s[static_cast<std::size_t>(k)];
            if (here != s[static_cast<std::size_t>((k + 1) % 3)] &&
                here != s[static_cast<std::size_t>((k + 2) % 3)])
            {
                break;
            }
        }
        const std::uint32_t a = tri[static_cast<std::size_t>(k)];
        const std::uint32_t b = tri[static_cast<std::size_t>((k + 1) % 3)];
        const std::uint32_t d = tri[static_cast<std::size_t>((k + 2) % 3)];
        const std::uint32_t mab = cut(a, b);
        const std::uint32_t mad = cut(a, d);
        soup.faces[f] = {a, mab, mad};
        add(mab, b, d);
        add(mab, d, mad);
    }
}

}  // namespace citylod::gen::detail
