#pragma once
// Georeference sidecars of photogrammetry exports: each reader returns what its file states.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::tiler::detail
{

//! What one sidecar says: a CRS text and / or the CRS position of the export's (0, 0, 0).
struct SidecarGeoref
{
    std::filesystem::path file;
    std::string crs;                              //!< empty when the file gives none
    std::optional<std::array<double, 3>> origin;  //!< unset when the file gives none
};

//! ContextCapture / DJI Terra metadata.xml: <SRS> (EPSG:n, WKT or ENU:lat,lon) and the optional
//! <SRSOrigin>x,y,z</SRSOrigin> (absent = 0,0,0), parsed with GDAL's XML reader.
[[nodiscard]] Result<SidecarGeoref> read_metadata_xml(const std::filesystem::path& file);

//! Pix4D: <project>_offset.xyz ("x y z") and the CRS WKT of <project>_wkt.prj (or the only .prj
//! of the folder). \p prj may be empty (then the sidecar gives no CRS).
[[nodiscard]] Result<SidecarGeoref> read_pix4d_offset(const std::filesystem::path& offset_file,
                                                      const std::filesystem::path& prj);

//! OpenDroneMap coords.txt: first line the CRS ("WGS84 UTM 32N", "EPSG:n" or a PROJ string),
//! second line the integer offset "x y" of the model coordinates.
[[nodiscard]] Result<SidecarGeoref> read_odm_coords(const std::filesystem::path& file);

//! The sidecars of the first folder of \p folders (nearest first) that holds any; empty when none
//! holds one. Fails on a malformed sidecar or on ambiguous Pix4D files.
[[nodiscard]] Result<std::vector<SidecarGeoref>> find_sidecars(
    const std::vector<std::filesystem::path>& folders);

//! "x,y,z" or "x y z" (three finite numbers).
[[nodiscard]] bool parse_triplet(const std::string& text, std::array<double, 3>& value);

}  // namespace citylod::tiler::detail
