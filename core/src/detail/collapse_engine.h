#pragma once
// The edge-collapse engine behind citylod::collapse(): quadrics, candidates, checks and the heap.

#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/collapse.h"

#include "detail/indexed_heap.h"
#include "detail/quadric.h"

namespace citylod::detail
{

class CollapseEngine
{
public:
    CollapseEngine(Mesh& mesh, const Structure& structure, const CollapseParams& params,
                   std::span<const std::uint8_t> locked_vertices,
                   const Progress* progress = nullptr);

    CollapseReport run(std::span<const std::size_t> snapshot_vertices);
    [[nodiscard]] bool cancelled() const { return cancelled_; }

private:
    // The collapse of halfedge h = (from -> to), both moved to p:
    //
    //          vl                    vl
    //         /  .                  /  .
    //        / fl .                /    .
    //   from ------ to    =>     ------- p
    //        . fr /                .    /
    //         .  /                  .  /
    //          vr                    vr
    //
    // fl and fr disappear; every other face around from or to survives with its corner moved to p.
    struct Candidate
    {
        Vec3d position;
        double cost = 0.0;
        bool valid = false;  // false: no placement satisfies the region constraints
    };

    void build_quadrics();
    [[nodiscard]] bool is_locked(VertexHandle v) const
    {
        return locked_[static_cast<std::size_t>(v.idx())] != 0;
    }
    void vertex_regions(VertexHandle v, std::vector<int>& regions) const;
    [[nodiscard]] Candidate evaluate(EdgeHandle e);
    void push(EdgeHandle e);
    void defer(EdgeHandle e);
    // Returns the halfedge to collapse (its to-vertex survives) or an invalid handle, counting the
    // refusal.
    [[nodiscard]] HalfedgeHandle check(EdgeHandle e, const Vec3d& p);
    enum class Validity
    {
        ok,
        flip,
        sliver,
    };
    [[nodiscard]] Validity faces_after(HalfedgeHandle h, const Vec3d& p) const;
    void apply(HalfedgeHandle h, const Vec3d& p, double error_m);
    [[nodiscard]] bool reached(std::size_t target) const;
    [[nodiscard]] LodSnapshot snapshot(std::size_t target, bool was_reached);
    std::size_t snap_to_structure(Mesh& mesh, OpenMesh::FPropHandleT<int> regions) const;
    std::size_t repair_degenerate_faces();
    [[nodiscard]] bool keeps_orientation(HalfedgeHandle h, const Vec3d& p) const;

    Mesh& mesh_;
    const Structure& structure_;
    const CollapseParams& params_;
    bool use_structure_;
    bool relax_regions_ = false;
    const Progress* progress_ = nullptr;
    bool cancelled_ = false;
    std::size_t last_reported_ = 0;
    std::vector<std::uint8_t> locked_;
    std::vector<Quadric> quadrics_;
    std::vector<std::uint8_t> refused_;  // 1 while the edge waits in deferred_
    std::vector<int> deferred_;
    std::vector<Vec3d> placement_;
    IndexedHeap heap_;
    OpenMesh::FPropHandleT<int> region_of_;  // travels with snapshots and garbage collection
    std::vector<int> face_region_;           // the same, flat, for the hot loop
    double mean_edge_m_ = 0.0;
    double region_tolerance_m_ = 0.0;
    double cos_max_normal_change_ = 0.0;
    std::size_t vertices_ = 0;
    std::size_t faces_ = 0;
    std::size_t target_vertices_ = 0;
    std::size_t target_faces_ = 0;
    double max_error_m_ = 0.0;
    CollapseReport report_;
    mutable std::vector<int> regions_scratch_;
    std::vector<int> regions_scratch_i_;
    std::vector<int> regions_scratch_j_;
};

}  // namespace citylod::detail
