#pragma once
//! \file cityjson.h
//! Real LoD1/LoD2 buildings from CityJSON (1.0, 1.1, 2.0) as exact polygon models with truth
//! planes, so real roof shapes serve as ground truth for the simplifier.
//!
//! Per building (a top-level Building with its BuildingParts), the finest LoD geometry of each
//! object is taken (MultiSurface, CompositeSurface, Solid, MultiSolid, CompositeSolid; `transform`
//! applied). Adjacent surfaces on one plane (within the angle and distance tolerances) merge into
//! one truth plane fitted to them; T-junctions are closed; every vertex is then moved onto the
//! planes of its surfaces (exactly onto up to three independent planes, by least squares where
//! more planes meet, never by more than max_snap_m along a direction), so the model lies on its
//! truth planes to rounding where the data allow it. Surfaces with holes are triangulated by
//! GEOS's constrained Delaunay triangulation.

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/synth/building.h"
#include "citylod/synth/model.h"

namespace citylod::gen
{

struct CityJsonOptions
{
    std::vector<std::string> building_ids;  //!< only these buildings (empty: all)
    std::size_t max_buildings = 0;          //!< 0 = no limit; buildings are taken in id order
    double coplanar_angle_deg = 1.0;        //!< adjacent surfaces closer than this may merge ...
    double coplanar_distance_m = 0.005;  //!< ... if each one's corners are this close to the other
    double conforming_tolerance_m = 0.002;  //!< corners this close to an edge are inserted into it
    //! Largest move of a vertex along one direction: a few times the data's millimetre rounding.
    //! Larger moves would be along nearly parallel planes and can fold narrow walls (3dfier has
    //! walls 1 cm wide).
    double max_snap_m = 0.005;
};

[[nodiscard]] Status validate(const CityJsonOptions& options);

enum class SurfaceSemantic
{
    none,
    roof,
    wall,
    ground,
    other,
};

struct CityJsonBuilding
{
    std::string id;
    std::string lod;  //!< finest LoD used, as written ("2.2", "1", ...); several parts: the finest
    std::vector<std::pair<std::string, std::string>> attributes;  //!< scalar attributes, as text
    //! The exact model in coordinates relative to CityJsonModel::origin; part = 0 everywhere.
    synth::PolygonModel model;
    //! Per polygon of model: its semantic (ground polygons are the footprint).
    std::vector<SurfaceSemantic> polygon_semantic;
    std::size_t surfaces = 0;             //!< CityJSON surfaces read
    std::size_t surfaces_dropped = 0;     //!< degenerate (< 3 distinct corners or no area)
    std::size_t surfaces_with_holes = 0;  //!< triangulated by constrained Delaunay
    double max_snap_move_m = 0.0;         //!< largest vertex move onto the planes
    double max_plane_residual_m = 0.0;    //!< largest corner distance to its planes after the move
};

struct CityJsonModel
{
    std::string version;
    std::string crs;  //!< metadata.referenceSystem when present (e.g. "EPSG:7415"), else empty
    Vec3d origin{0.0, 0.0, 0.0};  //!< centre of the buildings' bbox, rounded to the metre
    std::vector<CityJsonBuilding> buildings;  //!< sorted by id
};

//! \return the buildings, or io_error (unreadable), parse_error (not CityJSON, bad indices,
//! unsupported version) naming the file and the JSON path, or bad_params (a requested id that is
//! not a building, or options that fail validate).
[[nodiscard]] Result<CityJsonModel> read_cityjson(const std::filesystem::path& path,
                                                  const CityJsonOptions& options = {});

//! All buildings of \p model as one dense mesh pair with truth (the CityJSON side of
//! synth::make_building): densified to spec.edge_length_m, jittered and noisy as spec says
//! (spec.shape is ignored). Meshes carry mesh_origin = model.origin; planes, like the points, are
//! relative to it.
[[nodiscard]] synth::SyntheticBuilding densify_buildings(const CityJsonModel& model,
                                                         const synth::BuildingSpec& spec);

}  // namespace citylod::gen
