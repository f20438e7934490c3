#pragma once
//! \file output_3dtiles.h
//! 3D Tiles 1.1 output (`tiles/tileset.json` plus one glTF 2.0 binary per building and LOD) and a
//! plain GLB writer for one mesh. See docs/outputs.md for the tile tree, the geometricError
//! mapping and the axis conventions.

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/scheduler/building_output.h"
#include "citylod/scheduler/building_source.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

//! Converts a point of the run's CRS (x, y, z) to WGS84 {longitude deg, latitude deg, ellipsoidal
//! height m}; returns false when the point cannot be converted. The scheduler wraps
//! tiler::Wgs84Converter (GDAL; called from one thread only); tests pass a GeographicLib UTM.
using ToWgs84 =
    std::function<bool(const std::array<double, 3>& crs, std::array<double, 3>& lonlath)>;

struct GlbOptions
{
    //! KHR_mesh_quantization: positions as normalised 16-bit integers, undone by the node's scale
    //! and translation (about 1/65535 of the mesh's extent). Off: 32-bit floats.
    bool quantize = false;
    //! EXT_meshopt_compression of every buffer view (positions with the attribute codec, indices
    //! with the triangle codec), as a required extension without an uncompressed copy. Meant on
    //! top of quantize: the codecs work on bytes, and 16-bit positions repeat far more of them.
    bool meshopt = false;
    SurfaceParams surfaces;  //!< for the roof/wall/ground materials
};

struct Tiles3dOptions
{
    //! CRS -> WGS84 conversion. Empty: no root transform; the tiles stay in the run's CRS axes
    //! around the origin (a local, ungeoreferenced tileset).
    ToWgs84 to_wgs84;
    //! Origin of the tileset's east-north-up frame, in the CRS. Default: the centre of the
    //! buildings' bbox at their lowest point, rounded to the metre.
    std::optional<std::array<double, 3>> origin;
    GlbOptions glb;
};

struct Tiles3dReport
{
    std::size_t tiles = 0;  //!< tiles with content
    //! Written files relative to the tileset's folder ("tileset.json" last), for the manifest.
    std::vector<std::string> files;
    std::array<double, 3> origin_crs{0.0, 0.0, 0.0};    //!< the ENU origin used
    std::array<double, 3> origin_wgs84{0.0, 0.0, 0.0};  //!< lon, lat, h (when georeferenced)
    //! Column-major 4x4 root transform (ENU -> ECEF), identity when not georeferenced.
    std::array<double, 16> root_transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

//! Writes \p dir/tileset.json and \p dir/<building>_lod<k>.glb (k = 0 finest, as in
//! BuildingOutput::lods; unsafe id characters replaced by '_'). Each .glb is written atomically
//! and tileset.json last; on failure the files written by this call are removed.
//! \return bad_params (no building, missing mesh, face_region of the wrong size, empty or duplicate
//! ids, bad option), invalid_geometry (a point the conversion refuses) or io_error naming the file.
[[nodiscard]] Result<Tiles3dReport> write_3dtiles(const std::filesystem::path& dir,
                                                  std::span<const BuildingOutput> buildings,
                                                  const tiler::GeoReference& georef,
                                                  const Tiles3dOptions& options = {});

//! write_3dtiles with one building's meshes in memory at a time: the buildings' bounds first (the
//! default origin; loading each once unless \p buildings already keeps them), then each building
//! loaded, its tiles written and the building released. Same files and errors as the overload
//! above given the same buildings.
[[nodiscard]] Result<Tiles3dReport> write_3dtiles(const std::filesystem::path& dir,
                                                  const BuildingSource& buildings,
                                                  const tiler::GeoReference& georef,
                                                  const Tiles3dOptions& options = {});

//! One mesh as a .glb in its own local frame (mesh-local coordinates, mesh_origin not added; glTF
//! Y-up: (x, y, z) -> (x, z, -y)), one primitive per surface class. \p face_region may be empty.
//! Atomic write. \return bad_params (empty mesh, face_region of the wrong size) or io_error.
[[nodiscard]] Status write_glb(const Mesh& mesh, std::span<const std::int32_t> face_region,
                               const std::filesystem::path& path, const GlbOptions& options = {});

}  // namespace citylod::scheduler
