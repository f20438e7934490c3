#pragma once
// A bounding-volume hierarchy over triangles for exact closest-point queries (docs/metrics.md,
// docs/decisions/0003-own-bvh.md).
//
// Built top-down with a binned surface-area heuristic along the widest centroid axis (I. Wald, On
// fast construction of SAH-based bounding volume hierarchies, 2007), falling back to a median
// split, in O(F log F). Nodes are boxes of doubles, slightly inflated so that box distances stay
// lower bounds of the rounded triangle distances: a query returns exactly the smallest computed
// distance over all triangles, the same as a brute-force loop, whatever its start hint. The tree
// is immutable after construction, so any number of threads may query it at once.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

class TriangleBvh
{
public:
    static constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

    struct Hit
    {
        double distance_squared = std::numeric_limits<double>::infinity();
        //! Index into the triangles given to the constructor; kNoTriangle for an empty tree.
        std::uint32_t triangle = kNoTriangle;
        Vec3d point{0.0, 0.0, 0.0};
    };

    TriangleBvh() = default;
    //! \pre every corner is finite; fewer than 2^32 - 1 triangles.
    explicit TriangleBvh(const std::vector<std::array<Vec3d, 3>>& triangles);

    //! The closest point of all triangles to \p p; ties go to the lowest triangle index. \p hint,
    //! a triangle index (e.g. the previous query's answer), only speeds the search up.
    [[nodiscard]] Hit closest(const Vec3d& p, std::uint32_t hint = kNoTriangle) const;

    //! Indices of every triangle at most \p radius from \p p, in increasing order.
    [[nodiscard]] std::vector<std::uint32_t> within(const Vec3d& p, double radius) const;

    [[nodiscard]] std::size_t triangle_count() const { return corners_.size(); }
    [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
    //! Longest root-to-leaf path (the root alone has depth 1).
    [[nodiscard]] std::size_t depth() const { return depth_; }

private:
    struct Node
    {
        std::array<double, 3> lo{};
        std::array<double, 3> hi{};
        //! Leaf: first triangle slot, count > 0. Inner node: index of the first of its two
        //! adjacent children, count == 0.
        std::uint32_t first = 0;
        std::uint32_t count = 0;
    };

    [[nodiscard]] static double box_distance_squared(const Node& node, const Vec3d& p);
    void test_triangle(std::uint32_t slot, const Vec3d& p, Hit& best) const;

    std::vector<Node> nodes_;
    std::vector<std::array<Vec3d, 3>> corners_;  //!< in leaf order
    std::vector<std::uint32_t> original_;        //!< leaf slot -> constructor index
    std::vector<std::uint32_t> slot_of_;         //!< constructor index -> leaf slot
    std::size_t depth_ = 0;
};

}  // namespace citylod::detail
