#pragma once
//! \file filter.h
//! Stage 1: feature-preserving mesh filtering (Li & Nan 2021, section 3.1): bilateral face-normal
//! filtering, eq. (1)-(3), alternating with the face-normal based vertex update, eq. (5).

#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

enum class Neighbourhood
{
    automatic,    //!< geometric for the first iterations when the input is crumpled, then topological
    topological,  //!< faces sharing a vertex with the query face and within theta of it (paper default)
    geometric,    //!< all faces whose centroid is within a radius of the query face's centroid
};

[[nodiscard]] const char* to_string(Neighbourhood mode);

struct FilterParams
{
    int iterations = 15;       //!< paper 3.1: 10-20 iterations; Fig. 3 converges at 15
    double theta_deg = 20.0;   //!< eq. (2) and the neighbourhood test; paper default 20 deg
    Neighbourhood neighbourhood = Neighbourhood::automatic;
    bool fix_boundary = true;  //!< keep boundary vertices (holes, tile borders) in place
    // Remaining fields are documented in filter.h's implementation notes and docs/parameters.md.
};

struct FilterReport
{
    int iterations_run = 0;
    double max_displacement_m = 0.0;   //!< of the last iteration
    double mean_displacement_m = 0.0;  //!< of the last iteration
    std::vector<double> seconds_per_iteration;
    Neighbourhood neighbourhood_used = Neighbourhood::topological;
    std::vector<Vec3d> face_normals;   //!< filtered normals of the last iteration, indexed by face
};

[[nodiscard]] Status validate(const FilterParams& params);

//! Filters \p mesh in place. Deterministic whatever the number of TBB threads.
[[nodiscard]] Result<FilterReport> filter(Mesh& mesh, const FilterParams& params = {});

}  // namespace citylod
