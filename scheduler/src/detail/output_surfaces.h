#pragma once
//! \file output_surfaces.h
//! The surfaces the output writers share: each planar region's edge-connected triangles merged
//! into one polygon (outer ring and holes), ungrouped triangles kept, every surface classified
//! (roof / wall / ground / outer ceiling). Private to the scheduler module.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/scheduler/building_output.h"
#include "citylod/scheduler/building_source.h"

namespace citylod::scheduler::detail
{

struct OutputPolygon
{
    //! Vertex indices of the mesh; rings[0] is the outer ring, counter-clockwise seen from outside
    //! (the faces' orientation), the others are holes, clockwise.
    std::vector<std::vector<std::uint32_t>> rings;
    SurfaceClass surface = SurfaceClass::wall;
    std::int32_t region = -1;  //!< -1: an ungrouped triangle
    std::size_t triangles = 1;
};

struct SurfaceSet
{
    std::vector<OutputPolygon> polygons;
    //! Per face: its surface class (and so the glTF material).
    std::vector<SurfaceClass> face_class;
    //! One connected shell without border edges and with a positive volume.
    bool closed = false;
    //! The faces were oriented inwards (negative volume of a closed shell): every ring and face
    //! was reversed so the output faces outwards.
    bool flipped = false;
    std::size_t regions_split = 0;
};

//! Checks one LOD the caller passed: mesh present, not empty, no deleted elements, face_region of
//! the right size. \p what names the building and LOD in the message.
[[nodiscard]] Status check_lod(const LodOutput& lod, const std::string& what);

//! \p ground_z_local: the building's ground in mesh-local coordinates.
[[nodiscard]] SurfaceSet build_surfaces(const LodOutput& lod, double ground_z_local,
                                        const SurfaceParams& params);

//! Class of a surface from its unit normal and its highest point above the ground.
[[nodiscard]] SurfaceClass classify_surface(const Vec3d& unit_normal, double height_above_ground_m,
                                            const SurfaceParams& params);

//! Mesh-local ground height of a building for \p lod: BuildingOutput::ground_z (in the CRS)
//! converted, or the lowest vertex of the mesh.
[[nodiscard]] double local_ground_z(const BuildingOutput& building, const LodOutput& lod,
                                    double georef_origin_z);

//! Checks the ids of \p buildings: non-empty and unique (bad_params).
[[nodiscard]] Status check_ids(const BuildingSource& buildings);

//! Checks every LOD of \p building (check_lod) and that it has one (bad_params).
[[nodiscard]] Status check_building(const BuildingOutput& building);

[[nodiscard]] Status check_surface_params(const SurfaceParams& params);

}  // namespace citylod::scheduler::detail
