#pragma once
// Files of a tiled city export: OBJ tiles, metadata.xml and the footprint layers.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/gen/tiled_city.h"

namespace citylod::gen::detail
{

// OBJ text of an indexed triangle set; decimals < 0: 17 significant digits.
[[nodiscard]] std::string obj_text(const std::vector<Vec3d>& points,
                                   const std::vector<std::array<std::uint32_t, 3>>& faces,
                                   int decimals, const std::string& comment);

[[nodiscard]] std::string metadata_xml(const std::string& crs, const std::array<double, 3>& origin);

// The horizontal part of a CRS as "EPSG:n" when it has an EPSG code, else its WKT; empty and
// \p error set when GDAL cannot read \p crs.
[[nodiscard]] std::string horizontal_crs(const std::string& crs, std::string& error);

// The bytes of a footprint file for \p path: the buildings' footprints (export CRS) in
// \p target_crs, written by GDAL's driver "GeoJSON" or "GPKG". Errors name \p path.
[[nodiscard]] Result<std::string> footprint_file(const std::vector<CityBuildingTruth>& buildings,
                                                 const std::string& export_crs,
                                                 const std::string& target_crs,
                                                 const std::string& driver,
                                                 const std::filesystem::path& path);

}  // namespace citylod::gen::detail
