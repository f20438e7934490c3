#pragma once
//! \file building.h
//! Seeded synthetic buildings with ground truth, for tests, benchmarks and `citylod gen`.
//!
//! A building is built from exact planar polygons (its truth planes), densely and irregularly
//! triangulated (1-to-4 splits down to the target edge length, then vertices slid inside their
//! facet or along their crease), and perturbed with Gaussian noise along the vertex normal. The
//! same spec and seed give the same mesh on every machine: the generator uses its own portable RNG.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::synth
{

enum class Shape
{
    plane,    //!< an open square patch (has a boundary), for filter tests
    flat,     //!< box with a flat roof
    gable,    //!< box with a gable roof
    hip,      //!< box with a hip roof
    l_shape,  //!< L-shaped footprint, two wings of different heights with flat roofs
    dormers,  //!< gable house with two dormers and a chimney
    tower,    //!< a faceted cylinder tower with a flat roof (curved: should mostly stay ungrouped)
    dome,     //!< a box with a hemispherical dome on top (curved)
    block,    //!< a row of touching houses of different heights on a ground plane
    torus,    //!< a smooth torus: no planes at all
    //! A polyhedral torus (26 planes, 48 corners): our reading of the paper's noisy torus of
    //! Table 3, see paper_torus_spec().
    faceted_torus,
};

[[nodiscard]] const char* to_string(Shape shape);
[[nodiscard]] bool shape_from_string(const std::string& name, Shape& shape);

struct BuildingSpec
{
    Shape shape = Shape::gable;
    double edge_length_m = 0.5;  //!< target edge length of the dense triangulation
    double noise_ratio =
        0.0;  //!< Gaussian sigma along the normal, as a fraction of the mean edge length
    double jitter_ratio =
        0.3;  //!< tangential jitter (irregular triangulation), fraction of the edge length
    std::uint64_t seed = 1;
    //! > 0: densify to exactly this many vertices (longest edges first) instead of to
    //! edge_length_m; the paper's torus has 2686.
    std::size_t target_vertices = 0;
    std::size_t outlier_count = 0;      //!< vertices of the noisy mesh moved far along their normal
    double outlier_offset_ratio = 3.0;  //!< outlier offset, as a fraction of the mean edge length
};

//! The paper's noisy torus (Table 3: 2,686 vertices, noise 30 % of the mean edge; it is simplified
//! to 50 vertices there). Table 3's torus has sharp features ("clean sharp features", "offset in
//! the corners", and errors far below what 50 vertices allow on a smooth torus), so it is read as
//! the faceted torus.
[[nodiscard]] BuildingSpec paper_torus_spec(std::uint64_t seed = 1);

struct TruthPlane
{
    Plane plane;           //!< unit normal pointing out of the solid
    double area_m2 = 0.0;  //!< area of the building surface on that plane
};

struct SyntheticBuilding
{
    Mesh noisy;                      //!< what a reconstruction would deliver
    Mesh clean;                      //!< same connectivity, exact positions on the truth surface
    std::vector<TruthPlane> planes;  //!< the planar parts of the truth (empty for a torus)
    std::vector<int>
        face_plane;  //!< per face of clean/noisy: index into planes, -1 on curved parts
    double mean_edge_length_m = 0.0;
};

//! \pre spec.edge_length_m > 0, spec.noise_ratio >= 0
[[nodiscard]] SyntheticBuilding make_building(const BuildingSpec& spec);

}  // namespace citylod::synth
