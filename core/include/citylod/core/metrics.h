#pragma once
//! \file metrics.h
//! How far a simplified mesh is from its reference: the paper's fitting error (Li & Nan 2021,
//! section 4: distances from the original vertices to the closest point of the simplified
//! surface), the reverse direction on dense area-uniform samples, the symmetric Hausdorff
//! distance, and the fidelity of a result to a set of ground-truth planes.
//!
//! Distances are exact point-to-triangle distances found through a bounding-volume hierarchy, so
//! meshes of millions of faces are measured in seconds. Meshes are compared in world coordinates
//! (points + mesh_origin), so a reference and a result with different origins line up. Every
//! figure is deterministic: the samples come from a seeded counter-based generator and sums are
//! reduced in a fixed order, so 1 or N threads give the same bits. Definitions: docs/metrics.md.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

//! Distances of a set of query points to a surface, in metres.
struct DistanceStats
{
    double mean = 0.0;
    double rms = 0.0;
    double max = 0.0;
    std::size_t samples = 0;  //!< number of query points
};

struct ErrorParams
{
    //! Area-uniform samples drawn on each of the two surfaces; 0 = automatic:
    //! max(min_samples, faces of that surface), about one sample per face of a dense mesh and
    //! still a dense cover of a coarse LOD. Chosen by us.
    std::size_t samples = 0;
    //! Floor of the automatic sample count. Chosen by us: 200,000 samples put one sample every
    //! D / 300 or so on a building of bbox diagonal D, finer than any dormer or chimney.
    std::size_t min_samples = 200'000;
    //! Seed of the sample positions (the same seed gives the same samples on every machine).
    std::uint64_t seed = 1;
};

struct SurfaceError
{
    //! The paper's fitting error: every reference vertex to the closest point of the result's
    //! surface.
    DistanceStats reference_to_result;
    //! Dense area-uniform samples of the result to the reference's surface.
    DistanceStats result_to_reference;
    //! Dense area-uniform samples of the reference to the result's surface.
    DistanceStats reference_samples_to_result;
    //! Every result vertex to the reference's surface.
    DistanceStats result_vertices_to_reference;
    //! Symmetric Hausdorff distance, estimated on all four point sets above (vertices and samples
    //! of both surfaces): the largest of their maxima.
    double hausdorff = 0.0;
    //! "Mean error vs the truth" of the evaluation: the average of the two mean distances on dense
    //! area-uniform samples, reference -> result and result -> reference, so a missing part
    //! counts as much as a displaced one.
    double mean_symmetric = 0.0;
    //! Of the reference; the unit of the relative figures (percent_of_diagonal).
    double bbox_diagonal = 0.0;
    double seconds = 0.0;  //!< whole call
};

//! \p metres as a percentage of \p diagonal (0 when the diagonal is 0).
[[nodiscard]] inline double percent_of_diagonal(double metres, double diagonal)
{
    return diagonal > 0.0 ? 100.0 * metres / diagonal : 0.0;
}

//! bad_params when min_samples and samples are both 0.
[[nodiscard]] Status validate(const ErrorParams& params);

//! Measures \p result against \p reference (both in world coordinates). Deleted faces and
//! vertices, and isolated vertices, are ignored.
//! \return the distances, or bad_params (see validate), empty_mesh (a mesh without a face of
//! positive area), invalid_geometry (a non-finite point); the detail names "reference" or
//! "result".
[[nodiscard]] Result<SurfaceError> measure_surface_error(const Mesh& reference, const Mesh& result,
                                                         const ErrorParams& params = {});

//! A ground-truth plane: n.x + d = 0 in world coordinates, unit normal, and the area of the true
//! surface lying on it.
struct ReferencePlane
{
    Plane plane;
    double area_m2 = 0.0;
};

struct PlaneFidelityParams
{
    //! A result face lies on a true plane when its normal is within this angle of the plane's
    //! (either orientation) ... Chosen by us: the paper's region-growing tolerance (section 4).
    double angle_tolerance_deg = 15.0;
    //! ... and its three corners are within this distance of the plane. 0 = automatic:
    //! offset_tolerance_ratio x diagonal_m.
    double offset_tolerance_m = 0.0;
    //! Chosen by us: 1% of the bbox diagonal, about ten times the mean error of a good
    //! simplification and well below the size of a dormer or a roof step.
    double offset_tolerance_ratio = 0.01;
    //! The length scale of the automatic offset tolerance; 0 = the result's bbox diagonal (pass
    //! the reference's so every result of one reference is judged alike).
    double diagonal_m = 0.0;
    //! A true plane is present when the result faces lying on it cover at least this share of its
    //! true area. Chosen by us: at most half of a roof or wall may be cut away.
    double min_coverage = 0.5;
};

struct PlaneMatch
{
    double covered_area_m2 = 0.0;  //!< result faces assigned to this plane (see docs/metrics.md)
    double coverage = 0.0;         //!< covered / true area, capped at 1
    bool present = false;
    double normal_deviation_deg = 0.0;  //!< area-weighted over the assigned faces
};

struct PlaneFidelity
{
    std::size_t true_planes = 0;
    std::size_t planes_present = 0;
    //! planes_present / true_planes; 1 when there is no true plane (nothing could be lost).
    double share_present = 0.0;
    //! Mean angle between each assigned result face's normal and its true plane's normal,
    //! weighted by face area, over every face assigned to a true plane.
    double area_weighted_normal_deviation_deg = 0.0;
    //! Result area on no true plane (curved parts, cut corners, wrong slopes).
    double unassigned_area_m2 = 0.0;
    double offset_tolerance_m = 0.0;  //!< the value used
    std::vector<PlaneMatch> planes;   //!< parallel to the truth planes
};

//! bad_params when a tolerance is out of range (angle in (0, 90) deg, lengths finite and >= 0,
//! min_coverage in (0, 1]).
[[nodiscard]] Status validate(const PlaneFidelityParams& params);

//! How well \p result keeps the planes of \p truth. Each result face is assigned to the one true
//! plane it lies on best (see PlaneFidelityParams); coplanar true planes (same plane within the
//! tolerances) share their covered area in proportion to their true areas.
//! \return the fidelity, or bad_params (invalid params, a plane with a non-unit or non-finite
//! normal, or a non-positive area, named by index), empty_mesh (no face), invalid_geometry.
[[nodiscard]] Result<PlaneFidelity> measure_plane_fidelity(std::span<const ReferencePlane> truth,
                                                           const Mesh& result,
                                                           const PlaneFidelityParams& params = {});

}  // namespace citylod
