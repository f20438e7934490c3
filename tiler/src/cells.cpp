#include "detail/cells.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace citylod::tiler::detail
{
namespace
{

// Buckets items by their bbox on the grid (CSR); the counting pass and the filling pass share
// the visit.
template <class Boxes>
void bucket(const Boxes& boxes, std::size_t count, double x0, double y0, double size, int nx,
            int ny, std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& items)
{
    const auto cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    offsets.assign(cells + 1, 0);
    const auto index = [&](double v, double start, int n)
    { return std::clamp(static_cast<int>(std::floor((v - start) / size)), 0, n - 1); };
    for (int pass = 0; pass < 2; ++pass)
    {
        std::vector<std::uint32_t> cursor;
        if (pass == 1)
        {
            for (std::size_t c = 0; c < cells; ++c)
            {
                offsets[c + 1] += offsets[c];
            }
            items.resize(offsets[cells]);
            cursor.assign(offsets.begin(), offsets.end() - 1);
        }
        for (std::size_t k = 0; k < count; ++k)
        {
            const std::array<double, 4> box = boxes(k);
            const int i0 = index(box[0] - kOnOutline_m, x0, nx);
            const int i1 = index(box[2] + kOnOutline_m, x0, nx);
            const int j0 = index(box[1] - kOnOutline_m, y0, ny);
            const int j1 = index(box[3] + kOnOutline_m, y0, ny);
            for (int j = j0; j <= j1; ++j)
            {
                for (int i = i0; i <= i1; ++i)
                {
                    const auto c = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                                   static_cast<std::size_t>(i);
                    if (pass == 0)
                    {
                        ++offsets[c + 1];
                    }
                    else
                    {
                        items[cursor[c]++] = static_cast<std::uint32_t>(k);
                    }
                }
            }
        }
    }
}

bool less_point(const Point2& a, const Point2& b)
{
    return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
}

double point_segment_distance(const Segment& s, double x, double y)
{
    const double dx = s.b[0] - s.a[0];
    const double dy = s.b[1] - s.a[1];
    const double length2 = dx * dx + dy * dy;
    double t = 0.0;
    if (length2 > 0.0)
    {
        t = std::clamp(((x - s.a[0]) * dx + (y - s.a[1]) * dy) / length2, 0.0, 1.0);
    }
    const double px = s.a[0] + t * dx - x;
    const double py = s.a[1] + t * dy - y;
    return std::sqrt(px * px + py * py);
}

}  // namespace

double line_distance(const Segment& s, double x, double y)
{
    const double dx = s.b[0] - s.a[0];
    const double dy = s.b[1] - s.a[1];
    const double length = std::sqrt(dx * dx + dy * dy);
    return (dx * (y - s.a[1]) - dy * (x - s.a[0])) / length;
}

CellIndex::CellIndex(std::vector<Cell> cells) : cells_(std::move(cells))
{
    double minx = std::numeric_limits<double>::infinity();
    double miny = minx;
    double maxx = -minx;
    double maxy = -minx;
    for (std::uint32_t c = 0; c < cells_.size(); ++c)
    {
        Cell& cell = cells_[c];
        cell.bbox = {
            std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
        for (const Ring& ring : cell.rings)
        {
            const std::size_t n = ring.points.size();
            for (std::size_t k = 0; k < n; ++k)
            {
                const Point2& p = ring.points[k];
                const Point2& q = ring.points[(k + 1) % n];
                cell.bbox[0] = std::min(cell.bbox[0], p[0]);
                cell.bbox[1] = std::min(cell.bbox[1], p[1]);
                cell.bbox[2] = std::max(cell.bbox[2], p[0]);
                cell.bbox[3] = std::max(cell.bbox[3], p[1]);
                if (p == q)
                {
                    continue;
                }
                segments_.push_back(less_point(p, q) ? Segment{p, q, c} : Segment{q, p, c});
            }
        }
        minx = std::min(minx, cell.bbox[0]);
        miny = std::min(miny, cell.bbox[1]);
        maxx = std::max(maxx, cell.bbox[2]);
        maxy = std::max(maxy, cell.bbox[3]);
    }
    if (segments_.empty())
    {
        return;
    }
    const double width = std::max(maxx - minx, 1e-3);
    const double height = std::max(maxy - miny, 1e-3);
    size_ = std::max(std::sqrt(width * height / static_cast<double>(segments_.size())) * 2.0, 0.5);
    nx_ = std::clamp(static_cast<int>(width / size_) + 1, 1, 2048);
    ny_ = std::clamp(static_cast<int>(height / size_) + 1, 1, 2048);
    size_ = std::max(width / nx_, height / ny_) * (1.0 + 1e-9);
    x0_ = minx;
    y0_ = miny;
    bucket(
        [&](std::size_t k)
        {
            const Segment& s = segments_[k];
            return std::array<double, 4>{s.a[0], std::min(s.a[1], s.b[1]), s.b[0],
                                         std::max(s.a[1], s.b[1])};
        },
        segments_.size(), x0_, y0_, size_, nx_, ny_, segment_offsets_, segment_items_);
    bucket([&](std::size_t k) { return cells_[k].bbox; }, cells_.size(), x0_, y0_, size_, nx_, ny_,
           cell_offsets_, cell_items_);
}

void CellIndex::segments_near(double minx, double miny, double maxx, double maxy,
                              std::vector<std::uint32_t>& out) const
{
    out.clear();
    if (nx_ == 0)
    {
        return;
    }
    minx -= kOnLine_m;
    miny -= kOnLine_m;
    maxx += kOnLine_m;
    maxy += kOnLine_m;
    if (maxx < x0_ || maxy < y0_ || minx > x0_ + size_ * nx_ || miny > y0_ + size_ * ny_)
    {
        return;
    }
    const auto index = [&](double v, double start, int n)
    { return std::clamp(static_cast<int>(std::floor((v - start) / size_)), 0, n - 1); };
    for (int j = index(miny, y0_, ny_); j <= index(maxy, y0_, ny_); ++j)
    {
        for (int i = index(minx, x0_, nx_); i <= index(maxx, x0_, nx_); ++i)
        {
            const auto c = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                           static_cast<std::size_t>(i);
            for (std::uint32_t k = segment_offsets_[c]; k < segment_offsets_[c + 1]; ++k)
            {
                const Segment& s = segments_[segment_items_[k]];
                if (s.a[0] <= maxx && s.b[0] >= minx && std::max(s.a[1], s.b[1]) >= miny &&
                    std::min(s.a[1], s.b[1]) <= maxy)
                {
                    out.push_back(segment_items_[k]);
                }
            }
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

void CellIndex::cells_near(double x, double y, std::vector<std::uint32_t>& out) const
{
    out.clear();
    if (nx_ == 0 || x < x0_ - kOnOutline_m || y < y0_ - kOnOutline_m ||
        x > x0_ + size_ * nx_ + kOnOutline_m || y > y0_ + size_ * ny_ + kOnOutline_m)
    {
        return;
    }
    const int i = std::clamp(static_cast<int>(std::floor((x - x0_) / size_)), 0, nx_ - 1);
    const int j = std::clamp(static_cast<int>(std::floor((y - y0_) / size_)), 0, ny_ - 1);
    const auto c =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
    for (std::uint32_t k = cell_offsets_[c]; k < cell_offsets_[c + 1]; ++k)
    {
        const Cell& cell = cells_[cell_items_[k]];
        if (x >= cell.bbox[0] - kOnOutline_m && x <= cell.bbox[2] + kOnOutline_m &&
            y >= cell.bbox[1] - kOnOutline_m && y <= cell.bbox[3] + kOnOutline_m)
        {
            out.push_back(cell_items_[k]);
        }
    }
    std::sort(out.begin(), out.end());
}

bool CellIndex::locate(const Cell& cell, double x, double y, double& distance) const
{
    bool inside = false;
    distance = std::numeric_limits<double>::infinity();
    for (const Ring& ring : cell.rings)
    {
        const std::size_t n = ring.points.size();
        for (std::size_t k = 0, prev = n - 1; k < n; prev = k++)
        {
            const Point2& p = ring.points[k];
            const Point2& q = ring.points[prev];
            distance = std::min(distance, point_segment_distance(Segment{p, q, 0}, x, y));
            if ((p[1] > y) != (q[1] > y))
            {
                const double cross_x = p[0] + (y - p[1]) * (q[0] - p[0]) / (q[1] - p[1]);
                if (x < cross_x)
                {
                    inside = !inside;
                }
            }
        }
    }
    return inside;
}

std::int32_t CellIndex::owner(double x, double y) const
{
    thread_local std::vector<std::uint32_t> near;
    cells_near(x, y, near);
    for (std::int32_t priority = 0; priority < 2; ++priority)
    {
        std::int32_t on_outline = -1;
        for (std::uint32_t c : near)
        {
            const Cell& cell = cells_[c];
            if (cell.priority != priority)
            {
                continue;
            }
            double distance = 0.0;
            if (locate(cell, x, y, distance) && distance > kOnLine_m)
            {
                return cell.building;
            }
            if (distance <= kOnLine_m && on_outline < 0)
            {
                on_outline = cell.building;
            }
        }
        if (on_outline >= 0)
        {
            return on_outline;
        }
    }
    return -1;
}

std::int32_t CellIndex::facade_owner(std::span<const Vec3d> polygon) const
{
    double x = 0.0;
    double y = 0.0;
    for (const auto& p : polygon)
    {
        x += p[0];
        y += p[1];
    }
    x /= static_cast<double>(polygon.size());
    y /= static_cast<double>(polygon.size());
    const std::int32_t by_point = owner(x, y);
    if (by_point >= 0)
    {
        return by_point;
    }
    thread_local std::vector<std::uint32_t> near;
    cells_near(x, y, near);
    for (std::int32_t priority = 0; priority < 2; ++priority)
    {
        for (std::uint32_t c : near)
        {
            const Cell& cell = cells_[c];
            if (cell.priority != priority)
            {
                continue;
            }
            bool close = true;
            for (const auto& p : polygon)
            {
                double distance = 0.0;
                (void)locate(cell, p[0], p[1], distance);
                close = close && distance <= kOnOutline_m;
            }
            if (close)
            {
                return cell.building;
            }
        }
    }
    return -1;
}

}  // namespace citylod::tiler::detail
