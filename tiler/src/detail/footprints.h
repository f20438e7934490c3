#pragma once
// Reading building footprints with GDAL/OGR (GeoPackage, Shapefile, GeoJSON, FlatGeobuf, any
// vector format GDAL reads) in any CRS, reprojected into the export coordinates of the mesh.
// OGR/GEOS does the 2D geometry: validity (MakeValid), buffering, the reference point.

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/tiler/city.h"

#include "cells.h"

namespace citylod::tiler::detail
{

struct Footprint
{
    std::string id;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::vector<Ring> rings;         //!< the valid footprint, export coordinates
    std::vector<Ring> buffer_rings;  //!< buffered by the margin; empty without margin
    Point2 reference{};              //!< a point inside the footprint (OGR PointOnSurface)
};

struct FootprintSet
{
    std::vector<Footprint> footprints;  //!< sorted by id
    std::vector<std::string> warnings;
};

//! \return the footprints, or io_error / parse_error / bad_params with one line naming the file:
//! missing or unreadable file, no polygon layer, unknown id field, duplicate ids, no transform
//! from the footprints' CRS to the mesh's.
[[nodiscard]] Result<FootprintSet> read_footprints(const std::filesystem::path& file,
                                                   const std::string& id_field, double margin_m,
                                                   const GeoReference& georef);

//! The cells of the clipping: every footprint (priority 0) and buffer (priority 1).
[[nodiscard]] std::vector<Cell> footprint_cells(const std::vector<Footprint>& footprints);

}  // namespace citylod::tiler::detail
