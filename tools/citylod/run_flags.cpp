#include "run_flags.h"

#include <filesystem>

#include <spdlog/spdlog.h>

namespace citylod::cli
{
namespace
{

// Flags name paths relative to where the command runs; the config's own paths are relative to
// the config file, so flag paths are made absolute before they go into the document.
nlohmann::json absolute_path(const std::string& path)
{
    std::error_code ignored;
    const std::filesystem::path absolute = std::filesystem::absolute(path, ignored);
    return (absolute.empty() ? std::filesystem::path(path) : absolute).lexically_normal().string();
}

}  // namespace

void RunFlags::add_to(CLI::App& command)
{
    command.add_option("CONFIG", config_file_, "Run configuration (JSON, docs/config.md)");
    const auto add = [this](CLI::Option* option, std::string pointer,
                            std::function<nlohmann::json()> value) {
        flags_.push_back({option, std::move(pointer), std::move(value)});
    };

    add(command.add_option("--input", input_, "City input: a mesh file or a tiled export folder"),
        "/input/path", [this] { return absolute_path(input_); });
    add(command.add_option("--out", out_, "Output folder"), "/output/folder",
        [this] { return absolute_path(out_); });
    add(command.add_option("--split", split_, "Building split: components or footprints")
            ->check(CLI::IsMember({"components", "footprints"})),
        "/split/strategy", [this] { return nlohmann::json(split_); });
    add(command.add_option("--footprints", footprints_,
                           "Footprint file (GeoPackage, Shapefile, GeoJSON, FlatGeobuf); implies "
                           "--split footprints unless --split is given"),
        "/split/footprints", [this] { return absolute_path(footprints_); });
    add(command.add_option("--id-field", id_field_, "Footprint attribute holding building ids"),
        "/split/id_field", [this] { return nlohmann::json(id_field_); });
    add(command.add_option("--crs", crs_, "CRS of the input (EPSG:nnnn, WKT or ENU:lat,lon)"),
        "/georeference/crs", [this] { return nlohmann::json(crs_); });
    add(command.add_option("--origin", origin_, "Offset of the input coordinates: x,y,z")
            ->delimiter(',')
            ->expected(3),
        "/georeference/origin", [this] { return nlohmann::json(origin_); });
    add(command.add_flag("--allow-local", allow_local_, "Accept an input without georeference"),
        "/georeference/allow_local", [] { return nlohmann::json(true); });
    add(command.add_option("--threads", threads_,
                           "Worker threads (default: SLURM_CPUS_PER_TASK when set, else all "
                           "cores)"),
        "/threads", [this] { return nlohmann::json(threads_); });
    add(command.add_option("--lods", lods_, "LOD chain, e.g. 0.5,0.1,auto"), "/lods",
        [this] { return nlohmann::json(lods_); });
    add(command
            .add_option(
                "--formats", formats_,
                "Outputs: obj,ply,glb per building and LOD; cityjson,cityjsonseq,3dtiles per city")
            ->delimiter(','),
        "/output/formats", [this] { return nlohmann::json(formats_); });
    add(command.add_option("--glb-compression", glb_compression_,
                           "Every .glb: none, quantize (KHR_mesh_quantization) or meshopt "
                           "(quantize + EXT_meshopt_compression)"),
        "/output/glb_compression", [this] { return nlohmann::json(glb_compression_); });
    add(command.add_flag("--city-mesh", city_mesh_,
                         "Also one merged mesh per LOD for the whole run (city/lodK.obj, .ply)"),
        "/output/city_mesh", [] { return nlohmann::json(true); });
    add(command.add_option("--memory-budget", memory_budget_mb_,
                           "Memory budget of the buildings in flight, MB (0 = half the RAM)"),
        "/memory_budget_mb", [this] { return nlohmann::json(memory_budget_mb_); });
    add(command.add_option("--tile-cache", tile_cache_mb_,
                           "Decoded tiles kept for the next building, MB (default 64)"),
        "/tile_cache_mb", [this] { return nlohmann::json(tile_cache_mb_); });
    add(command.add_option("--time-limit", time_limit_s_, "Per-building time limit, s (0 = none)"),
        "/limits/building_seconds", [this] { return nlohmann::json(time_limit_s_); });
    add(command.add_option("--memory-limit", memory_limit_mb_,
                           "Per-building memory limit (estimated), MB (0 = none)"),
        "/limits/building_memory_mb", [this] { return nlohmann::json(memory_limit_mb_); });
    add(command.add_flag("--no-fallback-gh", no_fallback_gh_,
                         "Do not retry failed buildings with plain Garland-Heckbert"),
        "/fallback_gh", [] { return nlohmann::json(false); });
    add(command
            .add_option("--metric", metric_,
                        "Quadric: hierarchical (paper) or gh (Garland-Heckbert)")
            ->check(CLI::IsMember({"hierarchical", "gh"})),
        "/simplify/collapse/metric", [this] { return nlohmann::json(metric_); });
    add(command.add_flag("--no-filter", no_filter_, "Skip the filtering stage (ablation)"),
        "/simplify/run_filter", [] { return nlohmann::json(false); });
    add(command.add_flag("--no-regularize", no_regularize_,
                         "Keep the least-squares planes: no plane regularization (ablation)"),
        "/simplify/segment/regularize", [] { return nlohmann::json(false); });
    add(command.add_option("--tiles", tiles_, "Only the buildings these tiles own: A,B,...")
            ->delimiter(','),
        "/select/tiles", [this] { return nlohmann::json(tiles_); });
    add(command
            .add_option("--bbox", bbox_, "Only the buildings inside minx,miny,maxx,maxy (run CRS)")
            ->delimiter(',')
            ->expected(4),
        "/select/bbox", [this] { return nlohmann::json(bbox_); });
    add(command.add_option("--set", set_,
                           "Set any config field: /json/pointer=value (repeatable), e.g. "
                           "--set /simplify/filter/iterations=10"),
        "", nullptr);
}

Result<std::vector<config::Override>> RunFlags::overrides() const
{
    std::vector<config::Override> result;
    for (const Flag& flag : flags_)
    {
        if (flag.option->count() == 0)
        {
            continue;
        }
        if (!flag.value)
        {
            for (const std::string& item : set_)
            {
                auto parsed = config::parse_set_option(item);
                if (!parsed)
                {
                    return parsed.status;
                }
                result.push_back(std::move(*parsed));
            }
            continue;
        }
        result.push_back({flag.pointer, flag.value(), flag.option->get_name()});
        if (flag.pointer == "/split/footprints" && split_.empty())
        {
            result.push_back({"/split/strategy", "footprints", flag.option->get_name()});
        }
    }
    return result;
}

Result<config::RunConfig> RunFlags::load() const
{
    auto items = overrides();
    if (!items)
    {
        return items.status;
    }
    auto config = config_file_.empty() ? config::config_from_overrides(*items)
                                       : config::load_run_config(config_file_, *items);
    if (!config)
    {
        return config.status;
    }
    return config;
}

std::optional<config::RunConfig> RunFlags::load_or_log(bool for_run) const
{
    auto config = load();
    if (!config)
    {
        spdlog::error("{}", config.status.detail);
        return std::nullopt;
    }
    if (Status status = for_run ? config::validate_for_run(*config) : Status::success(); !status)
    {
        spdlog::error("{}", status.detail);
        return std::nullopt;
    }
    return std::move(*config);
}

}  // namespace citylod::cli
