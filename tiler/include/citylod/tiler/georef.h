#pragma once
//! \file georef.h
//! The georeference of a city input, read in one place: ContextCapture / DJI Terra metadata.xml,
//! Pix4D offset + .prj files, OpenDroneMap coords.txt, or the config's crs + origin (precedence
//! and formats in docs/tiler.md); and conversions of CRS positions to WGS84.

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/tiler/city.h"

namespace citylod::tiler
{

//! Reads every georeference sidecar found for \p spec.input (the nearest folder holding any, see
//! docs/tiler.md), checks that they and the spec's crs / origin agree, and fills a GeoReference.
//! \return bad_params / parse_error / io_error with one line naming the file: no georeference
//! (unless spec.allow_local), contradictory values, unknown EPSG code, unreadable WKT, a
//! geographic (degree) CRS, malformed sidecar.
[[nodiscard]] Result<GeoReference> resolve_georeference(const CityInputSpec& spec);

//! Same, from the list of folders to search (nearest first); used by City::open.
[[nodiscard]] Result<GeoReference> resolve_georeference(
    const CityInputSpec& spec, const std::vector<std::filesystem::path>& sidecar_folders);

//! Converts CRS positions of a georeference (origin already added) to WGS84 longitude, latitude
//! (degrees) and height. The height is the CRS height (ENU: ellipsoidal height over the tangent
//! point's ellipsoid), not converted between vertical datums. Not thread-safe: one per thread.
class Wgs84Converter
{
public:
    //! bad_params when the georeference is local or its CRS cannot be transformed.
    [[nodiscard]] static Result<Wgs84Converter> create(const GeoReference& georeference);

    Wgs84Converter(Wgs84Converter&&) noexcept;
    Wgs84Converter& operator=(Wgs84Converter&&) noexcept;
    ~Wgs84Converter();

    //! \return {lon, lat, h}, or invalid_geometry when the point cannot be transformed.
    [[nodiscard]] Result<std::array<double, 3>> to_wgs84(const std::array<double, 3>& crs) const;

private:
    struct Impl;
    explicit Wgs84Converter(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace citylod::tiler
