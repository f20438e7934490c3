#include "detail/run_config_codec.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "detail/simplify_codec.h"

namespace citylod::config::detail
{
namespace
{

std::string non_negative(const double& value)
{
    return value >= 0.0 ? "" : "must be >= 0";
}

Codec<std::uint64_t> seed_codec()
{
    const Codec<std::size_t> base = count();
    return {[base](const Json& value, const std::string& path)
            { return static_cast<std::uint64_t>(base.read(value, path)); },
            [](const std::uint64_t& value, bool) { return OrderedJson(value); }};
}

Codec<std::filesystem::path> file_path()
{
    const Codec<std::string> base = text();
    return {[base](const Json& value, const std::string& path)
            { return std::filesystem::path(base.read(value, path)); },
            [](const std::filesystem::path& value, bool)
            { return OrderedJson(value.generic_string()); }};
}

template <class T>
Codec<std::optional<T>> nullable(Codec<T> inner)
{
    return {[inner](const Json& value, const std::string& path) -> std::optional<T>
            {
                if (value.is_null())
                {
                    return std::nullopt;
                }
                return inner.read(value, path);
            },
            [inner](const std::optional<T>& value, bool comments)
            { return value ? inner.write(*value, comments) : OrderedJson(); }};
}

template <std::size_t N>
Codec<std::array<double, N>> numbers(Check<std::array<double, N>> check = {})
{
    return {[check](const Json& value, const std::string& path)
            {
                if (!value.is_array() || value.size() != N)
                {
                    fail(path, "expected an array of " + std::to_string(N) + " numbers, got " +
                                   (value.is_array() ? std::to_string(value.size()) + " values"
                                                     : type_name(value)));
                }
                std::array<double, N> result{};
                for (std::size_t i = 0; i < N; ++i)
                {
                    result[i] = number().read(value[i], child_path(path, i));
                }
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [](const std::array<double, N>& value, bool)
            {
                OrderedJson array = OrderedJson::array();
                for (double v : value)
                {
                    array.push_back(v);
                }
                return array;
            }};
}

template <class T>
Codec<std::vector<T>> list(Codec<T> item, std::type_identity_t<Check<std::vector<T>>> check = {})
{
    return {[item, check](const Json& value, const std::string& path)
            {
                if (!value.is_array())
                {
                    fail(path, "expected an array, got " + type_name(value));
                }
                std::vector<T> result;
                for (std::size_t i = 0; i < value.size(); ++i)
                {
                    result.push_back(item.read(value[i], child_path(path, i)));
                }
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [item](const std::vector<T>& value, bool comments)
            {
                OrderedJson array = OrderedJson::array();
                for (const T& v : value)
                {
                    array.push_back(item.write(v, comments));
                }
                return array;
            }};
}

ObjectCodec<InputConfig> input_codec()
{
    ObjectCodec<InputConfig> c;
    c.field("path", &InputConfig::path, file_path(),
            "a mesh file (OBJ, PLY, OFF, STL) or the folder of a tiled export, relative to this "
            "file");
    return c;
}

ObjectCodec<GeoreferenceConfig> georeference_codec()
{
    ObjectCodec<GeoreferenceConfig> c;
    c.field("crs", &GeoreferenceConfig::crs, text(),
            "EPSG:nnnn, a WKT or ENU:lat,lon; empty = from the input's sidecar files")
        .field("origin", &GeoreferenceConfig::origin, nullable(numbers<3>()),
               "[x, y, z] offset of the input coordinates in the CRS; null = from the sidecars")
        .field("allow_local", &GeoreferenceConfig::allow_local, boolean(),
               "accept an input without georeference (no WGS84 boxes in the manifest)");
    return c;
}

ObjectCodec<SplitConfig> split_codec()
{
    ObjectCodec<SplitConfig> c;
    c.field("strategy", &SplitConfig::strategy,
            enumeration<SplitStrategy>({{SplitStrategy::components, "components"},
                                        {SplitStrategy::footprints, "footprints"}}),
            "components (connected parts after seam welding) or footprints (2D polygons)")
        .field("footprints", &SplitConfig::footprints, file_path(),
               "GeoPackage, Shapefile, GeoJSON or FlatGeobuf of the building footprints")
        .field("id_field", &SplitConfig::id_field, text(),
               "footprint attribute holding the building id; empty = the feature id")
        .field("margin_m", &SplitConfig::margin_m, number(non_negative),
               "buffer of each footprint before clipping, metres; 0 = cut at the outline "
               "(walls on it are split by their noise)")
        .field("weld_tolerance_m", &SplitConfig::weld_tolerance_m, number(non_negative),
               "seam welding distance, metres; 0 = derived from the data")
        .field("min_component_area_m2", &SplitConfig::min_component_area_m2, number(non_negative),
               "smaller components are clutter, m2; 0 = derived")
        .field("keep_small_components", &SplitConfig::keep_small_components, boolean(),
               "keep the clutter in the tile remainders instead of dropping it")
        .field("split_ground", &SplitConfig::split_ground, boolean(),
               "cut the terrain off by height above ground (components)");
    return c;
}

ObjectCodec<OutputConfig> output_codec()
{
    ObjectCodec<OutputConfig> c;
    c.field("folder", &OutputConfig::folder, file_path(),
            "output folder, relative to this file; manifest.json goes there")
        .field("formats", &OutputConfig::formats,
               list(enumeration<OutputFormat>({{OutputFormat::obj, "obj"},
                                               {OutputFormat::ply, "ply"},
                                               {OutputFormat::glb, "glb"},
                                               {OutputFormat::cityjson, "cityjson"},
                                               {OutputFormat::cityjsonseq, "cityjsonseq"},
                                               {OutputFormat::tiles3d, "3dtiles"}}),
                    [](const std::vector<OutputFormat>& formats) -> std::string
                    {
                        if (formats.empty())
                        {
                            return "must list at least one format";
                        }
                        for (std::size_t i = 0; i < formats.size(); ++i)
                        {
                            if (std::count(formats.begin(), formats.end(), formats[i]) > 1)
                            {
                                return std::string("lists '") + to_string(formats[i]) + "' twice";
                            }
                        }
                        // The manifest names one mesh file per building and LOD.
                        if (std::none_of(formats.begin(), formats.end(), is_mesh_format))
                        {
                            return "must list a mesh format (obj, ply or glb)";
                        }
                        return "";
                    }),
               "outputs: meshes per building and LOD (obj, ply, glb; the first is the "
               "manifest's file) and city files (cityjson, cityjsonseq, 3dtiles)")
        .field("ply_binary", &OutputConfig::ply_binary, boolean(),
               "PLY: binary little endian with double coordinates, else ASCII")
        .field("glb_compression", &OutputConfig::glb_compression,
               enumeration<GlbCompression>({{GlbCompression::none, "none"},
                                            {GlbCompression::quantize, "quantize"},
                                            {GlbCompression::meshopt, "meshopt"}}),
               "every .glb: none (float positions), quantize (KHR_mesh_quantization) or meshopt "
               "(quantize plus EXT_meshopt_compression)")
        .field("tiles", &OutputConfig::tiles, boolean(),
               "reassemble each input tile: its buildings' LODs plus its simplified terrain")
        .field("city_mesh", &OutputConfig::city_mesh, boolean(),
               "also one merged mesh per LOD for the whole run (city/lodK.obj, .ply), in the "
               "first tile's frame; needs tiles and obj or ply");
    return c;
}

ObjectCodec<LimitsConfig> limits_codec()
{
    ObjectCodec<LimitsConfig> c;
    c.field("building_seconds", &LimitsConfig::building_seconds, number(non_negative),
            "wall-clock limit per building, checked between stages; 0 = none")
        .field("building_memory_mb", &LimitsConfig::building_memory_mb, number(non_negative),
               "estimated memory limit per building (from its face count), MB; 0 = none");
    return c;
}

ObjectCodec<SelectConfig> select_codec()
{
    ObjectCodec<SelectConfig> c;
    c.field("tiles", &SelectConfig::tiles,
            list(text([](const std::string& name)
                      { return name.empty() ? "must not be empty" : ""; })),
            "build only the buildings these tiles own; empty = every tile")
        .field("bbox", &SelectConfig::bbox,
               nullable(numbers<4>(
                   [](const std::array<double, 4>& box) -> std::string
                   {
                       return box[0] < box[2] && box[1] < box[3]
                                  ? ""
                                  : "must be [minx, miny, maxx, maxy] with min < max";
                   })),
               "[minx, miny, maxx, maxy] in the run CRS: only buildings whose reference point is "
               "inside; null = everywhere");
    return c;
}

ObjectCodec<ErrorParams> metrics_codec()
{
    ObjectCodec<ErrorParams> c;
    c.field("samples", &ErrorParams::samples, count(),
            "area-uniform samples on each surface; 0 = max(min_samples, faces of the surface)")
        .field("min_samples", &ErrorParams::min_samples, count(),
               "floor of the automatic sample count (the core's default for evaluations: 200000)")
        .field("seed", &ErrorParams::seed, seed_codec(), "seed of the sample positions");
    c.validate(
        [](const ErrorParams& params, const std::string& path)
        {
            if (Status status = validate(params); !status)
            {
                std::string detail = status.detail;
                const std::string prefix = "error params: ";
                if (detail.rfind(prefix, 0) == 0)
                {
                    detail.erase(0, prefix.size());
                }
                fail(path, detail);
            }
        });
    return c;
}

ObjectCodec<RunConfig> make_run_config_codec()
{
    ObjectCodec<RunConfig> c;
    c.field("input", &RunConfig::input, input_codec().codec(), "the city to process")
        .field("georeference", &RunConfig::georeference, georeference_codec().codec(),
               "where the input is on Earth; completes or overrides the input's sidecars")
        .field("split", &RunConfig::split, split_codec().codec(),
               "how the city is cut into buildings")
        .field("simplify", &RunConfig::simplify, simplify_codec().codec(),
               "core parameters; defaults are the paper's values (docs/collapse.md)")
        .field("metrics", &RunConfig::metrics, metrics_codec().codec(RunConfig{}.metrics),
               "how each LOD's error against the input is measured (docs/metrics.md)")
        .field("lods", &RunConfig::lods, lods_codec(),
               "LOD chain in one collapse pass: {\"ratio\": r in (0,1]}, {\"vertices\": n} or "
               "{\"auto\": true} (2 x planes), or the string \"0.5,0.1,auto\"; numbered finest "
               "first")
        .field("output", &RunConfig::output, output_codec().codec(), "what is written where")
        .field("threads", &RunConfig::threads,
               nullable(integer([](const int& n) { return n >= 1 ? "" : "must be >= 1"; })),
               "worker threads; null = SLURM_CPUS_PER_TASK when set, else all cores")
        .field("memory_budget_mb", &RunConfig::memory_budget_mb, number(non_negative),
               "buildings in flight stay under this estimate, MB; 0 = half the machine's memory")
        // Bounded so the byte count it becomes fits a size_t (1 PiB: beyond any machine).
        .field("tile_cache_mb", &RunConfig::tile_cache_mb,
               number([](const double& mb)
                      { return mb >= 0.0 && mb <= 1e9 ? "" : "must be in [0, 1e9]"; }),
               "decoded tiles kept for the next building, MB, on top of memory_budget_mb; 0 = "
               "only the tile last used")
        .field("limits", &RunConfig::limits, limits_codec().codec(),
               "per-building guards; a building over a limit fails alone")
        .field("fallback_gh", &RunConfig::fallback_gh, boolean(),
               "retry a failed building with plain Garland-Heckbert (no segmentation)")
        .field(
            "shards", &RunConfig::shards,
            integer([](const int& n) { return n >= 0 && n <= 1000 ? "" : "must be in [0, 1000]"; }),
            "shards of a cluster run (citylod plan); 0 = sized from the city")
        .field("select", &RunConfig::select, select_codec().codec(),
               "per-tile jobs: the part of the city this run builds (not part of the run id)");
    return c;
}

}  // namespace

const ObjectCodec<RunConfig>& run_config_codec()
{
    static const ObjectCodec<RunConfig> codec = make_run_config_codec();
    return codec;
}

}  // namespace citylod::config::detail
