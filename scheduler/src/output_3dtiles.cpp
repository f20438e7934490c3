#include "citylod/scheduler/output_3dtiles.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <system_error>
#include <unordered_set>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "detail/output_glb.h"

namespace citylod::scheduler
{
namespace
{

using OrderedJson = nlohmann::ordered_json;
using Point3 = std::array<double, 3>;

struct Box
{
    Point3 low{INFINITY, INFINITY, INFINITY};
    Point3 high{-INFINITY, -INFINITY, -INFINITY};

    void add(const Point3& p)
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            low[axis] = std::min(low[axis], p[axis]);
            high[axis] = std::max(high[axis], p[axis]);
        }
    }
    void add(const Box& other)
    {
        add(other.low);
        add(other.high);
    }
    [[nodiscard]] double diagonal() const
    {
        double sum = 0.0;
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            sum += (high[axis] - low[axis]) * (high[axis] - low[axis]);
        }
        return std::sqrt(sum);
    }
    // 3D Tiles box: centre and three half-axes. A flat side gets a half-axis of 5 mm so the box
    // never degenerates (viewers invert it).
    [[nodiscard]] OrderedJson json() const
    {
        OrderedJson box = OrderedJson::array();
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            box.push_back(0.5 * (low[axis] + high[axis]));
        }
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            for (std::size_t k = 0; k < 3; ++k)
            {
                box.push_back(k == axis ? std::max(0.5 * (high[axis] - low[axis]), 0.005) : 0.0);
            }
        }
        return OrderedJson{{"box", std::move(box)}};
    }
};

Point3 crs_point(const tiler::GeoReference& georef, const Mesh& mesh, VertexHandle v)
{
    const Vec3d origin = mesh_origin(mesh);
    const Vec3d& p = mesh.point(v);
    return {georef.origin[0] + origin[0] + p[0], georef.origin[1] + origin[1] + p[1],
            georef.origin[2] + origin[2] + p[2]};
}

// CRS -> east-north-up of the tileset origin: exact per point through WGS84 when georeferenced
// (so grid convergence, scale factor and the Earth's curvature are all accounted for), else a
// plain shift of the CRS axes.
class EnuFrame
{
public:
    EnuFrame(const ToWgs84& to_wgs84, const Point3& origin_crs)
        : to_wgs84_(to_wgs84), origin_crs_(origin_crs)
    {
    }

    [[nodiscard]] Status init(Tiles3dReport& report)
    {
        report.origin_crs = origin_crs_;
        if (!to_wgs84_)
        {
            return Status::success();
        }
        Point3 geo{};
        if (!to_wgs84_(origin_crs_, geo) || !valid_geographic(geo))
        {
            return Status::error(
                Errc::invalid_geometry,
                "the tileset origin (" + format(origin_crs_) + ") cannot be converted to WGS84");
        }
        report.origin_wgs84 = geo;
        local_.Reset(geo[1], geo[0], geo[2]);
        std::vector<double> rotation(9);
        double x = 0.0;
        double y = 0.0;
        double z = 0.0;
        GeographicLib::Geocentric::WGS84().Forward(geo[1], geo[0], geo[2], x, y, z, rotation);
        // rotation is row-major ENU -> ECEF: its columns are the east, north and up axes.
        auto& m = report.root_transform;
        for (std::size_t column = 0; column < 3; ++column)
        {
            for (std::size_t row = 0; row < 3; ++row)
            {
                m[column * 4 + row] = rotation[row * 3 + column];
            }
            m[column * 4 + 3] = 0.0;
        }
        m[12] = x;
        m[13] = y;
        m[14] = z;
        m[15] = 1.0;
        return Status::success();
    }

    [[nodiscard]] bool to_enu(const Point3& crs, Point3& enu) const
    {
        if (!to_wgs84_)
        {
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                enu[axis] = crs[axis] - origin_crs_[axis];
            }
            return true;
        }
        Point3 geo{};
        if (!to_wgs84_(crs, geo) || !valid_geographic(geo))
        {
            return false;
        }
        local_.Forward(geo[1], geo[0], geo[2], enu[0], enu[1], enu[2]);
        return true;
    }

    static std::string format(const Point3& p)
    {
        return std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]);
    }

private:
    static bool valid_geographic(const Point3& geo)
    {
        return std::isfinite(geo[0]) && std::isfinite(geo[1]) && std::isfinite(geo[2]) &&
               std::abs(geo[1]) <= 90.0 && std::abs(geo[0]) <= 540.0;
    }

    const ToWgs84& to_wgs84_;
    Point3 origin_crs_;
    GeographicLib::LocalCartesian local_;
};

std::string safe_name(const std::string& id)
{
    std::string name;
    for (const char c : id)
    {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                          (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
        name.push_back(keep ? c : '_');
    }
    if (name.empty() || name.front() == '.')
    {
        name.insert(name.begin(), '_');
    }
    return name;
}

// The centre of the buildings' box at their lowest point, from the kept bounds (every building
// loaded once, one at a time); also checks every building before the first file is written.
Result<Point3> default_origin(const BuildingSource& buildings, const tiler::GeoReference& georef)
{
    Box box;
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        Result<std::vector<LodBounds>> bounds = buildings.bounds(b);
        if (!bounds)
        {
            return bounds.status;
        }
        for (const LodBounds& lod : *bounds)
        {
            for (const Vec3d& corner : {lod.box.min, lod.box.max})
            {
                box.add(Point3{georef.origin[0] + lod.origin[0] + corner[0],
                               georef.origin[1] + lod.origin[1] + corner[1],
                               georef.origin[2] + lod.origin[2] + corner[2]});
            }
        }
    }
    return Point3{std::round(0.5 * (box.low[0] + box.high[0])),
                  std::round(0.5 * (box.low[1] + box.high[1])), std::round(box.low[2])};
}

// geometricError of each LOD tile (finest first): its measured Hausdorff distance to the input,
// made non-increasing from coarse to fine so a child never claims more error than its parent.
std::vector<double> lod_errors(const BuildingOutput& building)
{
    std::vector<double> errors(building.lods.size());
    double running = 0.0;
    for (std::size_t k = 0; k < building.lods.size(); ++k)
    {
        const LodError& e = building.lods[k].error;
        const double measured = e.hausdorff_m > 0.0 ? e.hausdorff_m : e.rms_m;
        running = std::max(running, std::isfinite(measured) ? measured : 0.0);
        errors[k] = running;
    }
    return errors;
}

OrderedJson matrix_json(const std::array<double, 16>& m)
{
    return OrderedJson(m);
}

class FileCleanup
{
public:
    explicit FileCleanup(std::filesystem::path dir) : dir_(std::move(dir)) {}
    ~FileCleanup()
    {
        if (armed_)
        {
            for (const std::string& file : files_)
            {
                std::error_code ignored;
                std::filesystem::remove(dir_ / file, ignored);
            }
        }
    }
    FileCleanup(const FileCleanup&) = delete;
    FileCleanup& operator=(const FileCleanup&) = delete;

    void add(const std::string& file) { files_.push_back(file); }
    void keep() { armed_ = false; }

private:
    std::filesystem::path dir_;
    std::vector<std::string> files_;
    bool armed_ = true;
};

}  // namespace

Result<Tiles3dReport> write_3dtiles(const std::filesystem::path& dir,
                                    std::span<const BuildingOutput> buildings,
                                    const tiler::GeoReference& georef,
                                    const Tiles3dOptions& options)
{
    const SpanBuildingSource source(buildings);
    return write_3dtiles(dir, source, georef, options);
}

Result<Tiles3dReport> write_3dtiles(const std::filesystem::path& dir,
                                    const BuildingSource& buildings,
                                    const tiler::GeoReference& georef,
                                    const Tiles3dOptions& options)
{
    if (buildings.size() == 0)
    {
        return Status::error(Errc::bad_params, dir.string() + ": no building to write as 3D Tiles");
    }
    Status status = detail::check_ids(buildings);
    if (!status.ok())
    {
        return status;
    }
    status = detail::check_surface_params(options.glb.surfaces);
    if (!status.ok())
    {
        return status;
    }
    if (options.origin)
    {
        for (const double c : *options.origin)
        {
            if (!std::isfinite(c))
            {
                return Status::error(Errc::bad_params, "3D Tiles origin must be finite");
            }
        }
    }
    // Always: the bounds pass also checks every building before the folder is touched.
    const Result<Point3> bounds_origin = default_origin(buildings, georef);
    if (!bounds_origin)
    {
        return bounds_origin.status;
    }
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    if (error)
    {
        return Status::error(Errc::io_error,
                             dir.string() + ": cannot create the folder: " + error.message());
    }

    Tiles3dReport report;
    EnuFrame frame(options.to_wgs84, options.origin ? *options.origin : *bounds_origin);
    status = frame.init(report);
    if (!status.ok())
    {
        return status;
    }

    FileCleanup cleanup(dir);
    std::unordered_set<std::string> names;
    OrderedJson children = OrderedJson::array();
    Box city;
    double root_error = 0.0;
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        // One building's meshes at a time; the tile tree keeps only its boxes and names.
        const Result<std::shared_ptr<const BuildingOutput>> loaded = buildings.load(b);
        if (!loaded)
        {
            return loaded.status;
        }
        const BuildingOutput& building = **loaded;
        status = detail::check_building(building);
        if (!status.ok())
        {
            return status;
        }
        std::string base = safe_name(building.id);
        if (!names.insert(base).second)
        {
            base += "_" + std::to_string(b);
            names.insert(base);
        }
        // The building's frame: ENU of the tileset, shifted to its finest LOD's mesh origin, so
        // the glTF floats stay small.
        const Mesh& reference = *building.lods.front().mesh;
        const Vec3d reference_origin = mesh_origin(reference);
        const Point3 anchor_crs{georef.origin[0] + reference_origin[0],
                                georef.origin[1] + reference_origin[1],
                                georef.origin[2] + reference_origin[2]};
        Point3 anchor{};
        if (!frame.to_enu(anchor_crs, anchor))
        {
            return Status::error(Errc::invalid_geometry, "building '" + building.id +
                                                             "': its origin (" +
                                                             EnuFrame::format(anchor_crs) +
                                                             ") cannot be converted to WGS84");
        }
        const std::vector<double> errors = lod_errors(building);
        Box building_box;
        std::vector<std::string> files(building.lods.size());
        for (std::size_t k = 0; k < building.lods.size(); ++k)
        {
            const LodOutput& lod = building.lods[k];
            const Mesh& mesh = *lod.mesh;
            const detail::SurfaceSet surfaces = detail::build_surfaces(
                lod, detail::local_ground_z(building, lod, georef.origin[2]), options.glb.surfaces);
            bool converted = true;
            const detail::GlbMesh glb = detail::make_glb_mesh(
                mesh, surfaces, building.id + " LOD " + std::to_string(k),
                [&](VertexHandle v)
                {
                    Point3 enu{};
                    if (!frame.to_enu(crs_point(georef, mesh, v), enu))
                    {
                        converted = false;
                    }
                    const Point3 local{enu[0] - anchor[0], enu[1] - anchor[1], enu[2] - anchor[2]};
                    building_box.add(local);
                    return Point3{local[0], local[2], -local[1]};  // ENU (Z up) -> glTF (Y up)
                });
            if (!converted)
            {
                return Status::error(Errc::invalid_geometry,
                                     "building '" + building.id + "' LOD " + std::to_string(k) +
                                         ": a vertex cannot be converted to WGS84");
            }
            files[k] = base + "_lod" + std::to_string(k) + ".glb";
            const Result<std::string> bytes = detail::encode_glb(glb, options.glb);
            if (!bytes)
            {
                return bytes.status;
            }
            status = write_file_atomic(dir / files[k], *bytes);
            if (!status.ok())
            {
                return status;
            }
            cleanup.add(files[k]);
            report.files.push_back(files[k]);
            ++report.tiles;
        }

        // Chain coarse -> fine: the coarsest LOD is the building's top tile, each tile's single
        // child is the next finer LOD (REPLACE).
        OrderedJson tile;
        for (std::size_t k = 0; k < building.lods.size(); ++k)
        {
            OrderedJson next;
            next["boundingVolume"] = building_box.json();
            next["geometricError"] = errors[k];
            next["refine"] = "REPLACE";
            next["content"] = {{"uri", files[k]}};
            if (k > 0)
            {
                next["children"] = OrderedJson::array({std::move(tile)});
            }
            tile = std::move(next);
        }
        std::array<double, 16> translation{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        translation[12] = anchor[0];
        translation[13] = anchor[1];
        translation[14] = anchor[2];
        OrderedJson top;
        top["transform"] = matrix_json(translation);
        for (auto& [key, value] : tile.items())
        {
            top[key] = std::move(value);
        }
        top["extras"] = {{"id", building.id}};
        children.push_back(std::move(top));

        Box placed;
        placed.low = {building_box.low[0] + anchor[0], building_box.low[1] + anchor[1],
                      building_box.low[2] + anchor[2]};
        placed.high = {building_box.high[0] + anchor[0], building_box.high[1] + anchor[1],
                       building_box.high[2] + anchor[2]};
        city.add(placed);
        // Not drawing a building at all errs by its whole size: the only error taken from a box.
        root_error = std::max({root_error, building_box.diagonal(), errors.back()});
    }

    OrderedJson root;
    const bool georeferenced = static_cast<bool>(options.to_wgs84);
    if (georeferenced)
    {
        root["transform"] = matrix_json(report.root_transform);
    }
    root["boundingVolume"] = city.json();
    root["geometricError"] = root_error;
    root["refine"] = "REPLACE";
    root["children"] = std::move(children);

    OrderedJson tileset;
    tileset["asset"] = {{"version", "1.1"}, {"generator", "citylod"}};
    if (georeferenced)
    {
        tileset["extras"] = {{"origin_wgs84", report.origin_wgs84},
                             {"origin_crs", report.origin_crs}};
    }
    else
    {
        tileset["extras"] = {{"origin_crs", report.origin_crs}};
    }
    if (!georef.crs.empty())
    {
        tileset["extras"]["crs"] = georef.crs;
    }
    tileset["geometricError"] = root_error;
    tileset["root"] = std::move(root);
    status = write_file_atomic(dir / "tileset.json",
                               tileset.dump(1, ' ', false, OrderedJson::error_handler_t::replace));
    if (!status.ok())
    {
        return status;
    }
    cleanup.keep();
    report.files.push_back("tileset.json");
    return report;
}

}  // namespace citylod::scheduler
