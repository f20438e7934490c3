#include "detail/tile_soup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "citylod/core/io.h"

namespace citylod::tiler::detail
{

Box3 empty_box()
{
    const double inf = std::numeric_limits<double>::infinity();
    return Box3{inf, inf, inf, -inf, -inf, -inf};
}

void grow(Box3& box, const Vec3d& p)
{
    for (int k = 0; k < 3; ++k)
    {
        const auto lo = static_cast<std::size_t>(k);
        box[lo] = std::min(box[lo], p[k]);
        box[lo + 3] = std::max(box[lo + 3], p[k]);
    }
}

void grow(Box3& box, const Box3& other)
{
    for (std::size_t k = 0; k < 3; ++k)
    {
        box[k] = std::min(box[k], other[k]);
        box[k + 3] = std::max(box[k + 3], other[k + 3]);
    }
}

bool box_is_empty(const Box3& box)
{
    return box[0] > box[3];
}

bool boxes_overlap_xy(const Box3& a, const Box3& b, double margin)
{
    return a[0] <= b[3] + margin && b[0] <= a[3] + margin && a[1] <= b[4] + margin &&
           b[1] <= a[4] + margin;
}

std::size_t TileSoup::bytes() const
{
    return points.capacity() * sizeof(Vec3d) + triangles.capacity() * sizeof(Triangle) +
           boundary_vertices.capacity() * sizeof(std::uint32_t) + sizeof(TileSoup);
}

Result<TileSoup> load_tile_soup(const std::filesystem::path& path)
{
    // read_soup: read_mesh's vertices and faces without its OpenMesh topology, which a tile never
    // needs (about a third of a read's time, and most of its memory).
    Result<LoadedSoup> loaded = read_soup(path);
    if (!loaded)
    {
        return loaded.status;
    }
    TileSoup soup;
    soup.points = std::move(loaded->points);
    // Points back to export coordinates the way the mesh's would be: (file - origin) + origin.
    for (Vec3d& p : soup.points)
    {
        p += loaded->origin;
        grow(soup.bbox, p);
    }
    soup.triangles = std::move(loaded->triangles);
    soup.boundary_vertices = std::move(loaded->boundary_vertices);
    return soup;
}

double triangle_area(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    return 0.5 * OpenMesh::cross(b - a, c - a).norm();
}

TileStats tile_stats(const TileSoup& soup)
{
    TileStats stats;
    for (const Triangle& t : soup.triangles)
    {
        const Vec3d& a = soup.points[t[0]];
        const Vec3d& b = soup.points[t[1]];
        const Vec3d& c = soup.points[t[2]];
        stats.edge_length_sum += (b - a).norm() + (c - b).norm() + (a - c).norm();
        stats.edge_count += 3;
        stats.area_sum += triangle_area(a, b, c);
    }
    stats.face_count = soup.triangles.size();
    return stats;
}

TriangleGrid::TriangleGrid(const TileSoup& soup)
{
    if (soup.triangles.empty() || box_is_empty(soup.bbox))
    {
        return;
    }
    const double width = std::max(soup.bbox[3] - soup.bbox[0], 1e-6);
    const double height = std::max(soup.bbox[4] - soup.bbox[1], 1e-6);
    // About four triangles per cell, and never more cells than triangles.
    cell_ = std::max(std::sqrt(width * height * 4.0 / static_cast<double>(soup.triangles.size())),
                     1e-3);
    x0_ = soup.bbox[0];
    y0_ = soup.bbox[1];
    nx_ = std::clamp(static_cast<int>(width / cell_) + 1, 1, 4096);
    ny_ = std::clamp(static_cast<int>(height / cell_) + 1, 1, 4096);
    cell_ = std::max(width / nx_, height / ny_) * (1.0 + 1e-9);
    const auto cell_of = [&](double value, double start, int count)
    { return std::clamp(static_cast<int>(std::floor((value - start) / cell_)), 0, count - 1); };
    const auto cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    offsets_.assign(cells + 1, 0);
    for (int pass = 0; pass < 2; ++pass)
    {
        std::vector<std::uint32_t> cursor;
        if (pass == 1)
        {
            for (std::size_t c = 0; c < cells; ++c)
            {
                offsets_[c + 1] += offsets_[c];
            }
            items_.resize(offsets_[cells]);
            cursor.assign(offsets_.begin(), offsets_.end() - 1);
        }
        for (std::size_t t = 0; t < soup.triangles.size(); ++t)
        {
            const Vec3d& a = soup.points[soup.triangles[t][0]];
            const Vec3d& b = soup.points[soup.triangles[t][1]];
            const Vec3d& c = soup.points[soup.triangles[t][2]];
            const int i0 = cell_of(std::min({a[0], b[0], c[0]}), x0_, nx_);
            const int i1 = cell_of(std::max({a[0], b[0], c[0]}), x0_, nx_);
            const int j0 = cell_of(std::min({a[1], b[1], c[1]}), y0_, ny_);
            const int j1 = cell_of(std::max({a[1], b[1], c[1]}), y0_, ny_);
            for (int j = j0; j <= j1; ++j)
            {
                for (int i = i0; i <= i1; ++i)
                {
                    const auto cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                                      static_cast<std::size_t>(i);
                    if (pass == 0)
                    {
                        ++offsets_[cell + 1];
                    }
                    else
                    {
                        items_[cursor[cell]++] = static_cast<std::uint32_t>(t);
                    }
                }
            }
        }
    }
}

std::vector<std::uint32_t> TriangleGrid::query(double minx, double miny, double maxx,
                                               double maxy) const
{
    std::vector<std::uint32_t> found;
    if (nx_ == 0 || maxx < x0_ || maxy < y0_ || minx > x0_ + cell_ * nx_ ||
        miny > y0_ + cell_ * ny_)
    {
        return found;
    }
    const auto cell_of = [&](double value, double start, int count)
    { return std::clamp(static_cast<int>(std::floor((value - start) / cell_)), 0, count - 1); };
    const int i0 = cell_of(minx, x0_, nx_);
    const int i1 = cell_of(maxx, x0_, nx_);
    const int j0 = cell_of(miny, y0_, ny_);
    const int j1 = cell_of(maxy, y0_, ny_);
    for (int j = j0; j <= j1; ++j)
    {
        for (int i = i0; i <= i1; ++i)
        {
            const auto cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                              static_cast<std::size_t>(i);
            found.insert(found.end(), items_.begin() + offsets_[cell],
                         items_.begin() + offsets_[cell + 1]);
        }
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    return found;
}

std::size_t TriangleGrid::bytes() const
{
    return (offsets_.capacity() + items_.capacity()) * sizeof(std::uint32_t);
}

}  // namespace citylod::tiler::detail
