// Feature-preserving edge collapse.
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings.
//     ISPRS J. Photogramm. Remote Sens. 173 (2021), section 3.3: the hierarchical quadric, eq.
//     (10)-(11), and the placement, eq. (12).
//   M. Garland, P. Heckbert. Surface simplification using quadric error metrics. SIGGRAPH 1997:
//     the face-plane quadric, eq. (7)-(9) of Li & Nan, and the border quadrics (section 6.2).
//
// The loop is our own on OpenMesh's mesh and kernel: OpenMesh's decimater places the kept vertex at
// an endpoint (or needs a custom module per placement), and cannot express the placement on contour
// lines and corner points that the region structure gives. The link condition and the topological
// collapse are written on OpenMesh's kernel accessors too (detail/collapse_engine_topology.h says
// why).
//
// An edge's candidate (placement and cost) is computed when it reaches the top of the heap; the
// checks that depend on the current neighbourhood (topology, flips, quality) run then too. A
// refused edge leaves the heap but is queued again as soon as a collapse changes its neighbourhood,
// so no collapse is lost, and the loop still terminates.

#include "citylod/core/collapse.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>

#include "detail/collapse_chunks.h"
#include "detail/collapse_engine.h"
#include "detail/stage_invariants.h"

namespace citylod
{

const char* to_string(QuadricMetric metric)
{
    return metric == QuadricMetric::hierarchical ? "hierarchical" : "gh";
}

bool metric_from_string(std::string_view name, QuadricMetric& metric)
{
    if (name == "hierarchical" || name == "paper")
    {
        metric = QuadricMetric::hierarchical;
        return true;
    }
    if (name == "gh" || name == "garland-heckbert" || name == "garland_heckbert")
    {
        metric = QuadricMetric::garland_heckbert;
        return true;
    }
    return false;
}

Status validate(const CollapseParams& params)
{
    const auto bad = [](const std::string& what) { return Status::error(Errc::bad_params, what); };
    if (params.target_ratio < 0.0 || params.target_ratio > 1.0 || std::isnan(params.target_ratio))
    {
        return bad("collapse.target_ratio must be in (0, 1], got " +
                   std::to_string(params.target_ratio));
    }
    if (!(params.max_error_m >= 0.0))
    {
        return bad("collapse.max_error_m must be >= 0");
    }
    if (!(params.max_normal_change_deg > 0.0 && params.max_normal_change_deg <= 180.0))
    {
        return bad("collapse.max_normal_change_deg must be in (0, 180]");
    }
    if (!(params.max_region_lean_deg > 0.0 && params.max_region_lean_deg <= 180.0))
    {
        return bad("collapse.max_region_lean_deg must be in (0, 180]");
    }
    if (!(params.min_triangle_quality >= 0.0 && params.min_triangle_quality < 1.0))
    {
        return bad("collapse.min_triangle_quality must be in [0, 1)");
    }
    if (!(params.region_tolerance_ratio >= 0.0))
    {
        return bad("collapse.region_tolerance_ratio must be >= 0");
    }
    if (!(params.chunk_max_error_ratio >= 0.0) || !std::isfinite(params.chunk_max_error_ratio))
    {
        return bad("collapse.chunk_max_error_ratio must be a finite value >= 0");
    }
    if (!(params.boundary_weight >= 0.0) || !std::isfinite(params.boundary_weight))
    {
        return bad("collapse.boundary_weight must be a finite value >= 0");
    }
    return Status::success();
}

Result<CollapseReport> collapse(Mesh& mesh, const Structure& structure,
                                const CollapseParams& params,
                                std::span<const std::uint8_t> locked_vertices,
                                std::span<const std::size_t> snapshot_vertices,
                                const Progress* progress)
{
    if (Status status = validate(params); !status)
    {
        return status;
    }
    if (mesh.n_faces() == 0)
    {
        return Status::error(Errc::empty_mesh, "collapse: the mesh has no face");
    }
    if (structure.face_region.size() != mesh.n_faces())
    {
        return Status::error(Errc::bad_params, "collapse: the structure has " +
                                                   std::to_string(structure.face_region.size()) +
                                                   " face labels for a mesh of " +
                                                   std::to_string(mesh.n_faces()) +
                                                   " faces (segment this very mesh first)");
    }
    if (!locked_vertices.empty() && locked_vertices.size() != mesh.n_vertices())
    {
        return Status::error(Errc::bad_params,
                             "collapse: " + std::to_string(locked_vertices.size()) +
                                 " vertex locks for " + std::to_string(mesh.n_vertices()) +
                                 " vertices");
    }
    const auto start = std::chrono::steady_clock::now();
#ifndef NDEBUG
    const bool finite_input = detail::points_finite(mesh);
#endif
    bool cancelled = false;
    std::optional<CollapseReport> chunked;
    if (detail::collapses_in_chunks(mesh, params))
    {
        chunked = detail::collapse_in_chunks(mesh, structure, params, locked_vertices,
                                             snapshot_vertices, progress, cancelled);
    }
    CollapseReport report;
    if (chunked)
    {
        report = std::move(*chunked);
    }
    else
    {
        detail::CollapseEngine engine(mesh, structure, params, locked_vertices, progress);
        report = engine.run(snapshot_vertices);
        cancelled = engine.cancelled();
    }
    // Debug builds: collapses and snapping keep a finite mesh finite and every face a linked
    // triangle, and the report describes the mesh left.
    assert(!finite_input || detail::points_finite(mesh));
    assert(cancelled || detail::faces_are_linked_triangles(mesh));
    assert(cancelled ||
           (report.vertices_out == mesh.n_vertices() && report.faces_out == mesh.n_faces()));
    if (cancelled)
    {
        return Status::error(Errc::cancelled, "collapse: cancelled");
    }
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
}

}  // namespace citylod
