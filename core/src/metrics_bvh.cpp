// The triangle BVH of the metrics (see detail/triangle_bvh.h).
//
// References:
//   I. Wald. On fast construction of SAH-based bounding volume hierarchies. IEEE Symposium on
//   Interactive Ray Tracing, 2007 (binned SAH).
//   C. Ericson. Real-Time Collision Detection. Morgan Kaufmann, 2005, 5.1.5 (closest point on a
//   triangle) and 6.3 (top-down construction).

#include "detail/triangle_bvh.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "detail/closest_point.h"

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

struct Box
{
    std::array<double, 3> lo{std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::infinity()};
    std::array<double, 3> hi{-std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()};

    void grow(const std::array<double, 3>& l, const std::array<double, 3>& h)
    {
        for (std::size_t k = 0; k < 3; ++k)
        {
            lo[k] = std::min(lo[k], l[k]);
            hi[k] = std::max(hi[k], h[k]);
        }
    }
    void grow(const Box& other) { grow(other.lo, other.hi); }
    [[nodiscard]] bool empty() const { return lo[0] > hi[0]; }
    // Half the surface area: the SAH only compares areas.
    [[nodiscard]] double half_area() const
    {
        if (empty())
        {
            return 0.0;
        }
        const double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
        return x * y + y * z + z * x;
    }
};

struct Task
{
    std::uint32_t node;
    std::uint32_t begin;
    std::uint32_t end;
    std::size_t depth;
};

struct Split
{
    std::size_t axis = 3;  // 3 = none found
    double position = 0.0;
    double cost = std::numeric_limits<double>::infinity();
};

// Binned SAH over the centroids of order[begin, end): the plane between two bins that minimises
// area(left) n(left) + area(right) n(right).
Split best_sah_split(const std::vector<std::uint32_t>& order, std::uint32_t begin,
                     std::uint32_t end, const std::vector<Box>& boxes,
                     const std::vector<std::array<double, 3>>& centroids, const Box& centroid_box)
{
    Split best;
    for (std::size_t axis = 0; axis < 3; ++axis)
    {
        const double lo = centroid_box.lo[axis];
        const double extent = centroid_box.hi[axis] - lo;
        if (!(extent > 0.0))
        {
            continue;
        }
        const double scale = static_cast<double>(kBins) / extent;
        std::array<Box, kBins> bin_box{};
        std::array<std::size_t, kBins> bin_count{};
        for (std::uint32_t i = begin; i < end; ++i)
        {
            const std::uint32_t t = order[i];
            const auto b = std::min(kBins - 1,
                                    static_cast<std::size_t>((centroids[t][axis] - lo) * scale));
            bin_box[b].grow(boxes[t]);
            ++bin_count[b];
        }
        std::array<double, kBins> right_cost{};
        Box right;
        std::size_t right_n = 0;
        for (std::size_t b = kBins - 1; b > 0; --b)
        {
            right.grow(bin_box[b]);
            right_n += bin_count[b];
            right_cost[b] = right.half_area() * static_cast<double>(right_n);
        }
        Box left;
        std::size_t left_n = 0;
        for (std::size_t b = 0; b + 1 < kBins; ++b)
        {
            left.grow(bin_box[b]);
            left_n += bin_count[b];
            if (left_n == 0 || left_n == end - begin)
            {
                continue;
            }
            const double cost = left.half_area() * static_cast<double>(left_n) + right_cost[b + 1];
            if (cost < best.cost)
            {
                best.cost = cost;
                best.axis = axis;
                best.position = lo + static_cast<double>(b + 1) / scale;
            }
        }
    }
    return best;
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
    std::vector<Box> boxes(n);
    std::vector<std::array<double, 3>> centroids(n);
    double magnitude = 0.0;
    for (std::size_t t = 0; t < n; ++t)
    {
        for (const Vec3d& corner : triangles[t])
        {
            const std::array<double, 3> p{corner[0], corner[1], corner[2]};
            boxes[t].grow(p, p);
            magnitude = std::max({magnitude, std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
        }
        for (std::size_t k = 0; k < 3; ++k)
        {
            centroids[t][k] = (triangles[t][0][k] + triangles[t][1][k] + triangles[t][2][k]) / 3.0;
        }
    }
    // Rounding of a point-triangle distance is a few ulps of the coordinates' magnitude; boxes
    // grown by far more than that keep box distances below every computed triangle distance.
    const double margin = 1e-9 * (magnitude + 1.0);

    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0U);
    nodes_.reserve(2 * n);  // a binary tree with n non-empty leaves at most has 2n - 1 nodes
    nodes_.emplace_back();
    std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(n), 1}};
    while (!tasks.empty())
    {
        const Task task = tasks.back();
        tasks.pop_back();
        depth_ = std::max(depth_, task.depth);
        Box bounds;
        Box centroid_box;
        for (std::uint32_t i = task.begin; i < task.end; ++i)
        {
            bounds.grow(boxes[order[i]]);
            centroid_box.grow(centroids[order[i]], centroids[order[i]]);
        }
        Node& node = nodes_[task.node];
        for (std::size_t k = 0; k < 3; ++k)
        {
            node.lo[k] = bounds.lo[k] - margin;
            node.hi[k] = bounds.hi[k] + margin;
        }
        const std::uint32_t count = task.end - task.begin;
        if (count <= kMaxLeafTriangles)
        {
            node.first = task.begin;
            node.count = count;
            continue;
        }

        std::uint32_t middle = task.begin;
        if (task.depth < kSahDepth)
        {
            const Split split =
                best_sah_split(order, task.begin, task.end, boxes, centroids, centroid_box);
            if (split.axis < 3)
            {
                const auto it = std::partition(
                    order.begin() + task.begin, order.begin() + task.end, [&](std::uint32_t t)
                    { return centroids[t][split.axis] < split.position; });
                middle = static_cast<std::uint32_t>(it - order.begin());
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
                if (centroid_box.hi[k] - centroid_box.lo[k] >
                    centroid_box.hi[axis] - centroid_box.lo[axis])
                {
                    axis = k;
                }
            }
            middle = task.begin + count / 2;
            std::nth_element(order.begin() + task.begin, order.begin() + middle,
                             order.begin() + task.end,
                             [&](std::uint32_t a, std::uint32_t b)
                             {
                                 return centroids[a][axis] < centroids[b][axis] ||
                                        (centroids[a][axis] == centroids[b][axis] && a < b);
                             });
        }
        const auto left = static_cast<std::uint32_t>(nodes_.size());
        // node is a reference into nodes_: set it before the vector grows.
        node.first = left;
        node.count = 0;
        nodes_.emplace_back();
        nodes_.emplace_back();
        tasks.push_back({left + 1, middle, task.end, task.depth + 1});
        tasks.push_back({left, task.begin, middle, task.depth + 1});
    }
    assert(depth_ < kMaxStack);

    corners_.resize(n);
    original_ = std::move(order);
    slot_of_.resize(n);
    for (std::size_t slot = 0; slot < n; ++slot)
    {
        corners_[slot] = triangles[original_[slot]];
        slot_of_[original_[slot]] = static_cast<std::uint32_t>(slot);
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

}  // namespace citylod::detail
