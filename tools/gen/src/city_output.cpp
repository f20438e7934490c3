#include "city_output.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <memory>
#include <mutex>

#include <cpl_conv.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

namespace citylod::gen::detail
{
namespace
{

void append_number(std::string& out, double value, int decimals)
{
    if (value == 0.0)
    {
        value = 0.0;  // never "-0"
    }
    char buffer[64];
    const auto result = decimals < 0 ? std::to_chars(buffer, buffer + sizeof(buffer), value,
                                                     std::chars_format::general, 17)
                                     : std::to_chars(buffer, buffer + sizeof(buffer), value,
                                                     std::chars_format::fixed, decimals);
    out.append(buffer, result.ptr);
}

void register_gdal()
{
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
}

struct DatasetCloser
{
    void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};

}  // namespace

std::string obj_text(const std::vector<Vec3d>& points,
                     const std::vector<std::array<std::uint32_t, 3>>& faces, int decimals,
                     const std::string& comment)
{
    std::string out;
    out.reserve(points.size() * 48 + faces.size() * 24 + comment.size() + 16);
    if (!comment.empty())
    {
        out += "# " + comment + "\n";
    }
    for (const Vec3d& p : points)
    {
        out += "v ";
        append_number(out, p[0], decimals);
        out += ' ';
        append_number(out, p[1], decimals);
        out += ' ';
        append_number(out, p[2], decimals);
        out += '\n';
    }
    char buffer[32];
    for (const auto& f : faces)
    {
        out += 'f';
        for (const std::uint32_t v : f)
        {
            out += ' ';
            const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v + 1);
            out.append(buffer, result.ptr);
        }
        out += '\n';
    }
    return out;
}

std::string metadata_xml(const std::string& crs, const std::array<double, 3>& origin)
{
    std::string text =
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
        "<ModelMetadata version=\"1\">\n"
        "\t<!--Spatial Reference System-->\n"
        "\t<SRS>" +
        crs +
        "</SRS>\n"
        "\t<!--Origin in Spatial Reference System-->\n"
        "\t<SRSOrigin>";
    for (std::size_t k = 0; k < 3; ++k)
    {
        if (k > 0)
        {
            text += ',';
        }
        append_number(text, origin[k], -1);
    }
    text +=
        "</SRSOrigin>\n"
        "\t<Texture>\n"
        "\t\t<ColorSource>Visible</ColorSource>\n"
        "\t</Texture>\n"
        "</ModelMetadata>\n";
    return text;
}

std::string horizontal_crs(const std::string& crs, std::string& error)
{
    register_gdal();
    OGRSpatialReference srs;
    if (srs.SetFromUserInput(crs.c_str()) != OGRERR_NONE)
    {
        error = "cannot read CRS '" + crs + "'";
        return {};
    }
    if (srs.IsCompound())
    {
        srs.StripVertical();
    }
    const char* authority = srs.GetAuthorityName(nullptr);
    const char* code = srs.GetAuthorityCode(nullptr);
    if (authority != nullptr && code != nullptr && std::string(authority) == "EPSG")
    {
        return std::string("EPSG:") + code;
    }
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    std::string text = wkt != nullptr ? wkt : "";
    CPLFree(wkt);
    return text;
}

Result<std::string> footprint_file(const std::vector<CityBuildingTruth>& buildings,
                                   const std::string& export_crs, const std::string& target_crs,
                                   const std::string& driver_name,
                                   const std::filesystem::path& path)
{
    register_gdal();
    const std::string where = path.string();
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name.c_str());
    if (driver == nullptr)
    {
        return Status::error(Errc::io_error, where + ": GDAL has no " + driver_name + " driver");
    }
    OGRSpatialReference source;
    OGRSpatialReference target;
    std::string error;
    const std::string horizontal = horizontal_crs(export_crs, error);
    if (horizontal.empty() || source.SetFromUserInput(horizontal.c_str()) != OGRERR_NONE ||
        target.SetFromUserInput(target_crs.c_str()) != OGRERR_NONE)
    {
        return Status::error(Errc::bad_params, where + ": cannot read CRS '" + export_crs +
                                                   "' or '" + target_crs + "'");
    }
    source.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> transform;
    if (!source.IsSame(&target))
    {
        transform.reset(OGRCreateCoordinateTransformation(&source, &target));
        if (!transform)
        {
            return Status::error(Errc::bad_params, where + ": no transformation from " +
                                                       horizontal + " to " + target_crs);
        }
    }

    // Written in GDAL's in-memory file system, so that the bytes join the export's batch of
    // files (all or nothing) and nothing partial ever reaches the folder; a name of its own per
    // call, with the extension the GeoPackage driver wants.
    static std::atomic<unsigned long> calls{0};
    const std::string temporary =
        "/vsimem/citylod_gen_footprints_" + std::to_string(++calls) + path.extension().string();
    // A fixed timestamp in the GeoPackage tables keeps the file byte-identical between runs.
    CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", "2000-01-01T00:00:00.000Z");
    Status status = Status::success();
    {
        std::unique_ptr<GDALDataset, DatasetCloser> dataset(
            driver->Create(temporary.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
        if (!dataset)
        {
            CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", nullptr);
            const std::string reason = CPLGetLastErrorMsg();
            VSIUnlink(temporary.c_str());  // whatever the driver left before it gave up
            return Status::error(Errc::io_error, where + ": cannot create (" + reason + ")");
        }
        bool multi = false;
        for (const auto& b : buildings)
        {
            multi = multi || b.footprint.size() > 1;
        }
        // GeoPackage names its feature id column "fid" by default, which real attribute sets
        // (3DBAG) also use: the id column gets a name of its own.
        const char* options[] = {"FID=gpkg_fid", nullptr};
        OGRLayer* layer =
            dataset->CreateLayer("footprints", &target, multi ? wkbMultiPolygon : wkbPolygon,
                                 driver_name == "GPKG" ? const_cast<char**>(options) : nullptr);
        std::vector<std::string> fields{"id"};
        for (const auto& b : buildings)
        {
            for (const auto& [name, value] : b.attributes)
            {
                if (std::find(fields.begin(), fields.end(), name) == fields.end())
                {
                    fields.push_back(name);
                }
            }
        }
        for (const std::string& name : fields)
        {
            OGRFieldDefn field(name.c_str(), name == "height_m" ? OFTReal : OFTString);
            if (layer == nullptr || layer->CreateField(&field) != OGRERR_NONE)
            {
                status = Status::error(Errc::io_error, where + ": cannot create field " + name);
                break;
            }
        }
        for (std::size_t b = 0; status.ok() && b < buildings.size(); ++b)
        {
            const CityBuildingTruth& building = buildings[b];
            OGRFeature feature(layer->GetLayerDefn());
            feature.SetField("id", building.id.c_str());
            for (const auto& [name, value] : building.attributes)
            {
                feature.SetField(name.c_str(), value.c_str());
            }
            OGRMultiPolygon parts;
            for (const auto& ring_points : building.footprint)
            {
                OGRLinearRing ring;
                for (const auto& p : ring_points)
                {
                    ring.addPoint(p[0], p[1]);
                }
                ring.closeRings();
                OGRPolygon polygon;
                polygon.addRing(&ring);
                parts.addGeometry(&polygon);
            }
            if (transform && parts.transform(transform.get()) != OGRERR_NONE)
            {
                status = Status::error(Errc::io_error,
                                       where + ": cannot reproject footprint " + building.id);
                break;
            }
            if (multi)
            {
                feature.SetGeometry(&parts);
            }
            else
            {
                feature.SetGeometry(parts.getGeometryRef(0));
            }
            if (layer->CreateFeature(&feature) != OGRERR_NONE)
            {
                status = Status::error(Errc::io_error,
                                       where + ": cannot write footprint " + building.id);
            }
        }
    }
    CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", nullptr);
    vsi_l_offset length = 0;
    GByte* data = VSIGetMemFileBuffer(temporary.c_str(), &length, TRUE);
    if (!status.ok())
    {
        VSIFree(data);
        return status;
    }
    if (data == nullptr)
    {
        return Status::error(Errc::io_error, where + ": GDAL wrote no file");
    }
    std::string bytes(reinterpret_cast<const char*>(data), static_cast<std::size_t>(length));
    VSIFree(data);
    return bytes;
}

}  // namespace citylod::gen::detail
