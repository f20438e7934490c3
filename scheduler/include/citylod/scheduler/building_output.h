#pragma once
//! \file building_output.h
//! What the output writers (CityJSON, 3D Tiles, GLB) get for one simplified building: its id and
//! footprint attributes, and one mesh per LOD with the planar region of every face and the LOD's
//! measured error. The writers only read: every field is a view of data the caller keeps alive for
//! the duration of the call.
//!
//! Coordinates: a mesh point p is at `georef.origin + mesh_origin(mesh) + p` in the run's CRS
//! (tiler::GeoReference), the same rule as for the tiler's building meshes.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::scheduler
{

//! Distance of an LOD to the input surface, in metres (the core's metrics; 0 = not measured).
struct LodError
{
    double mean_m = 0.0;
    double rms_m = 0.0;
    double hausdorff_m = 0.0;
};

//! One LOD of a building.
struct LodOutput
{
    const Mesh* mesh = nullptr;  //!< triangle mesh, garbage collected (no deleted elements)
    //! Per face (by FaceHandle::idx()): planar region id, -1 = ungrouped; empty = every face
    //! ungrouped. CollapseReport::face_region and LodSnapshot::face_region have this form.
    std::span<const std::int32_t> face_region;
    //! Optional: the plane of each region id (Structure::regions[i].plane), mesh-local. When
    //! empty, a region's plane is fitted to its vertices.
    std::span<const Plane> region_planes;
    LodError error;
};

//! One building, its LODs finest first (the order of CollapseReport::lods).
struct BuildingOutput
{
    std::string id;
    //! Footprint attributes (name, value as text), written as CityJSON attributes.
    std::span<const std::pair<std::string, std::string>> attributes;
    std::vector<LodOutput> lods;
    //! Height of the building's ground in the CRS (for GroundSurface); NaN = the lowest vertex of
    //! the LOD being written.
    double ground_z = std::numeric_limits<double>::quiet_NaN();
};

//! Semantic class of an output surface, see docs/outputs.md for the rule.
enum class SurfaceClass : std::uint8_t
{
    roof,
    wall,
    ground,
    outer_ceiling,  //!< faces down but is above the ground (overhangs, passages)
};

//! The CityJSON type name ("RoofSurface", ...).
[[nodiscard]] const char* to_cityjson_type(SurfaceClass surface);

//! How surfaces are merged and classified (shared by the CityJSON and glTF writers).
struct SurfaceParams
{
    //! A surface within this angle of vertical is a wall. Chosen by us (3DBAG-like): facades of
    //! real buildings lean a few degrees at most, roofs rarely exceed 80 degrees.
    double wall_max_tilt_deg = 10.0;
    //! A downward-facing surface whose highest point is at most this far above the building's
    //! ground is a GroundSurface; higher up it is an OuterCeilingSurface. Chosen by us.
    double ground_tolerance_m = 0.5;
    //! A region whose vertices leave its plane by more than this is written as its triangles
    //! instead of one polygon (the polygon would not be planar). val3dity's default (1 cm).
    double planarity_tolerance_m = 0.01;
};

}  // namespace citylod::scheduler
