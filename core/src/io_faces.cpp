// Face clean-up of build_mesh: polygons over welded vertices -> triangles, every drop counted.

#include <algorithm>
#include <numeric>
#include <utility>

#include "citylod/core/polygon.h"

#include "detail/io_build.h"
#include "detail/io_hash.h"

namespace citylod::detail
{
namespace
{

// A triangle whose area is below this fraction of its longest edge squared is taken as zero-area:
// far above double rounding noise (~1e-16), far below any real facet (a 1 m edge with a 1e-12 m
// height). Chosen by us.
constexpr double kZeroAreaRatio = 1e-12;

std::uint64_t corner_set_hash(std::span<const std::uint32_t> sorted)
{
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (std::uint32_t c : sorted)
    {
        h = mix_bits(h ^ c);
    }
    return h;
}

Triangle sorted_triangle(const Triangle& t)
{
    Triangle s = t;
    if (s[0] > s[1])
    {
        std::swap(s[0], s[1]);
    }
    if (s[1] > s[2])
    {
        std::swap(s[1], s[2]);
    }
    if (s[0] > s[1])
    {
        std::swap(s[0], s[1]);
    }
    return s;
}

bool zero_area(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    const Vec3d ab = b - a;
    const Vec3d ac = c - a;
    const Vec3d bc = c - b;
    const double longest_sq = std::max({ab.sqrnorm(), ac.sqrnorm(), bc.sqrnorm()});
    const double limit = kZeroAreaRatio * longest_sq;
    return OpenMesh::cross(ab, ac).sqrnorm() <= limit * limit;
}

class FaceCleaner
{
public:
    FaceCleaner(const PolygonSoup& soup, std::span<const std::uint32_t> remap,
                const LocalPoints& points, LoadReport& report)
        : soup_(soup),
          remap_(remap),
          points_(points),
          report_(report),
          polygon_table_(polygon_bound(soup))
    {
        triangles_.reserve(triangle_bound(soup));
    }

    std::vector<Triangle> run()
    {
        for (std::size_t f = 0; f < soup_.face_count(); ++f)
        {
            polygon(f);
        }
        report_.duplicate_faces += drop_duplicate_triangles();
        return std::move(triangles_);
    }

private:
    static std::size_t triangle_bound(const PolygonSoup& soup)
    {
        std::size_t bound = 0;
        for (std::size_t f = 0; f < soup.face_count(); ++f)
        {
            bound += std::max<std::size_t>(soup.offsets[f + 1] - soup.offsets[f], 3) - 2;
        }
        return bound;
    }

    static std::size_t polygon_bound(const PolygonSoup& soup)
    {
        std::size_t bound = 0;
        for (std::size_t f = 0; f < soup.face_count(); ++f)
        {
            bound += soup.offsets[f + 1] - soup.offsets[f] > 3 ? 1U : 0U;
        }
        return bound;
    }

    void polygon(std::size_t f)
    {
        corners_.clear();
        for (std::uint32_t i = soup_.offsets[f]; i < soup_.offsets[f + 1]; ++i)
        {
            const std::uint32_t c = remap_[soup_.indices[i]];
            if (corners_.empty() || corners_.back() != c)
            {
                corners_.push_back(c);
            }
        }
        while (corners_.size() > 1 && corners_.front() == corners_.back())
        {
            corners_.pop_back();
        }
        report_.repeated_corners_removed +=
            (soup_.offsets[f + 1] - soup_.offsets[f]) - corners_.size();
        if (corners_.size() < 3)
        {
            ++report_.degenerate_faces;
            return;
        }
        if (corners_.size() == 3)
        {
            triangle({corners_[0], corners_[1], corners_[2]});
            return;
        }
        if (duplicate_polygon())
        {
            ++report_.duplicate_faces;
            return;
        }
        ++report_.polygons_triangulated;
        loop_.clear();
        for (std::uint32_t c : corners_)
        {
            loop_.push_back(points_[c]);
        }
        for (const auto& t : triangulate_polygon(loop_))
        {
            triangle({corners_[t[0]], corners_[t[1]], corners_[t[2]]});
        }
    }

    // Two polygons with the same corners would triangulate into overlapping, not equal, triangles
    // when their loops start at different corners, so duplicates are caught before triangulation.
    bool duplicate_polygon()
    {
        const auto begin = static_cast<std::uint32_t>(polygon_corners_.size());
        polygon_corners_.insert(polygon_corners_.end(), corners_.begin(), corners_.end());
        std::sort(polygon_corners_.begin() + begin, polygon_corners_.end());
        const auto end = static_cast<std::uint32_t>(polygon_corners_.size());
        const std::span<const std::uint32_t> key(polygon_corners_.data() + begin, end - begin);
        const auto id = static_cast<std::uint32_t>(polygon_ranges_.size());
        polygon_ranges_.push_back({begin, end});
        const std::uint32_t found = polygon_table_.find_or_insert(
            corner_set_hash(key), id,
            [&](std::uint32_t other)
            {
                const auto [b, e] = polygon_ranges_[other];
                return std::equal(polygon_corners_.begin() + b, polygon_corners_.begin() + e,
                                  key.begin(), key.end());
            });
        if (found != id)
        {
            polygon_ranges_.pop_back();
            polygon_corners_.resize(begin);
            return true;
        }
        return false;
    }

    void triangle(const Triangle& t)
    {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
            zero_area(points_[t[0]], points_[t[1]], points_[t[2]]))
        {
            ++report_.degenerate_faces;
            return;
        }
        triangles_.push_back(t);
    }

    // Equal corner sets have the same lowest corner, so duplicates are found within the buckets of
    // triangles by lowest corner (a counting sort): a few triangles each, and no random access into
    // a hash table of millions of triangles. The first of equal triangles is kept.
    std::size_t drop_duplicate_triangles()
    {
        std::vector<std::uint32_t> offsets(points_.size() + 1, 0);
        for (const Triangle& t : triangles_)
        {
            ++offsets[std::min({t[0], t[1], t[2]}) + 1];
        }
        std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
        std::vector<std::uint32_t> bucket(triangles_.size());
        {
            std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
            for (std::size_t f = 0; f < triangles_.size(); ++f)
            {
                const Triangle& t = triangles_[f];
                bucket[fill[std::min({t[0], t[1], t[2]})]++] = static_cast<std::uint32_t>(f);
            }
        }
        std::vector<std::uint8_t> duplicate(triangles_.size(), 0);
        std::size_t dropped = 0;
        std::vector<std::pair<Triangle, std::uint32_t>> keys;
        for (std::size_t v = 0; v < points_.size(); ++v)
        {
            if (offsets[v + 1] - offsets[v] < 2)
            {
                continue;
            }
            keys.clear();
            for (std::uint32_t i = offsets[v]; i < offsets[v + 1]; ++i)
            {
                keys.emplace_back(sorted_triangle(triangles_[bucket[i]]), bucket[i]);
            }
            std::sort(keys.begin(), keys.end());
            for (std::size_t i = 1; i < keys.size(); ++i)
            {
                if (keys[i].first == keys[i - 1].first)
                {
                    duplicate[keys[i].second] = 1;
                    ++dropped;
                }
            }
        }
        if (dropped > 0)
        {
            std::size_t kept = 0;
            for (std::size_t f = 0; f < triangles_.size(); ++f)
            {
                if (duplicate[f] == 0)
                {
                    triangles_[kept++] = triangles_[f];
                }
            }
            triangles_.resize(kept);
        }
        return dropped;
    }

    const PolygonSoup& soup_;
    std::span<const std::uint32_t> remap_;
    LocalPoints points_;
    LoadReport& report_;
    std::vector<Triangle> triangles_;
    IdHashTable polygon_table_;
    std::vector<std::uint32_t> corners_;
    std::vector<Vec3d> loop_;
    std::vector<std::uint32_t> polygon_corners_;
    std::vector<std::array<std::uint32_t, 2>> polygon_ranges_;
};

}  // namespace

std::vector<Triangle> clean_faces(const PolygonSoup& soup, std::span<const std::uint32_t> remap,
                                  const LocalPoints& points, LoadReport& report)
{
    FaceCleaner cleaner(soup, remap, points, report);
    return cleaner.run();
}

}  // namespace citylod::detail
