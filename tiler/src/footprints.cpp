#include "detail/footprints.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>

#include <GeographicLib/LocalCartesian.hpp>
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogrsf_frmts.h>

#include "detail/crs.h"
#include "detail/gdal_util.h"

namespace citylod::tiler::detail
{
namespace
{

namespace fs = std::filesystem;

struct DatasetCloser
{
    void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};

using GeometryPtr = std::unique_ptr<OGRGeometry>;
using ToExport = std::function<bool(double& x, double& y)>;

bool is_polygonal(OGRwkbGeometryType type)
{
    const OGRwkbGeometryType flat = wkbFlatten(type);
    return flat == wkbPolygon || flat == wkbMultiPolygon || flat == wkbCurvePolygon ||
           flat == wkbMultiSurface || flat == wkbUnknown;
}

// The polygons inside any geometry (MakeValid may return a collection with lines and points).
void collect_polygons(const OGRGeometry* geometry, std::vector<const OGRPolygon*>& out)
{
    if (geometry == nullptr || geometry->IsEmpty())
    {
        return;
    }
    const OGRwkbGeometryType type = wkbFlatten(geometry->getGeometryType());
    if (type == wkbPolygon)
    {
        out.push_back(geometry->toPolygon());
    }
    else if (type == wkbMultiPolygon || type == wkbGeometryCollection)
    {
        for (const OGRGeometry* part : *geometry->toGeometryCollection())
        {
            collect_polygons(part, out);
        }
    }
}

std::vector<Ring> rings_of(const OGRGeometry* geometry)
{
    std::vector<const OGRPolygon*> polygons;
    collect_polygons(geometry, polygons);
    std::vector<Ring> rings;
    for (const OGRPolygon* polygon : polygons)
    {
        for (const OGRLinearRing* ring : *polygon)
        {
            Ring out;
            const int n = ring->getNumPoints();
            for (int k = 0; k < n; ++k)
            {
                const Point2 p{ring->getX(k), ring->getY(k)};
                if (out.points.empty() || out.points.back() != p)
                {
                    out.points.push_back(p);
                }
            }
            if (out.points.size() > 1 && out.points.front() == out.points.back())
            {
                out.points.pop_back();
            }
            if (out.points.size() >= 3)
            {
                rings.push_back(std::move(out));
            }
        }
    }
    return rings;
}

// Applies \p to_export to every point of the (polygonal) geometry; false when one fails.
bool transform_points(OGRGeometry* geometry, const ToExport& to_export)
{
    const OGRwkbGeometryType type = wkbFlatten(geometry->getGeometryType());
    if (type == wkbPolygon)
    {
        for (OGRLinearRing* ring : *geometry->toPolygon())
        {
            for (int k = 0; k < ring->getNumPoints(); ++k)
            {
                double x = ring->getX(k);
                double y = ring->getY(k);
                if (!to_export(x, y))
                {
                    return false;
                }
                ring->setPoint(k, x, y);
            }
        }
        return true;
    }
    if (type == wkbMultiPolygon || type == wkbGeometryCollection)
    {
        for (OGRGeometry* part : *geometry->toGeometryCollection())
        {
            if (!transform_points(part, to_export))
            {
                return false;
            }
        }
        return true;
    }
    return false;
}

struct Frame
{
    std::unique_ptr<OGRCoordinateTransformation> transform;
    std::unique_ptr<GeographicLib::LocalCartesian> enu;
    std::array<double, 3> origin{};

    bool apply(double& x, double& y) const
    {
        if (transform && transform->Transform(1, &x, &y) == 0)
        {
            return false;
        }
        if (enu)
        {
            // After the transform x, y are WGS84 longitude and latitude.
            double east = 0.0;
            double north = 0.0;
            double up = 0.0;
            enu->Forward(y, x, 0.0, east, north, up);
            x = east;
            y = north;
        }
        x -= origin[0];
        y -= origin[1];
        return std::isfinite(x) && std::isfinite(y);
    }
};

Result<Frame> make_frame(const fs::path& file, const OGRSpatialReference* source,
                         const GeoReference& georef, std::vector<std::string>& warnings)
{
    Frame frame;
    frame.origin = georef.origin;
    if (georef.local)
    {
        if (source != nullptr)
        {
            warnings.push_back(file.string() +
                               ": the input has no georeference; the footprints' coordinates are "
                               "used as they are");
        }
        return frame;
    }
    if (source == nullptr)
    {
        warnings.push_back(file.string() +
                           ": footprints have no CRS; taken to be in the mesh's CRS");
        return frame;
    }
    const OGRSpatialReference from = horizontal_crs(*source);
    OGRSpatialReference to;
    GdalErrorScope errors;
    if (georef.enu)
    {
        to = wgs84_crs();
        frame.enu = std::make_unique<GeographicLib::LocalCartesian>(georef.enu_lat_deg,
                                                                    georef.enu_lon_deg, 0.0);
    }
    else
    {
        Result<ParsedCrs> crs = parse_mesh_crs(georef.crs, georef.source.string());
        if (!crs)
        {
            return crs.status;
        }
        to = horizontal_crs(*crs->srs);
    }
    if (from.IsSame(&to) != 0)
    {
        return frame;  // no transform (an ENU frame still maps longitude, latitude to metres)
    }
    frame.transform.reset(OGRCreateCoordinateTransformation(&from, &to));
    if (!frame.transform)
    {
        return Status::error(Errc::bad_params, file.string() +
                                                   ": no transformation from the footprints' CRS "
                                                   "to the mesh's" +
                                                   errors.suffix());
    }
    return frame;
}

OGRLayer* polygon_layer(GDALDataset& dataset)
{
    for (int k = 0; k < dataset.GetLayerCount(); ++k)
    {
        OGRLayer* layer = dataset.GetLayer(k);
        if (layer != nullptr && is_polygonal(layer->GetGeomType()))
        {
            return layer;
        }
    }
    return nullptr;
}

}  // namespace

Result<FootprintSet> read_footprints(const fs::path& file, const std::string& id_field,
                                     double margin_m, const GeoReference& georef)
{
    std::error_code ec;
    if (!fs::exists(file, ec))
    {
        return Status::error(Errc::io_error, file.string() + ": footprint file not found");
    }
    ensure_gdal_registered();
    GdalErrorScope errors;
    std::unique_ptr<GDALDataset, DatasetCloser> dataset(GDALDataset::FromHandle(GDALOpenEx(
        file.string().c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    if (!dataset)
    {
        return Status::error(Errc::io_error, file.string() +
                                                 ": cannot read footprints (not a vector format "
                                                 "GDAL reads)" +
                                                 errors.suffix());
    }
    OGRLayer* layer = polygon_layer(*dataset);
    if (layer == nullptr)
    {
        return Status::error(Errc::parse_error, file.string() + ": no polygon layer");
    }
    FootprintSet set;
    Result<Frame> frame = make_frame(file, layer->GetSpatialRef(), georef, set.warnings);
    if (!frame)
    {
        return frame.status;
    }
    OGRFeatureDefn* definition = layer->GetLayerDefn();
    int id_index = -1;
    if (!id_field.empty())
    {
        id_index = definition->GetFieldIndex(id_field.c_str());
        if (id_index < 0)
        {
            std::string names;
            for (int k = 0; k < definition->GetFieldCount(); ++k)
            {
                names +=
                    (k == 0 ? "" : ", ") + std::string(definition->GetFieldDefn(k)->GetNameRef());
            }
            return Status::error(Errc::bad_params, file.string() + ": no field '" + id_field +
                                                       "' (fields: " + names + ")");
        }
    }
    std::map<std::string, GIntBig> seen;
    layer->ResetReading();
    for (auto& feature : *layer)
    {
        const GIntBig fid = feature->GetFID();
        std::string id = id_index >= 0 ? std::string(feature->GetFieldAsString(id_index))
                                       : std::to_string(static_cast<long long>(fid));
        const std::string label = "feature " + std::to_string(static_cast<long long>(fid)) +
                                  (id_index >= 0 ? " (id " + id + ")" : std::string());
        if (id.empty())
        {
            set.warnings.push_back(file.string() + ": " + label + ": empty id, skipped");
            continue;
        }
        const OGRGeometry* raw = feature->GetGeometryRef();
        if (raw == nullptr || raw->IsEmpty())
        {
            set.warnings.push_back(file.string() + ": " + label + ": no geometry, skipped");
            continue;
        }
        GeometryPtr geometry(OGRGeometryFactory::forceToMultiPolygon(raw->clone()));
        if (!geometry || wkbFlatten(geometry->getGeometryType()) != wkbMultiPolygon)
        {
            set.warnings.push_back(file.string() + ": " + label + ": not a polygon, skipped");
            continue;
        }
        geometry->flattenTo2D();
        if (!transform_points(geometry.get(),
                              [&](double& x, double& y) { return frame->apply(x, y); }))
        {
            return Status::error(Errc::bad_params, file.string() + ": " + label +
                                                       ": cannot transform to the mesh's CRS" +
                                                       errors.suffix());
        }
        if (geometry->IsValid() == 0)
        {
            GeometryPtr valid(geometry->MakeValid());
            std::vector<const OGRPolygon*> polygons;
            collect_polygons(valid.get(), polygons);
            if (polygons.empty())
            {
                set.warnings.push_back(file.string() + ": " + label +
                                       ": invalid polygon that cannot be made valid, skipped");
                continue;
            }
            auto multi = std::make_unique<OGRMultiPolygon>();
            for (const OGRPolygon* polygon : polygons)
            {
                multi->addGeometry(polygon);
            }
            geometry = std::move(multi);
            set.warnings.push_back(file.string() + ": " + label +
                                   ": invalid polygon (self-intersecting or badly nested rings) "
                                   "made valid");
        }
        if (const auto [it, inserted] = seen.emplace(id, fid); !inserted)
        {
            return Status::error(Errc::parse_error,
                                 file.string() + ": duplicate footprint id '" + id +
                                     "' (features " +
                                     std::to_string(static_cast<long long>(it->second)) + " and " +
                                     std::to_string(static_cast<long long>(fid)) + ")");
        }
        Footprint footprint;
        footprint.id = id;
        footprint.rings = rings_of(geometry.get());
        if (footprint.rings.empty())
        {
            set.warnings.push_back(file.string() + ": " + label + ": empty polygon, skipped");
            continue;
        }
        OGRPoint inside;
        if (geometry->toMultiPolygon()->PointOnSurface(&inside) != OGRERR_NONE)
        {
            OGREnvelope envelope;
            geometry->getEnvelope(&envelope);
            inside.setX(0.5 * (envelope.MinX + envelope.MaxX));
            inside.setY(0.5 * (envelope.MinY + envelope.MaxY));
        }
        footprint.reference = {inside.getX(), inside.getY()};
        if (margin_m > 0.0)
        {
            GeometryPtr buffered(geometry->Buffer(margin_m, 8));
            footprint.buffer_rings = rings_of(buffered.get());
        }
        for (int k = 0; k < definition->GetFieldCount(); ++k)
        {
            if (feature->IsFieldSetAndNotNull(k) != 0)
            {
                footprint.attributes.emplace_back(definition->GetFieldDefn(k)->GetNameRef(),
                                                  feature->GetFieldAsString(k));
            }
        }
        set.footprints.push_back(std::move(footprint));
    }
    std::sort(set.footprints.begin(), set.footprints.end(),
              [](const Footprint& a, const Footprint& b) { return a.id < b.id; });
    return set;
}

std::vector<Cell> footprint_cells(const std::vector<Footprint>& footprints)
{
    std::vector<Cell> cells;
    for (std::size_t i = 0; i < footprints.size(); ++i)
    {
        cells.push_back(Cell{static_cast<std::int32_t>(i), 0, footprints[i].rings, {}});
    }
    for (std::size_t i = 0; i < footprints.size(); ++i)
    {
        if (!footprints[i].buffer_rings.empty())
        {
            cells.push_back(Cell{static_cast<std::int32_t>(i), 1, footprints[i].buffer_rings, {}});
        }
    }
    return cells;
}

}  // namespace citylod::tiler::detail
