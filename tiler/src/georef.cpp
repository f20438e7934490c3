// resolve_georeference: every source of georeference for an input, checked against each other.

#include "citylod/tiler/georef.h"

#include <cmath>
#include <cstdio>

#include <GeographicLib/LocalCartesian.hpp>
#include <ogr_spatialref.h>

#include "detail/crs.h"
#include "detail/discover.h"
#include "detail/gdal_util.h"
#include "detail/sidecars.h"

namespace citylod::tiler
{
namespace
{

namespace fs = std::filesystem;

// Origins are decimal numbers from text files; equal ones parse to equal doubles, so this only
// absorbs a different number of written decimals.
constexpr double kOriginAgreement_m = 1e-6;

struct Claim
{
    std::string where;  //!< file name or "the run's crs / origin setting"
    fs::path file;      //!< empty for the config
    std::string crs;
    std::optional<std::array<double, 3>> origin;
};

std::string describe_origin(const std::array<double, 3>& o)
{
    char text[128];
    std::snprintf(text, sizeof(text), "%.6f,%.6f,%.6f", o[0], o[1], o[2]);
    return text;
}

std::string folder_list(const std::vector<fs::path>& folders)
{
    std::string text;
    for (const fs::path& folder : folders)
    {
        text += (text.empty() ? "" : ", ") + folder.string();
    }
    return text;
}

}  // namespace

Result<GeoReference> resolve_georeference(const CityInputSpec& spec,
                                          const std::vector<fs::path>& sidecar_folders)
{
    Result<std::vector<detail::SidecarGeoref>> sidecars = detail::find_sidecars(sidecar_folders);
    if (!sidecars)
    {
        return sidecars.status;
    }
    std::vector<Claim> claims;
    if (!spec.crs.empty() || spec.origin)
    {
        claims.push_back(Claim{"the run's crs/origin setting", {}, spec.crs, spec.origin});
    }
    for (const detail::SidecarGeoref& sidecar : *sidecars)
    {
        claims.push_back(Claim{sidecar.file.string(), sidecar.file, sidecar.crs, sidecar.origin});
    }

    const Claim* crs_claim = nullptr;
    std::optional<detail::ParsedCrs> crs;
    for (const Claim& claim : claims)
    {
        if (claim.crs.empty())
        {
            continue;
        }
        Result<detail::ParsedCrs> parsed = detail::parse_mesh_crs(claim.crs, claim.where);
        if (!parsed)
        {
            return parsed.status;
        }
        if (!crs)
        {
            crs = std::move(*parsed);
            crs_claim = &claim;
        }
        else if (!detail::same_crs(*crs, *parsed))
        {
            return Status::error(Errc::bad_params, claim.where +
                                                       ": contradictory georeference: CRS '" +
                                                       parsed->text + "' but " + crs_claim->where +
                                                       " says '" + crs->text + "'");
        }
    }
    const Claim* origin_claim = nullptr;
    for (const Claim& claim : claims)
    {
        if (!claim.origin)
        {
            continue;
        }
        if (origin_claim == nullptr)
        {
            origin_claim = &claim;
            continue;
        }
        for (int k = 0; k < 3; ++k)
        {
            if (std::abs((*claim.origin)[static_cast<std::size_t>(k)] -
                         (*origin_claim->origin)[static_cast<std::size_t>(k)]) > kOriginAgreement_m)
            {
                return Status::error(Errc::bad_params,
                                     claim.where + ": contradictory georeference: origin " +
                                         describe_origin(*claim.origin) + " but " +
                                         origin_claim->where + " says " +
                                         describe_origin(*origin_claim->origin));
            }
        }
    }

    GeoReference georef;
    if (origin_claim != nullptr)
    {
        georef.origin = *origin_claim->origin;
    }
    if (!crs)
    {
        if (!spec.allow_local)
        {
            if (origin_claim != nullptr)
            {
                return Status::error(Errc::bad_params,
                                     origin_claim->where +
                                         ": gives an origin but no CRS (add the .prj, or set crs)");
            }
            return Status::error(
                Errc::bad_params,
                spec.input.string() +
                    ": no georeference (no metadata.xml, *_offset.xyz + .prj or "
                    "odm_georeferencing/coords.txt in " +
                    folder_list(sidecar_folders) +
                    ", and no crs given); set crs and origin, or allow local coordinates");
        }
        georef.local = true;
        georef.source = origin_claim != nullptr ? origin_claim->file : fs::path();
        return georef;
    }
    georef.crs = crs->text;
    georef.source = crs_claim->file.empty() ? fs::path("config") : crs_claim->file;
    if (crs->enu)
    {
        georef.enu = true;
        georef.enu_lat_deg = crs->enu_lat_deg;
        georef.enu_lon_deg = crs->enu_lon_deg;
    }
    else
    {
        georef.crs_wkt = detail::to_wkt(*crs->srs);
        georef.epsg = detail::epsg_code(*crs->srs);
        // OSR parses some malformed WKT it then cannot write back; outputs need the WKT.
        if (georef.crs_wkt.empty())
        {
            const fs::path blamed = crs_claim->file.empty() ? fs::path("config") : crs_claim->file;
            return Status::error(Errc::bad_params, blamed.string() + ": the CRS '" + crs->text +
                                                       "' cannot be written as WKT2");
        }
    }
    return georef;
}

Result<GeoReference> resolve_georeference(const CityInputSpec& spec)
{
    Result<detail::DiscoveredInput> input = detail::discover_input(spec.input);
    if (!input)
    {
        return input.status;
    }
    return resolve_georeference(spec, input->sidecar_folders);
}

struct Wgs84Converter::Impl
{
    bool enu = false;
    GeographicLib::LocalCartesian frame;
    std::unique_ptr<OGRCoordinateTransformation> transform;
};

Wgs84Converter::Wgs84Converter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Wgs84Converter::Wgs84Converter(Wgs84Converter&&) noexcept = default;
Wgs84Converter& Wgs84Converter::operator=(Wgs84Converter&&) noexcept = default;
Wgs84Converter::~Wgs84Converter() = default;

Result<Wgs84Converter> Wgs84Converter::create(const GeoReference& georeference)
{
    if (georeference.local)
    {
        return Status::error(Errc::bad_params,
                             "local coordinates have no position on Earth (no WGS84 conversion)");
    }
    auto impl = std::make_unique<Impl>();
    if (georeference.enu)
    {
        impl->enu = true;
        impl->frame.Reset(georeference.enu_lat_deg, georeference.enu_lon_deg, 0.0);
        return Wgs84Converter(std::move(impl));
    }
    Result<detail::ParsedCrs> crs = detail::parse_mesh_crs(
        georeference.crs, georeference.source.empty() ? "crs" : georeference.source.string());
    if (!crs)
    {
        return crs.status;
    }
    detail::GdalErrorScope errors;
    const OGRSpatialReference wgs84 = detail::wgs84_crs();
    // The horizontal part only: a compound CRS with a vertical datum would need geoid grids, and
    // the height stays the CRS height (see the header).
    const OGRSpatialReference horizontal = detail::horizontal_crs(*crs->srs);
    impl->transform.reset(OGRCreateCoordinateTransformation(&horizontal, &wgs84));
    if (!impl->transform)
    {
        return Status::error(Errc::bad_params,
                             georeference.crs + ": no transformation to WGS84" + errors.suffix());
    }
    return Wgs84Converter(std::move(impl));
}

Result<std::array<double, 3>> Wgs84Converter::to_wgs84(const std::array<double, 3>& crs) const
{
    if (impl_->enu)
    {
        double lat = 0.0;
        double lon = 0.0;
        double h = 0.0;
        impl_->frame.Reverse(crs[0], crs[1], crs[2], lat, lon, h);
        return std::array<double, 3>{lon, lat, h};
    }
    double x = crs[0];
    double y = crs[1];
    detail::GdalErrorScope errors;
    if (impl_->transform->Transform(1, &x, &y) == 0 || !std::isfinite(x) || !std::isfinite(y))
    {
        return Status::error(Errc::invalid_geometry,
                             "cannot transform point to WGS84" + errors.suffix());
    }
    return std::array<double, 3>{x, y, crs[2]};
}

}  // namespace citylod::tiler
