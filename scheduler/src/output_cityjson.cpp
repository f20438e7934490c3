#include "citylod/scheduler/output_cityjson.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/tiler/in_order.h"

#include "detail/output_surfaces.h"
#include "detail/text_stream.h"

namespace citylod::scheduler
{
namespace
{

using OrderedJson = nlohmann::ordered_json;
using IntVertex = std::array<std::int64_t, 3>;

struct IntVertexHash
{
    std::size_t operator()(const IntVertex& v) const noexcept
    {
        std::uint64_t h = 1469598103934665603ULL;
        for (const std::int64_t c : v)
        {
            h ^= static_cast<std::uint64_t>(c);
            h *= 1099511628211ULL;
        }
        return static_cast<std::size_t>(h);
    }
};

// Integer vertices and their index, in order of first use.
class VertexPool
{
public:
    std::uint32_t index(const IntVertex& v)
    {
        const auto [it, inserted] = index_.try_emplace(v, static_cast<std::uint32_t>(list_.size()));
        if (inserted)
        {
            list_.push_back(v);
        }
        return it->second;
    }
    [[nodiscard]] const std::vector<IntVertex>& list() const { return list_; }

private:
    std::unordered_map<IntVertex, std::uint32_t, IntVertexHash> index_;
    std::vector<IntVertex> list_;
};

constexpr std::array<const char*, 20> kLods = {"0",   "1",   "2",   "3",   "0.0", "0.1", "0.2",
                                               "0.3", "1.0", "1.1", "1.2", "1.3", "2.0", "2.1",
                                               "2.2", "2.3", "3.0", "3.1", "3.2", "3.3"};

std::vector<CityJsonLod> effective_lods(const CityJsonOptions& options)
{
    if (options.lods.empty())
    {
        return {CityJsonLod{}};
    }
    return options.lods;
}

Status check_options(const CityJsonOptions& options)
{
    if (!(options.scale_m > 0.0) || !std::isfinite(options.scale_m))
    {
        return Status::error(Errc::bad_params, "cityjson scale must be finite and > 0, got " +
                                                   std::to_string(options.scale_m));
    }
    for (const CityJsonLod& lod : effective_lods(options))
    {
        if (std::find(kLods.begin(), kLods.end(), lod.label) == kLods.end())
        {
            return Status::error(Errc::bad_params,
                                 "cityjson lod '" + lod.label +
                                     "' is not a CityJSON LoD (0..3 or 0.0..3.3, e.g. 2.2)");
        }
    }
    if (options.translate)
    {
        for (const double t : *options.translate)
        {
            if (!std::isfinite(t))
            {
                return Status::error(Errc::bad_params, "cityjson translate must be finite");
            }
        }
    }
    return detail::check_surface_params(options.surfaces);
}

std::string dump(const OrderedJson& json)
{
    return json.dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
}

OrderedJson header_json(const tiler::GeoReference& georef, const CityJsonTransform& transform,
                        const CityJsonOptions& options, const std::array<double, 6>* extent)
{
    OrderedJson header;
    header["type"] = "CityJSON";
    header["version"] = "2.0";
    header["transform"] = {{"scale", transform.scale}, {"translate", transform.translate}};
    OrderedJson metadata = OrderedJson::object();
    const std::string crs = reference_system_uri(georef);
    if (!crs.empty())
    {
        metadata["referenceSystem"] = crs;
    }
    if (extent != nullptr)
    {
        metadata["geographicalExtent"] = *extent;
    }
    if (!options.title.empty())
    {
        metadata["title"] = options.title;
    }
    if (!metadata.empty())
    {
        header["metadata"] = std::move(metadata);
    }
    header["CityObjects"] = OrderedJson::object();
    header["vertices"] = OrderedJson::array();
    return header;
}

struct Feature
{
    OrderedJson object;  // the CityObject
    std::vector<IntVertex> vertices;
};

Result<Feature> build_feature(const BuildingOutput& building, const tiler::GeoReference& georef,
                              const CityJsonTransform& transform, const CityJsonOptions& options,
                              CityJsonReport& report)
{
    Feature feature;
    VertexPool pool;
    OrderedJson geometries = OrderedJson::array();
    for (const CityJsonLod& wanted : effective_lods(options))
    {
        const auto count = static_cast<int>(building.lods.size());
        const int index = wanted.index < 0 ? count + wanted.index : wanted.index;
        if (index < 0 || index >= count)
        {
            return Status::error(Errc::bad_params, "building '" + building.id + "' has no LOD " +
                                                       std::to_string(wanted.index) + " (it has " +
                                                       std::to_string(count) + ")");
        }
        const LodOutput& lod = building.lods[static_cast<std::size_t>(index)];
        const std::string what = "building '" + building.id + "' LOD " + std::to_string(index);
        Status status = detail::check_lod(lod, what);
        if (!status.ok())
        {
            return status;
        }
        const Mesh& mesh = *lod.mesh;
        const detail::SurfaceSet surfaces = detail::build_surfaces(
            lod, detail::local_ground_z(building, lod, georef.origin[2]), options.surfaces);

        // Mesh vertex -> integer vertex index, quantised on the CRS grid of the transform.
        const Vec3d origin = mesh_origin(mesh);
        std::vector<std::uint32_t> vertex_index(mesh.n_vertices());
        for (const auto vertex : mesh.vertices())
        {
            IntVertex q{};
            for (int axis = 0; axis < 3; ++axis)
            {
                const double offset = (georef.origin[static_cast<std::size_t>(axis)] -
                                       transform.translate[static_cast<std::size_t>(axis)]) +
                                      origin[axis] + mesh.point(vertex)[axis];
                const double steps =
                    std::round(offset / transform.scale[static_cast<std::size_t>(axis)]);
                if (!(std::abs(steps) < 9.0e15))
                {
                    return Status::error(Errc::invalid_geometry,
                                         what +
                                             ": a vertex is too far from the transform's "
                                             "translate to be written as an integer");
                }
                q[static_cast<std::size_t>(axis)] = static_cast<std::int64_t>(steps);
            }
            vertex_index[static_cast<std::size_t>(vertex.idx())] = pool.index(q);
        }

        OrderedJson boundaries = OrderedJson::array();
        OrderedJson values = OrderedJson::array();
        OrderedJson surface_types = OrderedJson::array();
        std::array<int, 4> surface_slot{-1, -1, -1, -1};
        for (const detail::OutputPolygon& polygon : surfaces.polygons)
        {
            OrderedJson rings = OrderedJson::array();
            bool outer_lost = false;
            for (std::size_t r = 0; r < polygon.rings.size(); ++r)
            {
                std::vector<std::uint32_t> ring;
                for (const std::uint32_t v : polygon.rings[r])
                {
                    const std::uint32_t q = vertex_index[v];
                    if (ring.empty() || ring.back() != q)
                    {
                        ring.push_back(q);
                    }
                }
                while (ring.size() > 1 && ring.front() == ring.back())
                {
                    ring.pop_back();
                }
                if (ring.size() < 3)
                {
                    if (r == 0)
                    {
                        outer_lost = true;
                        break;
                    }
                    continue;
                }
                rings.push_back(ring);
            }
            if (outer_lost)
            {
                report.degenerate_faces_dropped += polygon.triangles;
                continue;
            }
            const auto type = static_cast<std::size_t>(polygon.surface);
            if (surface_slot[type] < 0)
            {
                surface_slot[type] = static_cast<int>(surface_types.size());
                surface_types.push_back({{"type", to_cityjson_type(polygon.surface)}});
            }
            values.push_back(surface_slot[type]);
            ++report.polygons;
            if (polygon.triangles > 1)
            {
                ++report.merged_polygons;
            }
            if (rings.size() > 1)
            {
                ++report.polygons_with_holes;
            }
            boundaries.push_back(std::move(rings));
        }
        report.regions_split += surfaces.regions_split;
        if (boundaries.empty())
        {
            return Status::error(Errc::invalid_geometry,
                                 what + ": no surface is left after quantisation to " +
                                     std::to_string(transform.scale[0]) + " m");
        }
        OrderedJson geometry;
        const bool solid = options.solids && surfaces.closed;
        geometry["type"] = solid ? "Solid" : "MultiSurface";
        geometry["lod"] = wanted.label;
        if (solid)
        {
            geometry["boundaries"] = OrderedJson::array({std::move(boundaries)});
            geometry["semantics"] = {{"surfaces", std::move(surface_types)},
                                     {"values", OrderedJson::array({std::move(values)})}};
            ++report.solids;
        }
        else
        {
            geometry["boundaries"] = std::move(boundaries);
            geometry["semantics"] = {{"surfaces", std::move(surface_types)},
                                     {"values", std::move(values)}};
            ++report.multi_surfaces;
        }
        ++report.geometries;
        geometries.push_back(std::move(geometry));
    }
    feature.object["type"] = "Building";
    if (!building.attributes.empty())
    {
        OrderedJson attributes = OrderedJson::object();
        for (const auto& [name, value] : building.attributes)
        {
            attributes[name] = value;
        }
        feature.object["attributes"] = std::move(attributes);
    }
    feature.object["geometry"] = std::move(geometries);
    feature.vertices = pool.list();
    ++report.buildings;
    return feature;
}

OrderedJson feature_json(const std::string& id, Feature feature)
{
    OrderedJson line;
    line["type"] = "CityJSONFeature";
    line["id"] = id;
    line["CityObjects"] = OrderedJson::object();
    line["CityObjects"][id] = std::move(feature.object);
    line["vertices"] = std::move(feature.vertices);
    return line;
}

// The translate's default needs every building's box first: from the kept bounds (each building
// loaded once, for every writer), never from the meshes of the whole city at once.
Result<CityJsonTransform> make_transform(const BuildingSource& buildings,
                                         const tiler::GeoReference& georef,
                                         const CityJsonOptions& options)
{
    CityJsonTransform transform;
    transform.scale = {options.scale_m, options.scale_m, options.scale_m};
    if (options.translate)
    {
        transform.translate = *options.translate;
        return transform;
    }
    std::array<double, 3> low{std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity()};
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        Result<std::vector<LodBounds>> bounds = buildings.bounds(b);
        if (!bounds)
        {
            return bounds.status;
        }
        for (const LodBounds& lod : *bounds)
        {
            if (lod.box.empty())
            {
                continue;
            }
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                const int a = static_cast<int>(axis);
                low[axis] =
                    std::min(low[axis], georef.origin[axis] + lod.origin[a] + lod.box.min[a]);
            }
        }
    }
    for (std::size_t axis = 0; axis < 3; ++axis)
    {
        transform.translate[axis] = std::isfinite(low[axis]) ? std::floor(low[axis]) : 0.0;
    }
    return transform;
}

// metadata.geographicalExtent as the merge computes it from the shared vertices, known before the
// first feature is written: build_feature quantises every vertex of a written LOD, and rounding
// (c + p) / scale is monotonic in p, so the extreme integer vertices are those of the LOD's box
// corners, computed here with build_feature's exact expression. Empty: no vertex at all.
Result<std::optional<std::array<double, 6>>> cityjson_extent(const BuildingSource& buildings,
                                                             const tiler::GeoReference& georef,
                                                             const CityJsonTransform& transform,
                                                             const CityJsonOptions& options)
{
    std::optional<std::array<double, 6>> extent;
    for (std::size_t b = 0; b < buildings.size(); ++b)
    {
        Result<std::vector<LodBounds>> bounds = buildings.bounds(b);
        if (!bounds)
        {
            return bounds.status;
        }
        const auto count = static_cast<int>(bounds->size());
        for (const CityJsonLod& wanted : effective_lods(options))
        {
            const int index = wanted.index < 0 ? count + wanted.index : wanted.index;
            if (index < 0 || index >= count)
            {
                continue;  // build_feature names the missing LOD
            }
            const LodBounds& lod = (*bounds)[static_cast<std::size_t>(index)];
            if (lod.box.empty())
            {
                continue;
            }
            std::array<double, 6> box{};
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                const int a = static_cast<int>(axis);
                for (const bool high : {false, true})
                {
                    const double offset = (georef.origin[axis] - transform.translate[axis]) +
                                          lod.origin[a] + (high ? lod.box.max[a] : lod.box.min[a]);
                    const double steps = std::round(offset / transform.scale[axis]);
                    // The merge converts its integers back to double: exact below 2^53.
                    box[axis + (high ? 3 : 0)] =
                        transform.translate[axis] +
                        transform.scale[axis] * static_cast<double>(static_cast<std::int64_t>(
                                                    std::abs(steps) < 9.0e15 ? steps : 0.0));
                }
            }
            if (!extent)
            {
                extent = box;
                continue;
            }
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                (*extent)[axis] = std::min((*extent)[axis], box[axis]);
                (*extent)[axis + 3] = std::max((*extent)[axis + 3], box[axis + 3]);
            }
        }
    }
    return extent;
}

void remap_indices(OrderedJson& node, const std::vector<std::uint32_t>& map)
{
    if (node.is_array())
    {
        for (OrderedJson& child : node)
        {
            remap_indices(child, map);
        }
    }
    else if (node.is_number_integer())
    {
        node = map[node.get<std::size_t>()];
    }
}

// Features (vertices local to each) into one CityJSON object with shared vertices, as text:
// nlohmann's ordered objects look keys up linearly, which would make a city of n buildings cost
// n^2, and text can go to the file feature by feature.
class FeatureMerger
{
public:
    //! Remaps \p feature's vertices into the shared ones and appends its CityObjects to \p objects
    //! ("id":{...}, comma-separated across calls).
    [[nodiscard]] Status add(OrderedJson& feature, const std::string& where, std::string& objects)
    {
        if (!feature.is_object() || feature.value("type", "") != "CityJSONFeature" ||
            !feature.contains("CityObjects") || !feature["CityObjects"].is_object() ||
            !feature.contains("vertices") || !feature["vertices"].is_array())
        {
            return Status::error(Errc::parse_error,
                                 where + ": not a CityJSONFeature with CityObjects and vertices");
        }
        std::vector<std::uint32_t> map;
        map.reserve(feature["vertices"].size());
        for (const OrderedJson& vertex : feature["vertices"])
        {
            if (!vertex.is_array() || vertex.size() != 3 || !vertex[0].is_number_integer() ||
                !vertex[1].is_number_integer() || !vertex[2].is_number_integer())
            {
                return Status::error(Errc::parse_error, where + ": a vertex is not 3 integers");
            }
            map.push_back(
                pool_.index(IntVertex{vertex[0].get<std::int64_t>(), vertex[1].get<std::int64_t>(),
                                      vertex[2].get<std::int64_t>()}));
        }
        for (auto& [id, object] : feature["CityObjects"].items())
        {
            if (!ids_.insert(id).second)
            {
                return Status::error(Errc::parse_error,
                                     where + ": CityObject '" + id + "' appears twice");
            }
            if (object.contains("geometry"))
            {
                for (OrderedJson& geometry : object["geometry"])
                {
                    if (!geometry.contains("boundaries"))
                    {
                        continue;
                    }
                    const std::size_t count = map.size();
                    bool in_range = true;
                    const auto check = [&](const auto& self, const OrderedJson& node) -> void
                    {
                        if (node.is_array())
                        {
                            for (const OrderedJson& child : node)
                            {
                                self(self, child);
                            }
                        }
                        else if (!node.is_number_unsigned() || node.get<std::size_t>() >= count)
                        {
                            in_range = false;
                        }
                    };
                    check(check, geometry["boundaries"]);
                    if (!in_range)
                    {
                        return Status::error(Errc::parse_error,
                                             where + ": a vertex index is out of range");
                    }
                    remap_indices(geometry["boundaries"], map);
                }
            }
            if (!first_object_)
            {
                objects.push_back(',');
            }
            first_object_ = false;
            objects += dump(OrderedJson(id));
            objects.push_back(':');
            objects += dump(object);
        }
        return Status::success();
    }

    [[nodiscard]] const std::vector<IntVertex>& vertices() const { return pool_.list(); }

private:
    VertexPool pool_;
    std::unordered_set<std::string> ids_;
    bool first_object_ = true;
};

// The text up to the first CityObject: \p header without its CityObjects and vertices, with the
// extent when there is one.
std::string cityjson_head_text(OrderedJson header, const std::array<double, 6>* extent)
{
    OrderedJson head = OrderedJson::object();
    for (auto& [key, value] : header.items())
    {
        if (key == "CityObjects" || key == "vertices")
        {
            continue;
        }
        head[key] = std::move(value);
    }
    if (extent != nullptr)
    {
        head["metadata"]["geographicalExtent"] = *extent;
    }
    std::string text = dump(head);
    text.pop_back();  // the closing brace: CityObjects and vertices follow
    text += ",\"CityObjects\":{";
    return text;
}

constexpr const char* kCityJsonVerticesOpen = "},\"vertices\":[";
constexpr const char* kCityJsonClose = "]}";

// Vertices [first, last) of the shared list, each preceded by a comma but the very first.
void append_vertex_text(std::string& text, const std::vector<IntVertex>& vertices,
                        std::size_t first, std::size_t last)
{
    for (std::size_t i = first; i < last; ++i)
    {
        const IntVertex& v = vertices[i];
        if (i > 0)
        {
            text.push_back(',');
        }
        text += '[' + std::to_string(v[0]) + ',' + std::to_string(v[1]) + ',' +
                std::to_string(v[2]) + ']';
    }
}

// Merges features made with one transform (the lines of write_cityjson_from_features): their
// extent is known only once every vertex is in.
Result<std::string> merge_features(OrderedJson header, std::vector<OrderedJson> features)
{
    FeatureMerger merger;
    std::string objects;
    for (std::size_t f = 0; f < features.size(); ++f)
    {
        if (Status added =
                merger.add(features[f], "feature line " + std::to_string(f + 2), objects);
            !added)
        {
            return added;
        }
    }
    const std::vector<IntVertex>& vertices = merger.vertices();
    std::array<double, 6> extent{};
    const auto& scale = header["transform"]["scale"];
    const auto& translate = header["transform"]["translate"];
    for (std::size_t i = 0; i < vertices.size(); ++i)
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            const double value = translate[axis].get<double>() +
                                 scale[axis].get<double>() * static_cast<double>(vertices[i][axis]);
            if (i == 0 || value < extent[axis])
            {
                extent[axis] = value;
            }
            if (i == 0 || value > extent[axis + 3])
            {
                extent[axis + 3] = value;
            }
        }
    }
    std::string text = cityjson_head_text(std::move(header), vertices.empty() ? nullptr : &extent);
    text += objects;
    text += kCityJsonVerticesOpen;
    append_vertex_text(text, vertices, 0, vertices.size());
    text += kCityJsonClose;
    return text;
}

Result<OrderedJson> parse_line(std::string_view text, const std::string& where)
{
    OrderedJson json = OrderedJson::parse(text, nullptr, false);
    if (json.is_discarded())
    {
        return Status::error(Errc::parse_error, where + ": not valid JSON");
    }
    return json;
}

// One building of \p buildings loaded, checked and encoded as a CityJSONFeature object.
Result<OrderedJson> load_feature(const BuildingSource& buildings, std::size_t index,
                                 const tiler::GeoReference& georef,
                                 const CityJsonTransform& transform, const CityJsonOptions& options,
                                 CityJsonReport& report)
{
    Result<std::shared_ptr<const BuildingOutput>> building = buildings.load(index);
    if (!building)
    {
        return building.status;
    }
    if (Status checked = detail::check_building(**building); !checked)
    {
        return checked;
    }
    Result<Feature> feature = build_feature(**building, georef, transform, options, report);
    if (!feature.ok())
    {
        return feature.status;
    }
    return feature_json((*building)->id, std::move(*feature));
}

// The counts of one building's feature added to the writer's; vertices are the writer's to count
// (distinct ones, once the features share them).
void add_feature_counts(CityJsonReport& into, const CityJsonReport& from)
{
    into.buildings += from.buildings;
    into.geometries += from.geometries;
    into.solids += from.solids;
    into.multi_surfaces += from.multi_surfaces;
    into.polygons += from.polygons;
    into.merged_polygons += from.merged_polygons;
    into.polygons_with_holes += from.polygons_with_holes;
    into.regions_split += from.regions_split;
    into.degenerate_faces_dropped += from.degenerate_faces_dropped;
}

struct LoadedFeature
{
    OrderedJson feature;
    CityJsonReport counts;
};

// Loading and encoding a building is most of a city file's time and depends on that building
// alone: done on the run's threads, handed to \p take in building order (the file's order).
Status for_each_feature(const BuildingSource& buildings, const tiler::GeoReference& georef,
                        const CityJsonTransform& transform, const CityJsonOptions& options,
                        CityJsonReport& report,
                        const std::function<Status(std::size_t, OrderedJson&)>& take)
{
    // Two per thread: a thread that finishes a building finds the next one made.
    return tiler::make_in_parallel_take_in_order<Result<LoadedFeature>>(
        buildings.size(), 2,
        [&](std::size_t b) -> Result<LoadedFeature>
        {
            LoadedFeature loaded;
            Result<OrderedJson> feature =
                load_feature(buildings, b, georef, transform, options, loaded.counts);
            if (!feature)
            {
                return feature.status;
            }
            loaded.feature = std::move(*feature);
            return loaded;
        },
        [&](std::size_t b, Result<LoadedFeature>&& loaded) -> Status
        {
            if (!loaded)
            {
                return loaded.status;
            }
            add_feature_counts(report, loaded->counts);
            return take(b, loaded->feature);
        });
}

// Options, ids and every building's bounds, before the first byte is written.
Result<CityJsonTransform> checked_transform(const BuildingSource& buildings,
                                            const tiler::GeoReference& georef,
                                            const CityJsonOptions& options)
{
    Status status = check_options(options);
    if (!status.ok())
    {
        return status;
    }
    status = detail::check_ids(buildings);
    if (!status.ok())
    {
        return status;
    }
    return make_transform(buildings, georef, options);
}

}  // namespace

std::string reference_system_uri(const tiler::GeoReference& georef)
{
    if (georef.local || georef.epsg <= 0)
    {
        return {};
    }
    return "https://www.opengis.net/def/crs/EPSG/0/" + std::to_string(georef.epsg);
}

Result<std::string> encode_cityjson_feature(const BuildingOutput& building,
                                            const tiler::GeoReference& georef,
                                            const CityJsonTransform& transform,
                                            const CityJsonOptions& options, CityJsonReport* report)
{
    Status status = check_options(options);
    if (!status.ok())
    {
        return status;
    }
    if (building.id.empty())
    {
        return Status::error(Errc::bad_params, "a building has an empty id");
    }
    CityJsonReport local;
    Result<Feature> feature = build_feature(building, georef, transform, options, local);
    if (!feature.ok())
    {
        return feature.status;
    }
    if (report != nullptr)
    {
        add_feature_counts(*report, local);
        report->vertices += feature->vertices.size();
    }
    return dump(feature_json(building.id, std::move(*feature)));
}

std::string encode_cityjson_seq_header(const tiler::GeoReference& georef,
                                       const CityJsonTransform& transform,
                                       const CityJsonOptions& options)
{
    return dump(header_json(georef, transform, options, nullptr));
}

Status write_cityjson_seq_lines(const std::filesystem::path& path, std::string_view header,
                                std::span<const std::string> features)
{
    std::string text;
    std::size_t size = header.size() + 1;
    for (const std::string& line : features)
    {
        size += line.size() + 1;
    }
    text.reserve(size);
    text.append(header);
    text.push_back('\n');
    for (const std::string& line : features)
    {
        text.append(line);
        text.push_back('\n');
    }
    return write_file_atomic(path, text);
}

Status write_cityjson_from_features(const std::filesystem::path& path, std::string_view header,
                                    std::span<const std::string> features)
{
    const std::string name = path.string();
    Result<OrderedJson> parsed_header = parse_line(header, name + ": header");
    if (!parsed_header.ok())
    {
        return parsed_header.status;
    }
    if (!parsed_header->is_object() || parsed_header->value("type", "") != "CityJSON" ||
        !parsed_header->contains("transform"))
    {
        return Status::error(Errc::parse_error,
                             name + ": header: not a CityJSON object with a transform");
    }
    std::vector<OrderedJson> parsed;
    parsed.reserve(features.size());
    for (std::size_t f = 0; f < features.size(); ++f)
    {
        Result<OrderedJson> line =
            parse_line(features[f], name + ": feature line " + std::to_string(f + 2));
        if (!line.ok())
        {
            return line.status;
        }
        parsed.push_back(std::move(*line));
    }
    Result<std::string> merged = merge_features(std::move(*parsed_header), std::move(parsed));
    if (!merged.ok())
    {
        return Status::error(merged.status.code, name + ": " + merged.status.detail);
    }
    return write_file_atomic(path, *merged);
}

Result<CityJsonReport> write_cityjson(const std::filesystem::path& path,
                                      std::span<const BuildingOutput> buildings,
                                      const tiler::GeoReference& georef,
                                      const CityJsonOptions& options)
{
    const SpanBuildingSource source(buildings);
    return write_cityjson(path, source, georef, options);
}

Result<CityJsonReport> write_cityjson(const std::filesystem::path& path,
                                      const BuildingSource& buildings,
                                      const tiler::GeoReference& georef,
                                      const CityJsonOptions& options)
{
    Result<CityJsonTransform> transform = checked_transform(buildings, georef, options);
    if (!transform)
    {
        return transform.status;
    }
    Result<std::optional<std::array<double, 6>>> extent =
        cityjson_extent(buildings, georef, *transform, options);
    if (!extent)
    {
        return extent.status;
    }
    detail::StreamedTextFile file(path);
    Status status = file.open();
    if (!status.ok())
    {
        return status;
    }
    status = file.append(cityjson_head_text(header_json(georef, *transform, options, nullptr),
                                            *extent ? &**extent : nullptr));
    CityJsonReport report;
    FeatureMerger merger;
    std::string objects;
    if (status.ok())
    {
        status = for_each_feature(buildings, georef, *transform, options, report,
                                  [&](std::size_t b, OrderedJson& feature)
                                  {
                                      objects.clear();
                                      Status merged = merger.add(
                                          feature, "building '" + buildings.id(b) + "'", objects);
                                      return merged.ok() ? file.append(objects) : merged;
                                  });
    }
    if (!status.ok())
    {
        return status;
    }
    const std::vector<IntVertex>& vertices = merger.vertices();
    std::string text = kCityJsonVerticesOpen;
    // In pieces: the text of every vertex at once would be the one city-sized string left.
    constexpr std::size_t kVerticesPerPiece = 1 << 16;
    for (std::size_t first = 0; first < vertices.size() && status.ok(); first += kVerticesPerPiece)
    {
        append_vertex_text(text, vertices, first,
                           std::min(vertices.size(), first + kVerticesPerPiece));
        status = file.append(text);
        text.clear();
    }
    if (status.ok())
    {
        status = file.append(text + kCityJsonClose);
    }
    if (status.ok())
    {
        status = file.commit();
    }
    if (!status.ok())
    {
        return status;
    }
    report.vertices = vertices.size();
    return report;
}

Result<CityJsonReport> write_cityjson_seq(const std::filesystem::path& path,
                                          std::span<const BuildingOutput> buildings,
                                          const tiler::GeoReference& georef,
                                          const CityJsonOptions& options)
{
    const SpanBuildingSource source(buildings);
    return write_cityjson_seq(path, source, georef, options);
}

Result<CityJsonReport> write_cityjson_seq(const std::filesystem::path& path,
                                          const BuildingSource& buildings,
                                          const tiler::GeoReference& georef,
                                          const CityJsonOptions& options)
{
    Result<CityJsonTransform> transform = checked_transform(buildings, georef, options);
    if (!transform)
    {
        return transform.status;
    }
    detail::StreamedTextFile file(path);
    Status status = file.open();
    if (status.ok())
    {
        status = file.append(encode_cityjson_seq_header(georef, *transform, options) + "\n");
    }
    CityJsonReport report;
    if (status.ok())
    {
        status = for_each_feature(buildings, georef, *transform, options, report,
                                  [&](std::size_t, OrderedJson& feature)
                                  {
                                      report.vertices += feature["vertices"].size();
                                      return file.append(dump(feature) + "\n");
                                  });
    }
    if (status.ok())
    {
        status = file.commit();
    }
    if (!status.ok())
    {
        return status;
    }
    return report;
}

}  // namespace citylod::scheduler
