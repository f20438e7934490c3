#pragma once
// buildings/<id>/surfaces.json: every LOD of one building, exactly as simplified (points in the
// building's frame, the same numbers as its LOD files, faces in mesh order and the planar region of
// each face). The mesh files cannot carry the regions and their readers repair and reorder, so the
// city outputs (CityJSON polygons and semantics, 3D Tiles, the report's 3D view) are made from this
// file: from the output folder alone, also after a resumed run or a merge of cluster shards.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! The file name inside a building's folder.
inline constexpr const char* kSurfacesFile = "surfaces.json";

struct LodSurfaces
{
    Mesh mesh;
    std::vector<std::int32_t> face_region;  //!< per face, -1 = ungrouped
};

//! Writes \p meshes (garbage collected; the written point is point + mesh_origin) with their face
//! regions (each empty or one per face) atomically.
[[nodiscard]] Status write_lod_surfaces(const std::filesystem::path& path,
                                        std::span<const Mesh* const> meshes,
                                        std::span<const std::span<const std::int32_t>> regions);

//! Reads the file back; every mesh gets \p origin as its mesh_origin. \return io_error or
//! parse_error naming the file and the JSON path.
[[nodiscard]] Result<std::vector<LodSurfaces>> read_lod_surfaces(const std::filesystem::path& path,
                                                                 const Vec3d& origin);

}  // namespace citylod::scheduler::detail
