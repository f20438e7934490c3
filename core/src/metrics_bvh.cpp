// The triangle BVH of the metrics (see detail/triangle_bvh.h).
//
// References:
//   I. Wald. On fast construction of SAH-based bounding volume hierarchies. IEEE Symposium on
//   Interactive Ray Tracing, 2007 (binned SAH).
//   C. Ericson. Real-Time Collision Detection. Morgan Kaufmann, 2005, 5.1.5 (closest point on a
//   triangle) and 6.3 (top-down construction).

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "detail/closest_point.h"
#include "detail/triangle_bvh.h"

namespace citylod::detail
{
namespace
{

constexpr std::uint32_t kMaxLeafTriangles = 4;
constexpr std::size_t kBins = 16;
// Below this depth splits follow the SAH; deeper, the median, so the depth (and the query stack)
// stays bounded even on adversarial inputs: at most kSahDepth + log2(F) + 1 levels.
constexpr std::size_t kSahDepth = 48;
constexpr std::size_t kMaxStack = 128;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

// The build works on compact single-precision copies, moved around in place so every pass reads
// memory in order; floats only steer the choice of splits. The node boxes used by the queries are
// computed afterwards from the double corners.
struct Item
{
    std::array<float, 3> lo;
    std::array<float, 3> hi;
    std::array<float, 3> centroid;
    std::uint32_t index;
};

struct Bounds
{
    std::array<float, 3> lo{kInfinity, kInfinity, kInfinity};
    std::array<float, 3> hi{-kInfinity, -kInfinity, -kInfinity};

    void grow(const std::array<float, 3>& l, const std::array<float, 3>& h)
    {
        for (std::size_t k = 0; k < 3; ++k)
        {
            lo[k] = std::min(lo[k], l[k]);
            hi[k] = std::max(hi[k], h[k]);
        }
    }
    void grow(const Bounds& other) { grow(other.lo, other.hi); }
    // Half the surface area (as double: float products of large boxes lose too much): the SAH
    // only compares areas.
    [[nodiscard]] double half_area() const
    {
        if (lo[0] > hi[0])
        {
            return 0.0;
        }
        const double x = double{hi[0]} - lo[0], y = double{hi[1]} - lo[1],
                     z = double{hi[2]} - lo[2];
        return x * y + y * z + z * x;
    }
};

struct Task
{
    std::uint32_t node;
    std::uint32_t begin;
    std::uint32_t end;
    std::size_t depth;
    Bounds centroids;  // of items[begin, end)
};

// Maps a centroid coordinate to one of kBins bins along the split axis; the split and the
// partition use this very expression, so they always agree.
struct Binning
{
    std::size_t axis = 0;
    float lo = 0.0f;
    float scale = 0.0f;
    [[nodiscard]] std::size_t bin(const Item& item) const
    {
        const float x = (item.centroid[axis] - lo) * scale;
        return x <= 0.0f ? 0 : std::min(kBins - 1, static_cast<std::size_t>(x));
    }
};

struct Split
{
    bool found = false;
    Binning binning;
    std::size_t last_left_bin = 0;
};

// Binned SAH along the widest centroid axis (one pass over the items): the plane between two bins
// that minimises area(left) n(left) + area(right) n(right). The other two axes would find a
// slightly better plane now and then for three times the work.
Split best_sah_split(const std::vector<Item>& items, const Task& task)
{
    Split best;
    std::size_t axis = 0;
    for (std::size_t k = 1; k < 3; ++k)
    {
        if (task.centroids.hi[k] - task.centroids.lo[k] >
            task.centroids.hi[axis] - task.centroids.lo[axis])
        {
            axis = k;
        }
    }
    const float extent = task.centroids.hi[axis] - task.centroids.lo[axis];
    if (!(extent > 0.0f))
    {
        return best;
    }
    const Binning binning{axis, task.centroids.lo[axis], static_cast<float>(kBins) / extent};
    std::array<Bounds, kBins> box{};
    std::array<std::uint32_t, kBins> n{};
    for (std::uint32_t i = task.begin; i < task.end; ++i)
    {
        const std::size_t b = binning.bin(items[i]);
        box[b].grow(items[i].lo, items[i].hi);
        ++n[b];
    }
    std::array<double, kBins> right_cost{};
    Bounds right;
    std::uint32_t right_n = 0;
    for (std::size_t k = kBins - 1; k > 0; --k)
    {
        right.grow(box[k]);
        right_n += n[k];
        right_cost[k] = right.half_area() * static_cast<double>(right_n);
    }
    Bounds left;
    std::uint32_t left_n = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < kBins; ++k)
    {
        left.grow(box[k]);
        left_n += n[k];
        if (left_n == 0 || left_n == task.end - task.begin)
        {
            continue;
        }
        const double cost = left.half_area() * static_cast<double>(left_n) + right_cost[k + 1];
        if (cost < best_cost)
        {
            best_cost = cost;
            best = {true, binning, k};
        }
    }
    return best;
}

// Moves the items of bins <= last_left_bin to the front (deterministic, in place) and measures
// the centroid bounds of both sides on the way. \return the first item of the right side.
std::uint32_t partition(std::vector<Item>& items, const Task& task, const Split& split,
                        Bounds& left, Bounds& right)
{
    auto goes_left = [&](const Item& item)
    { return split.binning.bin(item) <= split.last_left_bin; };
    std::uint32_t i = task.begin;
    std::uint32_t j = task.end;
    while (true)
    {
        while (i < j && goes_left(items[i]))
        {
            left.grow(items[i].centroid, items[i].centroid);
            ++i;
        }
        while (i < j && !goes_left(items[j - 1]))
        {
            right.grow(items[j - 1].centroid, items[j - 1].centroid);
            --j;
        }
        if (i >= j)
        {
            return i;
        }
        std::swap(items[i], items[j - 1]);
    }
}

Bounds centroid_bounds(const std::vector<Item>& items, std::uint32_t begin, std::uint32_t end)
{
    Bounds bounds;
    for (std::uint32_t i = begin; i < end; ++i)
    {
        bounds.grow(items[i].centroid, items[i].centroid);
    }
    return bounds;
}

}  // namespace

TriangleBvh::TriangleBvh(const std::vector<std::array<Vec3d, 3>>& triangles)
{
    const std::size_t n = triangles.size();
    assert(n < kNoTriangle);
    if (n == 0)
    {
        return;
    }
    std::vector<Item> items(n);
    Bounds all_centroids;
    double magnitude = 0.0;
    for (std::size_t t = 0; t < n; ++t)
    {
        Item& item = items[t];
        item.index = static_cast<std::uint32_t>(t);
        for (std::size_t k = 0; k < 3; ++k)
        {
            const double a = triangles[t][0][k], b = triangles[t][1][k], c = triangles[t][2][k];
            item.lo[k] = static_cast<float>(std::min({a, b, c}));
            item.hi[k] = static_cast<float>(std::max({a, b, c}));
            item.centroid[k] = static_cast<float>((a + b + c) / 3.0);
            magnitude = std::max({magnitude, std::abs(a), std::abs(b), std::abs(c)});
        }
        all_centroids.grow(item.centroid, item.centroid);
    }

    nodes_.reserve(2 * n);  // a binary tree with n non-empty leaves has at most 2n - 1 nodes
    nodes_.emplace_back();
    std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(n), 1, all_centroids}};
    while (!tasks.empty())
    {
        const Task task = tasks.back();
        tasks.pop_back();
        depth_ = std::max(depth_, task.depth);
        const std::uint32_t count = task.end - task.begin;
        if (count <= kMaxLeafTriangles)
        {
            nodes_[task.node].first = task.begin;
            nodes_[task.node].count = count;
            continue;
        }

        std::uint32_t middle = task.begin;
        Bounds left_centroids;
        Bounds right_centroids;
        if (task.depth < kSahDepth)
        {
            const Split split = best_sah_split(items, task);
            if (split.found)
            {
                middle = partition(items, task, split, left_centroids, right_centroids);
            }
        }
        if (middle == task.begin || middle == task.end)
        {
            // No useful SAH plane (all centroids in one bin, or too deep): halve at the median
            // of the widest centroid axis, ties by index so the tree never depends on the
            // partition's internal order.
            std::size_t axis = 0;
            for (std::size_t k = 1; k < 3; ++k)
            {
                if (task.centroids.hi[k] - task.centroids.lo[k] >
                    task.centroids.hi[axis] - task.centroids.lo[axis])
                {
                    axis = k;
                }
            }
            middle = task.begin + count / 2;
            std::nth_element(items.begin() + task.begin, items.begin() + middle,
                             items.begin() + task.end,
                             [axis](const Item& a, const Item& b)
                             {
                                 return a.centroid[axis] < b.centroid[axis] ||
                                        (a.centroid[axis] == b.centroid[axis] && a.index < b.index);
                             });
            left_centroids = centroid_bounds(items, task.begin, middle);
            right_centroids = centroid_bounds(items, middle, task.end);
        }
        const auto left = static_cast<std::uint32_t>(nodes_.size());
        nodes_[task.node].first = left;
        nodes_[task.node].count = 0;
        nodes_.emplace_back();
        nodes_.emplace_back();
        tasks.push_back({left + 1, middle, task.end, task.depth + 1, right_centroids});
        tasks.push_back({left, task.begin, middle, task.depth + 1, left_centroids});
    }
    assert(depth_ < kMaxStack);

    corners_.resize(n);
    original_.resize(n);
    slot_of_.resize(n);
    for (std::size_t slot = 0; slot < n; ++slot)
    {
        original_[slot] = items[slot].index;
        corners_[slot] = triangles[items[slot].index];
        slot_of_[items[slot].index] = static_cast<std::uint32_t>(slot);
    }

    // Exact boxes, bottom-up (children always come after their parent). Rounding of a
    // point-triangle distance is a few ulps of the coordinates' magnitude; boxes grown by far
    // more than that keep box distances below every computed triangle distance.
    const double margin = 1e-9 * (magnitude + 1.0);
    for (std::size_t i = nodes_.size(); i-- > 0;)
    {
        Node& node = nodes_[i];
        node.lo = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity()};
        node.hi = {-node.lo[0], -node.lo[1], -node.lo[2]};
        if (node.count > 0)
        {
            for (std::uint32_t slot = node.first; slot < node.first + node.count; ++slot)
            {
                for (const Vec3d& corner : corners_[slot])
                {
                    for (std::size_t k = 0; k < 3; ++k)
                    {
                        node.lo[k] = std::min(node.lo[k], corner[k] - margin);
                        node.hi[k] = std::max(node.hi[k], corner[k] + margin);
                    }
                }
            }
            continue;
        }
        for (const Node& child : {nodes_[node.first], nodes_[node.first + 1]})
        {
            for (std::size_t k = 0; k < 3; ++k)
            {
                node.lo[k] = std::min(node.lo[k], child.lo[k]);
                node.hi[k] = std::max(node.hi[k], child.hi[k]);
            }
        }
    }
}

double TriangleBvh::box_distance_squared(const Node& node, const Vec3d& p)
{
    double sum = 0.0;
    for (std::size_t k = 0; k < 3; ++k)
    {
        const double below = node.lo[k] - p[k];
        const double above = p[k] - node.hi[k];
        const double d = std::max({below, above, 0.0});
        sum += d * d;
    }
    return sum;
}

void TriangleBvh::test_triangle(std::uint32_t slot, const Vec3d& p, Hit& best) const
{
    const auto& t = corners_[slot];
    const ClosestPoint c = closest_point_on_triangle(p, t[0], t[1], t[2]);
    const double d2 = (p - c.point).sqrnorm();
    const std::uint32_t index = original_[slot];
    if (d2 < best.distance_squared || (d2 == best.distance_squared && index < best.triangle))
    {
        best.distance_squared = d2;
        best.triangle = index;
        best.point = c.point;
    }
}

TriangleBvh::Hit TriangleBvh::closest(const Vec3d& p, std::uint32_t hint) const
{
    Hit best;
    if (nodes_.empty())
    {
        return best;
    }
    if (hint < slot_of_.size())
    {
        test_triangle(slot_of_[hint], p, best);
    }
    // Nodes are visited while their box is not farther than the best hit, nearer child first;
    // "not farther" (<=) rather than "nearer" keeps the lowest index among equal distances.
    struct Pending
    {
        std::uint32_t node;
        double distance_squared;
    };
    std::array<Pending, kMaxStack> stack;
    std::size_t top = 0;
    stack[top++] = {0, box_distance_squared(nodes_[0], p)};
    while (top > 0)
    {
        const Pending pending = stack[--top];
        if (pending.distance_squared > best.distance_squared)
        {
            continue;
        }
        std::uint32_t index = pending.node;
        while (true)
        {
            const Node& node = nodes_[index];
            if (node.count > 0)
            {
                for (std::uint32_t slot = node.first; slot < node.first + node.count; ++slot)
                {
                    test_triangle(slot, p, best);
                }
                break;
            }
            std::uint32_t near = node.first;
            std::uint32_t far = node.first + 1;
            double near_d2 = box_distance_squared(nodes_[near], p);
            double far_d2 = box_distance_squared(nodes_[far], p);
            if (far_d2 < near_d2)
            {
                std::swap(near, far);
                std::swap(near_d2, far_d2);
            }
            if (near_d2 > best.distance_squared)
            {
                break;
            }
            if (far_d2 <= best.distance_squared)
            {
                stack[top++] = {far, far_d2};
            }
            index = near;
        }
    }
    return best;
}

std::vector<std::uint32_t> TriangleBvh::within(const Vec3d& p, double radius) const
{
    std::vector<std::uint32_t> found;
    if (nodes_.empty() || !(radius >= 0.0))
    {
        return found;
    }
    const double radius_squared = radius * radius;
    std::array<std::uint32_t, kMaxStack> stack;
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
        const Node& node = nodes_[stack[--top]];
        if (box_distance_squared(node, p) > radius_squared)
        {
            continue;
        }
        if (node.count == 0)
        {
            stack[top++] = node.first;
            stack[top++] = node.first + 1;
            continue;
        }
        for (std::uint32_t slot = node.first; slot < node.first + node.count; ++slot)
        {
            const auto& t = corners_[slot];
            if ((p - closest_point_on_triangle(p, t[0], t[1], t[2]).point).sqrnorm() <=
                radius_squared)
            {
                found.push_back(original_[slot]);
            }
        }
    }
    std::sort(found.begin(), found.end());
    return found;
}

}  // namespace citylod::detail
