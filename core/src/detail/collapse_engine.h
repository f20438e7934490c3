#pragma once
// The edge-collapse engine behind citylod::collapse(): quadrics, candidates, checks and the heap.
//
// The hot loop reads the mesh through OpenMesh's inline halfedge accessors and flat arrays of its
// own (points, per-vertex quadric, lock flag and region summary, per-face region), never through
// OpenMesh circulators or property look-ups, and allocates nothing per collapse.
//
// Edges are evaluated lazily but in exact greedy order: an edge whose neighbourhood changed is
// queued at a lower bound of its cost (the tie-break term alone) and evaluated when it reaches the
// top; if its cost then exceeds the new top it goes back at that cost. An edge merged away before
// its turn is never evaluated. The pops come in the order eager re-evaluation would give.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "citylod/core/collapse.h"

#include "detail/collapse_engine_math.h"
#include "detail/collapse_engine_topology.h"
#include "detail/indexed_heap.h"
#include "detail/quadric.h"

namespace citylod::detail
{

// What one phase of a collapse in chunks (collapse_chunks.cpp) hands to the engine of the next, so
// that the phases together behave as one collapse. Empty fields: a collapse on its own.
struct EngineStart
{
    // Per vertex: the quadric accumulated so far; empty: built from the faces (eq. 10).
    std::vector<Quadric> quadrics;
    // Per face: its unit normal when the whole collapse started; empty: the faces' normals now.
    std::vector<Vec3d> reference_normals;
    double mean_edge_m = 0.0;  // 0: measured on the mesh
    double max_error_m = 0.0;  // largest quadric error of the collapses made before
    // A chunk: the rounds only (the degenerate faces were repaired before, the passes for a stuck
    // loop, the relaxed rounds and the clean-up come after the chunks are joined), and the mesh
    // is left with its deleted elements. No edge is flipped in a face of a frozen vertex: the
    // faces around the chunk's seam must stay those of its neighbours.
    bool chunk = false;
    std::vector<std::uint8_t> frozen;
};

class CollapseEngine
{
public:
    CollapseEngine(Mesh& mesh, const Structure& structure, const CollapseParams& params,
                   std::span<const std::uint8_t> locked_vertices,
                   const Progress* progress = nullptr, EngineStart start = {});

    CollapseReport run(std::span<const std::size_t> snapshot_vertices);
    // What a collapse in chunks does once on the whole mesh before cutting it: repairs the
    // degenerate faces and returns the quadrics, reference normals and mean edge length; the
    // mesh keeps its deleted elements, face_regions() their regions.
    EngineStart prepare();
    [[nodiscard]] bool cancelled() const { return cancelled_; }
    [[nodiscard]] std::vector<Quadric> take_quadrics() { return std::move(quadrics_); }
    [[nodiscard]] const std::vector<int>& face_regions() const { return face_region_; }
    [[nodiscard]] const CollapseReport& report() const { return report_; }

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

    // Region summary of a vertex: the one region all its grouped faces belong to, or one of these.
    static constexpr int kNoRegion = -1;        // no grouped face
    static constexpr int kSeveralRegions = -2;  // walk the faces to list them

    // The planar regions around one or two vertices, in first-seen order. Vertices touch few
    // regions; beyond the capacity (pathological fans) further regions are ignored.
    struct RegionSet
    {
        static constexpr int kCapacity = 32;
        int ids[kCapacity];
        int size = 0;

        void add(int region)
        {
            if (size < kCapacity)
            {
                ids[size++] = region;
            }
        }
        [[nodiscard]] bool contains(int region) const
        {
            for (int k = 0; k < size; ++k)
            {
                if (ids[k] == region)
                {
                    return true;
                }
            }
            return false;
        }
        void add_unique(int region)
        {
            if (!contains(region))
            {
                add(region);
            }
        }
    };

    [[nodiscard]] bool is_frozen(VertexHandle v) const
    {
        return !start_.frozen.empty() && start_.frozen[static_cast<std::size_t>(v.idx())] != 0;
    }
    [[nodiscard]] bool is_locked(VertexHandle v) const
    {
        return locked_[static_cast<std::size_t>(v.idx())] != 0;
    }
    [[nodiscard]] const Vec3d& point(VertexHandle v) const
    {
        return points_[static_cast<std::size_t>(v.idx())];
    }
    [[nodiscard]] const Quadric& quadric(VertexHandle v) const
    {
        return quadrics_[static_cast<std::size_t>(v.idx())];
    }
    [[nodiscard]] int face_region(FaceHandle f) const
    {
        return face_region_[static_cast<std::size_t>(f.idx())];
    }

    // The vertex quadrics (handed over in start_, or accumulate_quadrics()), their weights and the
    // vertices' region summaries.
    void build_quadrics();
    // Eq. (10) from the faces, with the border quadrics.
    void accumulate_quadrics();
    // Repair, reference normals and quadrics: what run() and prepare() do first.
    void set_up();
    // Each face's unit normal when the collapse starts (zero for a degenerate face), indexed by
    // face: faces keep their handle through collapses, edge flips and snapshots.
    void store_reference_normals();
    // Whether a face turned with normal (direction) \p n by more than 90 degrees against its
    // normal when the collapse started: the final snap and repair move vertices without the
    // per-collapse normal limit.
    [[nodiscard]] bool turned_over(FaceHandle f, const V3& n) const
    {
        const Vec3d& r = reference_normal_[static_cast<std::size_t>(f.idx())];
        return n.x * r[0] + n.y * r[1] + n.z * r[2] <= 0.0 && r.sqrnorm() > 0.0;
    }
    // Whether a face of region \p region with normal (direction) \p n, of squared length \p n2,
    // leans more than max_region_lean_deg off its region's plane. The region quadric of eq. (10)
    // assumes the region's faces lie on its plane; a face that leans that far is a fold (the
    // filter's, carried along, or one the per-collapse limit let through by steps), turned over
    // against the surface it stands for.
    [[nodiscard]] bool leans_off(int region, const V3& n, double n2) const
    {
        const double d = dot(n, region_normal_[static_cast<std::size_t>(region)]);
        const double c = cos_max_region_lean_;
        return c >= 0.0 ? (d <= 0.0 || d * d < c * c * n2) : (d < 0.0 && d * d > c * c * n2);
    }
    // Whether face \p f of \p mesh with normal (direction) \p n counts as turned over for the final
    // repair: leaning off its region's plane (grouped faces), otherwise turned by more than 90
    // degrees against its normal when the collapse started.
    [[nodiscard]] bool face_turned(int region, FaceHandle f, const V3& n) const;
    [[nodiscard]] int region_summary(VertexHandle v) const;
    // The region of a face a collapse removes, and of the two faces beside it at its third vertex.
    struct FaceLoss
    {
        int lost = kNoRegion;
        int beside[2] = {kNoRegion, kNoRegion};
    };
    [[nodiscard]] FaceLoss face_loss(HalfedgeHandle h) const;
    void update_region_summary(VertexHandle v, const FaceLoss& loss);
    void vertex_regions(VertexHandle v, RegionSet& regions) const;
    [[nodiscard]] Candidate evaluate(EdgeHandle e);
    // A lower bound of the edge's heap key (its tie-break term alone), cheap enough for every
    // edge: an edge queued with it pops no later than with its true key.
    [[nodiscard]] double key_bound(EdgeHandle e) const;
    void defer(EdgeHandle e);
    // Gives the refused edges of \p v another turn after a collapse moved one of its neighbours;
    // \p lost_face: the collapse removed one of its faces.
    void requeue_refused_of(VertexHandle v, bool lost_face);
    // Queues an edge at its key bound, to be evaluated when it is next popped: the edges around a
    // collapse, and refused edges given another round.
    void mark_stale(EdgeHandle e);
    // Evaluates a stale edge just popped and stores its placement. Returns true when it is still
    // the cheapest, false when it went back into the heap at its cost or was deferred (no valid
    // placement: the refusal is counted).
    [[nodiscard]] bool refresh(EdgeHandle e);
    // What made a collapse fail its face checks: the far edge of a face it would make degenerate,
    // or the halfedge (moved -> a) of a face (moved, a, b) it would turn over.
    struct Blockers
    {
        HalfedgeHandle far_edge;
        HalfedgeHandle turned;
    };
    // The halfedge a collapse of e takes (its to-vertex survives).
    [[nodiscard]] HalfedgeHandle collapse_halfedge(EdgeHandle e) const;
    // Returns the halfedge to collapse (its to-vertex survives) or an invalid handle, counting the
    // refusal; \p blockers, when given, gets what refused it.
    [[nodiscard]] HalfedgeHandle check(EdgeHandle e, const Vec3d& p, Blockers* blockers = nullptr);
    // A collapse refused because a face would degenerate (a vertex of a thin fan whose far edge
    // its neighbours' collapses left nearly straight) is unblocked by flipping that far edge, when
    // both its faces are of one region and not locally Delaunay. Returns whether it flipped.
    [[nodiscard]] bool flip_blocking_edge(HalfedgeHandle h);
    // A collapse refused because a face would turn over is unblocked by flipping one of that
    // face's edges at the moved vertex, inside its region, when the collapse then passes; the flip
    // is undone otherwise. Returns whether it flipped (the collapse is then valid at p).
    [[nodiscard]] bool flip_for_collapse(EdgeHandle e, const Vec3d& p, HalfedgeHandle turned);
    // Whether flipping h's edge (its two faces make \p quad) keeps both faces inside their one
    // region: not turned, not leaning off the plane, not degenerate, no frozen corner.
    [[nodiscard]] bool flip_stays_in_region(HalfedgeHandle h, const EdgeQuad& quad) const;
    // Whether both faces after flipping h's edge are big (four squared mean edges) and the quad of
    // h's two faces lies on the plane of h's face's region (every corner within the region
    // tolerance). False for an ungrouped face.
    [[nodiscard]] bool quad_is_settled(HalfedgeHandle h, const EdgeQuad& quad) const;
    // When the rounds run dry before the target: flips the long edge of every cap (a face with a
    // corner over 150 degrees) whose flip keeps the orientation and improves both faces; caps
    // along contour lines and corner clusters block every collapse around them. Returns the
    // number of flips.
    std::size_t flip_caps();
    // Queues every live edge for evaluation, refused ones included.
    void mark_all_stale();
    // Flips h's edge, whose two faces make \p quad, and queues the edges around its corners again.
    void flip_and_requeue(HalfedgeHandle h, const EdgeQuad& quad);
    // Queues the edges around the four corners of a flipped \p quad again.
    void requeue_around(const EdgeQuad& quad);
    enum class Validity
    {
        ok,
        flip,
        sliver,
    };
    [[nodiscard]] Validity faces_after(HalfedgeHandle h, const Vec3d& p,
                                       Blockers* blockers = nullptr) const;
    void apply(HalfedgeHandle h, const Vec3d& p, double error_m);
    [[nodiscard]] bool reached(std::size_t target) const;
    [[nodiscard]] LodSnapshot snapshot(std::size_t target, bool was_reached);
    std::size_t snap_to_structure(Mesh& mesh, OpenMesh::FPropHandleT<int> regions) const;
    std::size_t repair_degenerate_faces();
    // Removes the faces face_turned() finds by collapsing one of their edges into an endpoint,
    // when no other face turns or degenerates with it and the quadric error stays within what the
    // collapse reached. Returns the number of collapses.
    std::size_t remove_turned_faces(Mesh& mesh, OpenMesh::FPropHandleT<int> regions) const;
    [[nodiscard]] bool keeps_orientation(HalfedgeHandle h, const Vec3d& p) const;
    [[nodiscard]] bool flip_keeps_orientation(HalfedgeHandle h) const;

    Mesh& mesh_;
    const Structure& structure_;
    const CollapseParams& params_;
    bool use_structure_;
    bool relax_regions_ = false;
    // While the loop is stuck: a face that already leans off its region's plane (a fold) is
    // judged by whether it still does after the collapse, not by how far it turns; otherwise
    // every collapse that would unfold it counts as a flip.
    bool folds_against_region_ = false;
    const Progress* progress_ = nullptr;
    EngineStart start_;
    bool cancelled_ = false;
    std::size_t last_reported_ = 0;
    // The mesh's own point array: no vertex is added while the engine runs, so it stays put.
    Vec3d* points_ = nullptr;
    std::vector<std::uint8_t> locked_;
    std::vector<Quadric> quadrics_;
    std::vector<double> weight_;  // quadrics_[v].weight, packed: key_bound reads it for many edges
    std::vector<int> vertex_region_;  // region summary per vertex, see kNoRegion
    // What the loop keeps per edge, in one 32-byte record: a popped or re-marked edge costs one
    // cache miss instead of one per array.
    struct alignas(32) EdgeState
    {
        Vec3d placement;
        std::uint8_t stale;    // 1: a collapse changed the edge since its evaluation
        std::uint8_t refused;  // 1 while the edge waits in deferred_
    };
    std::vector<EdgeState> edge_state_;
    std::vector<double> cost_;  // heap key of the edge's placement (infinity: no valid placement)
    // 1: the vertex may have a refused edge (set by defer, cleared when its edges are requeued)
    std::vector<std::uint8_t> refused_near_;
    std::vector<int> deferred_;
    IndexedHeap heap_;
    LinkCondition link_;
    TopologicalCollapse collapse_;
    OpenMesh::FPropHandleT<int> region_of_;  // travels with snapshots and garbage collection
    std::vector<int> face_region_;           // the same, flat, for the hot loop
    std::vector<Vec3d> reference_normal_;    // see store_reference_normals
    std::vector<V3> region_normal_;          // unit normal of each region's plane, flat
    double mean_edge_m_ = 0.0;
    double region_tolerance_m_ = 0.0;
    double cos_max_normal_change_ = 0.0;
    double cos_max_region_lean_ = -1.0;
    std::size_t vertices_ = 0;
    std::size_t faces_ = 0;
    std::size_t target_vertices_ = 0;
    std::size_t target_faces_ = 0;
    double max_error_m_ = 0.0;
    CollapseReport report_;
};

}  // namespace citylod::detail
