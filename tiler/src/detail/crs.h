#pragma once
// Parsing the CRS texts the sidecars and configs use into one representation, and comparing them.

#include <memory>
#include <string>

#include <ogr_spatialref.h>

#include "citylod/core/status.h"

namespace citylod::tiler::detail
{

//! A CRS as understood by the tiler: a GDAL spatial reference (traditional GIS axis order), or a
//! local East-North-Up frame at a tangent point.
struct ParsedCrs
{
    std::string text;  //!< as given, trimmed
    bool enu = false;
    double enu_lat_deg = 0.0;
    double enu_lon_deg = 0.0;
    std::unique_ptr<OGRSpatialReference> srs;  //!< set unless enu
};

//! Reads "EPSG:nnnn" (also "EPSG:h+v"), a WKT (1 or 2), a PROJ string ("+proj=..."), an
//! OpenDroneMap header ("WGS84 UTM 32N"), a URN, or "ENU:lat,lon". \p where names the file or
//! config field in errors. Rejects geographic, geocentric and non-metre CRSs: mesh coordinates
//! must be metres.
[[nodiscard]] Result<ParsedCrs> parse_mesh_crs(const std::string& text, const std::string& where);

//! Same CRS (ENU: same tangent point; GDAL: OGRSpatialReference::IsSame).
[[nodiscard]] bool same_crs(const ParsedCrs& a, const ParsedCrs& b);

//! EPSG code of a spatial reference (its authority code or GDAL's identification), else 0.
[[nodiscard]] int epsg_code(const OGRSpatialReference& srs);

//! WKT2 (2019) of a spatial reference on one line, empty when GDAL cannot write it.
[[nodiscard]] std::string to_wkt(const OGRSpatialReference& srs);

//! The horizontal part of a CRS (a compound CRS without its vertical datum), re-read from its
//! EPSG code when it has one, so PROJ finds the registered datum transformations for it (a CRS
//! without its identifier may get another, metres-off, transformation). Traditional axis order.
[[nodiscard]] OGRSpatialReference horizontal_crs(const OGRSpatialReference& srs);

//! WGS84 longitude / latitude (EPSG:4326, traditional axis order).
[[nodiscard]] OGRSpatialReference wgs84_crs();

//! Trims blanks at both ends.
[[nodiscard]] std::string trim(const std::string& text);

}  // namespace citylod::tiler::detail
