#include "detail/crs.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <cpl_conv.h>
#include <cpl_string.h>

#include "detail/gdal_util.h"

namespace citylod::tiler::detail
{
namespace
{

bool starts_with_nocase(const std::string& text, const std::string& prefix)
{
    if (text.size() < prefix.size())
    {
        return false;
    }
    for (std::size_t i = 0; i < prefix.size(); ++i)
    {
        if (std::toupper(static_cast<unsigned char>(text[i])) !=
            std::toupper(static_cast<unsigned char>(prefix[i])))
        {
            return false;
        }
    }
    return true;
}

bool parse_double(const std::string& text, double& value)
{
    const std::string t = trim(text);
    if (t.empty())
    {
        return false;
    }
    const char* begin = t.data();
    const char* end = t.data() + t.size();
    if (*begin == '+')
    {
        ++begin;
    }
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    return ec == std::errc() && ptr == end && std::isfinite(value);
}

Result<ParsedCrs> parse_enu(const std::string& text, const std::string& where)
{
    const std::string body = text.substr(4);
    const std::size_t comma = body.find(',');
    ParsedCrs crs;
    crs.text = text;
    crs.enu = true;
    if (comma == std::string::npos || !parse_double(body.substr(0, comma), crs.enu_lat_deg) ||
        !parse_double(body.substr(comma + 1), crs.enu_lon_deg))
    {
        return Status::error(Errc::parse_error,
                             where + ": bad ENU frame '" + text + "' (expected ENU:lat,lon)");
    }
    if (std::abs(crs.enu_lat_deg) > 90.0 || std::abs(crs.enu_lon_deg) > 180.0)
    {
        return Status::error(Errc::parse_error,
                             where + ": ENU tangent point out of range in '" + text + "'");
    }
    return crs;
}

// OpenDroneMap writes "WGS84 UTM <zone><N|S>" in coords.txt.
bool odm_utm_to_epsg(const std::string& text, int& epsg)
{
    char hemisphere = 0;
    int zone = 0;
    if (std::sscanf(text.c_str(), "WGS84 UTM %d%c", &zone, &hemisphere) != 2 || zone < 1 ||
        zone > 60)
    {
        return false;
    }
    hemisphere = static_cast<char>(std::toupper(static_cast<unsigned char>(hemisphere)));
    if (hemisphere != 'N' && hemisphere != 'S')
    {
        return false;
    }
    epsg = (hemisphere == 'N' ? 32600 : 32700) + zone;
    return true;
}

bool looks_like_wkt(const std::string& text)
{
    static const char* const kKeywords[] = {
        "PROJCS",  "GEOGCS",  "GEOCCS",   "COMPD_CS",    "VERT_CS", "LOCAL_CS", "PROJCRS",
        "GEOGCRS", "GEODCRS", "BOUNDCRS", "COMPOUNDCRS", "VERTCRS", "ENGCRS",   "BASEGEOGCRS"};
    return std::any_of(std::begin(kKeywords), std::end(kKeywords),
                       [&](const char* keyword) { return starts_with_nocase(text, keyword); });
}

}  // namespace

std::string trim(const std::string& text)
{
    const auto is_blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    std::size_t begin = 0;
    std::size_t end = text.size();
    while (begin < end && is_blank(text[begin]))
    {
        ++begin;
    }
    while (end > begin && is_blank(text[end - 1]))
    {
        --end;
    }
    return text.substr(begin, end - begin);
}

Result<ParsedCrs> parse_mesh_crs(const std::string& raw, const std::string& where)
{
    const std::string text = trim(raw);
    if (text.empty())
    {
        return Status::error(Errc::parse_error, where + ": empty CRS");
    }
    if (starts_with_nocase(text, "ENU:"))
    {
        return parse_enu(text, where);
    }
    ensure_gdal_registered();
    GdalErrorScope errors;
    auto srs = std::make_unique<OGRSpatialReference>();
    OGRErr err = OGRERR_FAILURE;
    int odm_epsg = 0;
    if (odm_utm_to_epsg(text, odm_epsg))
    {
        err = srs->importFromEPSG(odm_epsg);
    }
    else if (text.front() == '+')
    {
        err = srs->importFromProj4(text.c_str());
    }
    else if (looks_like_wkt(text))
    {
        err = srs->importFromWkt(text.c_str());
    }
    else
    {
        // EPSG codes, compound "EPSG:h+v", URNs. No network or file look-ups from a sidecar.
        const char* const options[] = {"ALLOW_NETWORK_ACCESS=NO", "ALLOW_FILE_ACCESS=NO", nullptr};
        err = srs->SetFromUserInput(text.c_str(), options);
    }
    if (err != OGRERR_NONE)
    {
        return Status::error(Errc::parse_error,
                             where + ": unknown or unreadable CRS '" +
                                 (text.size() > 80 ? text.substr(0, 80) + "..." : text) + "'" +
                                 errors.suffix());
    }
    srs->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    if (srs->IsGeographic() != 0)
    {
        return Status::error(Errc::bad_params,
                             where + ": CRS '" + text +
                                 "' is geographic (degrees); mesh coordinates need a projected "
                                 "CRS in metres or an ENU frame");
    }
    if (srs->IsGeocentric() != 0)
    {
        return Status::error(Errc::bad_params, where + ": CRS '" + text +
                                                   "' is geocentric; use a projected CRS or ENU");
    }
    if (srs->IsProjected() != 0 && std::abs(srs->GetLinearUnits() - 1.0) > 1e-9)
    {
        return Status::error(Errc::bad_params, where + ": CRS '" + text +
                                                   "' is not in metres; mesh coordinates must be");
    }
    ParsedCrs crs;
    crs.text = text;
    crs.srs = std::move(srs);
    return crs;
}

bool same_crs(const ParsedCrs& a, const ParsedCrs& b)
{
    if (a.enu || b.enu)
    {
        return a.enu && b.enu && std::abs(a.enu_lat_deg - b.enu_lat_deg) < 1e-9 &&
               std::abs(a.enu_lon_deg - b.enu_lon_deg) < 1e-9;
    }
    GdalErrorScope errors;
    return a.srs->IsSame(b.srs.get()) != 0;
}

int epsg_code(const OGRSpatialReference& srs)
{
    GdalErrorScope errors;
    const char* name = srs.GetAuthorityName(nullptr);
    const char* code = srs.GetAuthorityCode(nullptr);
    if (name != nullptr && code != nullptr && EQUAL(name, "EPSG"))
    {
        return std::atoi(code);
    }
    OGRSpatialReference copy(srs);
    if (copy.AutoIdentifyEPSG() == OGRERR_NONE)
    {
        name = copy.GetAuthorityName(nullptr);
        code = copy.GetAuthorityCode(nullptr);
        if (name != nullptr && code != nullptr && EQUAL(name, "EPSG"))
        {
            return std::atoi(code);
        }
    }
    return 0;
}

OGRSpatialReference horizontal_crs(const OGRSpatialReference& srs)
{
    GdalErrorScope errors;
    OGRSpatialReference horizontal(srs);
    if (horizontal.IsCompound() != 0)
    {
        const char* key = horizontal.IsProjected() != 0 ? "PROJCS" : "GEOGCS";
        const char* name = horizontal.GetAuthorityName(key);
        const char* code = horizontal.GetAuthorityCode(key);
        OGRSpatialReference by_code;
        if (name != nullptr && code != nullptr && EQUAL(name, "EPSG") &&
            by_code.importFromEPSG(std::atoi(code)) == OGRERR_NONE)
        {
            horizontal = by_code;
        }
        else
        {
            horizontal.StripVertical();
        }
    }
    horizontal.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    return horizontal;
}

OGRSpatialReference wgs84_crs()
{
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    return wgs84;
}

std::string to_wkt(const OGRSpatialReference& srs)
{
    GdalErrorScope errors;
    char* wkt = nullptr;
    const char* const options[] = {"FORMAT=WKT2_2019", "MULTILINE=NO", nullptr};
    if (srs.exportToWkt(&wkt, options) != OGRERR_NONE || wkt == nullptr)
    {
        CPLFree(wkt);
        return {};
    }
    std::string text(wkt);
    CPLFree(wkt);
    return text;
}

}  // namespace citylod::tiler::detail
