#pragma once
//! \file filter.h
//! Stage 1: feature-preserving mesh filtering (Li & Nan 2021, section 3.1): bilateral face-normal
//! filtering, eq. (1)-(3), alternating with the face-normal based vertex update, eq. (5).
//!
//! Every parameter (meaning, unit, default, paper reference) and the automatic choice of the
//! neighbourhood are described in docs/filter.md.

#include <cstddef>
#include <string_view>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

enum class Neighbourhood
{
    automatic,  //!< geometric for the first iterations when the input is crumpled, then topological
    topological,  //!< faces sharing a vertex with the query face and within theta of it (paper
                  //!< default)
    geometric,    //!< all faces whose centroid is within a radius of the query face's centroid
};

//! "automatic", "topological" or "geometric".
[[nodiscard]] const char* to_string(Neighbourhood mode);

//! Parses "auto", "automatic", "topological" or "geometric"; false (and \p mode untouched)
//! otherwise.
[[nodiscard]] bool neighbourhood_from_string(std::string_view name, Neighbourhood& mode);

struct FilterParams
{
    int iterations = 15;      //!< paper 3.1: 10-20 iterations; Fig. 3 converges at 15
    double theta_deg = 20.0;  //!< eq. (2) and the neighbourhood test; paper default 20 deg
    //! Paper 3.1: geometric "at the beginning" for crumpled input, topological otherwise.
    Neighbourhood neighbourhood = Neighbourhood::automatic;
    //! Keep boundary vertices (holes, tile borders) in place, so neighbouring tiles still meet.
    //! Chosen by us: the paper filters closed building models and does not discuss borders.
    bool fix_boundary = true;
    //! Stop when the largest vertex displacement of an iteration falls below this fraction of the
    //! current mean edge length. Chosen by us (the paper's "displacement within a threshold", 3.1).
    double stop_displacement_ratio = 1e-4;

    //! Ablation switches of Fig. 3: false sets the weight to 1.
    bool use_alpha = true;  //!< spatial weight alpha, eq. (2)
    bool use_beta = true;   //!< normal proximity weight beta, eq. (2)

    //! sigma_dist of eq. (2) in metres; 0 = the mean edge length of the current mesh, recomputed at
    //! every iteration (paper 3.1: "estimated by the average edge length").
    double sigma_dist_m = 0.0;

    //! Geometric neighbourhood radius as a multiple of the current mean edge length. Chosen by us:
    //! at 2 edge lengths alpha has fallen to exp(-2), and the disc holds about 30 faces.
    double geometric_radius_ratio = 2.0;
    //! Automatic mode: the input counts as crumpled, and the geometric neighbourhood is used, while
    //! the normal dispersion exceeds this angle. The dispersion is acos(1 - m), m the median over
    //! faces of the mean (1 - n_i.n_j) over the vertex-neighbour faces (docs/filter.md). Chosen by
    //! us from the synthetic noise series (10% noise: 19 deg, 20%: 35 deg, 30%: 46 deg).
    double crumpled_dispersion_deg = 30.0;
    //! Automatic mode: at most this many geometric iterations before switching to the topological
    //! neighbourhood (paper 3.1: "after a few iterations"). Chosen by us.
    int max_geometric_iterations = 3;
    //! Automatic mode: keep beta in the crumpled (geometric) iterations. Chosen by us: off, because
    //! with normals spread wider than theta, beta leaves each face almost alone (docs/filter.md).
    bool crumpled_use_beta = false;

    //! Bilateral filterings of eq. (3) per iteration, each from the previous one's normals (for the
    //! neighbourhood test, beta and the averaged normals). The paper does one (the default).
    int normal_passes = 1;
    //! Vertex-update sweeps of eq. (5) per normal filtering, each from the previous sweep's
    //! positions with the same filtered normals. The paper does one (the default).
    int vertex_sweeps = 1;
};

struct FilterReport
{
    int iterations_run = 0;
    bool converged = false;            //!< stopped early on stop_displacement_ratio
    double max_displacement_m = 0.0;   //!< of the last iteration
    double mean_displacement_m = 0.0;  //!< of the last iteration, over the free vertices
    //! RMS over the free vertices of the distance between filtered and input positions: an
    //! estimate of the input's position noise, which the filter removed (segment's plane
    //! regularization uses it, SegmentParams::position_noise_m).
    double rms_total_displacement_m = 0.0;
    std::vector<double> seconds_per_iteration;
    double setup_seconds = 0.0;  //!< adjacency construction, once per call
    //! topological or geometric when every iteration used that neighbourhood; automatic when the
    //! first geometric_iterations were geometric and the rest topological.
    Neighbourhood neighbourhood_used = Neighbourhood::topological;
    int geometric_iterations = 0;
    //! Normal dispersion of the input (see FilterParams::crumpled_dispersion_deg).
    double initial_dispersion_deg = 0.0;
    double sigma_dist_m = 0.0;        //!< sigma_dist of the last iteration
    double geometric_radius_m = 0.0;  //!< radius of the last geometric iteration; 0 when none ran
    std::size_t fixed_vertices = 0;   //!< vertices kept in place (boundary with fix_boundary)
    //! Zero-area input faces; they keep their last defined normal.
    std::size_t degenerate_faces = 0;
    //! Filtered normals of the last iteration, indexed by face; a zero vector for a deleted face or
    //! a face that never had a defined normal. The segmentation stage consumes them.
    std::vector<Vec3d> face_normals;
};

[[nodiscard]] Status validate(const FilterParams& params);

//! Filters \p mesh in place: moves its vertices and sets its face normals to those of the filtered
//! geometry. Deterministic whatever the number of TBB threads.
//! \return the report, or bad_params, empty_mesh (no face), invalid_geometry (NaN/Inf points or
//! more faces than 32-bit indices hold).
[[nodiscard]] Result<FilterReport> filter(Mesh& mesh, const FilterParams& params = {});

}  // namespace citylod
