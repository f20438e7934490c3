#pragma once
//! \file collapse.h
//! Stage 3: feature-preserving edge collapse (Li & Nan 2021, section 3.3): greedy collapses ordered
//! by the hierarchical quadric of eq. (10)-(11), placement by eq. (12), with validity checks so the
//! result stays a clean manifold mesh that keeps its planes, contours and borders.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/progress.h"
#include "citylod/core/segment.h"
#include "citylod/core/status.h"

namespace citylod
{

enum class QuadricMetric
{
    hierarchical,  //!< eq. (10): region-plane quadric inside a planar region, GH elsewhere (paper)
    garland_heckbert,  //!< eq. (8): face-plane quadrics everywhere, no structure (the paper's
                       //!< baseline)
};

[[nodiscard]] const char* to_string(QuadricMetric metric);
[[nodiscard]] bool metric_from_string(std::string_view name, QuadricMetric& metric);

struct CollapseParams
{
    //! Targets: the collapse stops at whichever is reached first; 0 = not set. With none set the
    //! target is the paper's default (3.3): 2 x the number of planar regions, at least
    //! min_auto_vertices.
    std::size_t target_vertices = 0;
    std::size_t target_faces = 0;
    double target_ratio = 0.0;  //!< fraction of the input vertices to keep, in (0, 1]
    double max_error_m =
        0.0;  //!< refuse collapses whose RMS quadric distance exceeds this; 0 = off
    QuadricMetric metric = QuadricMetric::hierarchical;
    //! Floor of the automatic target. Chosen by us: a closed box needs 8 vertices.
    std::size_t min_auto_vertices = 8;
    //! Refuse collapses that turn a surviving face's normal by more than this (flips and folds).
    //! Chosen by us; the paper does not discuss validity checks.
    double max_normal_change_deg = 60.0;
    //! Refuse collapses that create a triangle of quality 4 sqrt(3) A / (sum of squared edges)
    //! below this (1 = equilateral), unless the neighbourhood was already worse. Chosen by us.
    double min_triangle_quality = 0.02;
    //! A placement must lie within this many mean edge lengths of every region plane the two
    //! vertices touch (beyond their own current distance): a collapse never merges two planar
    //! regions into a position off both planes. Chosen by us.
    double region_tolerance_ratio = 0.1;
    //! Weight of the border quadrics (planes through border edges, orthogonal to their face)
    //! relative to face quadrics, so holes and tile borders keep their shape (Garland & Heckbert
    //! 1997, 6.2).
    double boundary_weight = 100.0;
    //! Border vertices never move and are never removed (tile cuts, party walls).
    bool lock_boundary = false;
    //! After the collapse, put vertices exactly on their region plane, contour line or corner point
    //! (hierarchical metric only). Chosen by us: it makes roofs and facades exactly planar.
    bool snap_to_planes = true;
    //! After the collapse, and in each LOD, remove the faces turned over: grouped faces leaning
    //! more than max_region_lean_deg off their region's plane (the plane their region quadric,
    //! eq. 10, assumes they lie on), ungrouped faces turned by more than 90 degrees since the
    //! collapse started. Each goes by collapsing one of its edges into an endpoint, when no other
    //! face turns over or degenerates and the quadric error stays within the collapse's largest.
    //! Chosen by us: no output face is turned over (docs/reliability.md, geometry robustness).
    bool remove_turned_faces = true;
    //! See remove_turned_faces, in (0, 180]. Chosen by us: region planes are within about 15
    //! degrees of the surface they fit, so 75 keeps the faces left within 90 degrees of it.
    double max_region_lean_deg = 75.0;
    //! Large meshes (at least 4 x this many faces) are first cut into spatially compact chunks of
    //! about this many faces, which collapse in parallel their edges of quadric error below
    //! chunk_max_error_ratio mean edges while the faces around their seams stay as they are; the
    //! joined mesh then goes through the one greedy collapse. The chunks depend on the mesh only,
    //! so the result is the same on any number of threads. 0 = never. Chosen by us
    //! (docs/collapse.md, Chunks): small chunks stay in cache, and a sequential collapse leaves
    //! every core but one idle.
    std::size_t chunk_faces = 65536;
    //! See chunk_faces: the largest quadric error of a collapse inside a chunk, in mean input
    //! edges. Chosen by us: below it, collapses are the filtered noise of planar regions, which
    //! the greedy order makes first anyway.
    double chunk_max_error_ratio = 0.05;
};

//! Why collapses were refused; each refused collapse is counted once, by its first failed check,
//! checks running cheapest first in this order.
struct CollapseRejections
{
    std::size_t locked = 0;    //!< both vertices locked
    std::size_t topology = 0;  //!< link condition / boundary topology (OpenMesh is_collapse_ok)
    std::size_t region = 0;    //!< no placement stays on all region planes involved
    std::size_t error = 0;     //!< above max_error_m
    std::size_t flip = 0;      //!< a face would flip or turn more than max_normal_change_deg
    std::size_t quality = 0;   //!< a near-degenerate triangle would appear
};

//! A snapshot of the mesh when the collapse passed a vertex target (an LOD).
struct LodSnapshot
{
    std::size_t target_vertices = 0;
    bool reached = false;                   //!< false: the collapse stopped above the target
    Mesh mesh;                              //!< garbage collected
    std::vector<std::int32_t> face_region;  //!< per face of mesh: source region, -1 = ungrouped
    double max_error_m = 0.0;               //!< largest quadric error of a collapse so far
};

struct CollapseReport
{
    std::size_t vertices_in = 0;
    std::size_t faces_in = 0;
    std::size_t vertices_out = 0;
    std::size_t faces_out = 0;
    std::size_t target_vertices = 0;  //!< the vertex target in force (after the automatic default)
    std::size_t collapses = 0;
    std::size_t locked_vertices = 0;
    std::size_t snapped_vertices = 0;
    //! Near-degenerate input faces removed before the collapse (short edge collapsed or long edge
    //! flipped).
    std::size_t degenerate_faces_repaired = 0;
    //! Collapses made without the region constraints, after they alone blocked an explicit target.
    std::size_t relaxed_collapses = 0;
    //! Edges flipped inside a planar region to unblock a collapse refused because a face would
    //! degenerate or turn over (docs/collapse.md, Validity checks).
    std::size_t blocking_flips = 0;
    //! Long edges of caps flipped after the loop ran dry before the target, and the collapses
    //! that followed (docs/collapse.md, "When the loop gets stuck").
    std::size_t cap_flips = 0;
    std::size_t unstuck_collapses = 0;
    //! Chunks the mesh was cut into first (CollapseParams::chunk_faces; 0: collapsed whole), and
    //! the collapses made inside them (counted in collapses too).
    std::size_t chunks = 0;
    std::size_t chunk_collapses = 0;
    //! Edges collapsed or flipped after the main loop to remove faces turned over against their
    //! region's plane (or, ungrouped, against their normal before the collapse);
    //! docs/reliability.md.
    std::size_t turned_faces_removed = 0;
    double max_error_m =
        0.0;  //!< largest quadric error (RMS plane distance) of an applied collapse
    CollapseRejections rejected;
    std::size_t evaluations = 0;  //!< candidate placements computed (cost counters, always on)
    std::size_t heap_pops = 0;
    std::vector<std::int32_t> face_region;  //!< per output face: source region, -1 = ungrouped
    std::vector<LodSnapshot> lods;          //!< one per snapshot target, coarsest last
    double seconds = 0.0;
};

[[nodiscard]] Status validate(const CollapseParams& params);

//! Simplifies \p mesh in place (garbage collected at the end, so face and vertex indices change).
//! \p structure must come from segment() on this very mesh. \p locked_vertices, when not empty, has
//! one entry per vertex (non-zero = never moved or removed). \p snapshot_vertices lists vertex
//! targets at which a copy of the mesh is kept (any order; snapshots come back from finest to
//! coarsest). Deterministic: ties are broken by edge index.
[[nodiscard]] Result<CollapseReport> collapse(Mesh& mesh, const Structure& structure,
                                              const CollapseParams& params = {},
                                              std::span<const std::uint8_t> locked_vertices = {},
                                              std::span<const std::size_t> snapshot_vertices = {},
                                              const Progress* progress = nullptr);

}  // namespace citylod
