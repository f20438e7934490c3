// The city run: a oneTBB flow graph over the buildings of a City.
//
//   admit (serial) --index--> simplify (unlimited) --result--> record (serial) --freed--+
//     ^                                                                                  |
//     +----------------------------------------------------------------------------------+
//
// `admit` holds the buildings still to do (largest first, so the long ones start early and the
// run ends on small ones) and lets one through while the estimated memory of the buildings in
// flight stays under the budget, and never more buildings than threads. A limiter_node counts
// messages; the budget is in bytes, so the gate is a serial node fed back by `record` with the
// bytes each finished building frees. `simplify` loads, simplifies, measures and writes one
// building; the core's parallel loops inside it run in the same task arena, so a large building
// uses idle threads without oversubscription. `record` appends to the journal (fsync'd) and moves
// the progress on. Outputs depend on the building alone and the manifest is sorted by id, so the
// bytes do not depend on the thread count or the order buildings finish in.

#include "citylod/scheduler/run.h"

#include <algorithm>
#include <chrono>
#include <tuple>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/flow_graph.h>
#include <tbb/task_arena.h>

#include "citylod/config/load.h"
#include "citylod/core/io.h"
#include "citylod/scheduler/threads.h"
#include "citylod/tiler/georef.h"

#include "detail/building_job.h"
#include "detail/city_outputs.h"
#include "detail/identity_arena.h"
#include "detail/journal.h"
#include "detail/manifest_document.h"
#include "detail/output_guard.h"
#include "detail/progress_reporter.h"
#include "detail/tile_assembly.h"

namespace citylod::scheduler
{
namespace
{

using Clock = std::chrono::steady_clock;
using OrderedJson = nlohmann::ordered_json;

double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

double default_budget_bytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page_size = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page_size <= 0)
    {
        return 4.0 * 1073741824.0;
    }
    return 0.5 * static_cast<double>(pages) * static_cast<double>(page_size);
}

// WGS84 boxes from the bbox corners and edge midpoints at both heights (a projected rectangle's
// edges bow slightly in lon/lat). One converter per thread: GDAL transforms are not thread-safe.
detail::BboxToWgs84 make_wgs84_converter(const tiler::GeoReference& georef)
{
    if (georef.local)
    {
        return {};
    }
    auto probe = tiler::Wgs84Converter::create(georef);
    if (!probe)
    {
        spdlog::warn("no WGS84 boxes in the manifest: {}", probe.status.detail);
        return {};
    }
    using Converters = tbb::enumerable_thread_specific<std::optional<tiler::Wgs84Converter>>;
    auto converters = std::make_shared<Converters>();
    return [converters,
            georef](const std::array<double, 6>& bbox) -> std::optional<std::array<double, 6>>
    {
        std::optional<tiler::Wgs84Converter>& converter = converters->local();
        if (!converter)
        {
            auto created = tiler::Wgs84Converter::create(georef);
            if (!created)
            {
                return std::nullopt;
            }
            converter.emplace(std::move(*created));
        }
        std::array<double, 6> out{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
        for (int iz = 0; iz < 2; ++iz)
        {
            for (int iy = 0; iy < 3; ++iy)
            {
                for (int ix = 0; ix < 3; ++ix)
                {
                    const std::array<double, 3> point{bbox[0] + 0.5 * ix * (bbox[3] - bbox[0]),
                                                      bbox[1] + 0.5 * iy * (bbox[4] - bbox[1]),
                                                      iz == 0 ? bbox[2] : bbox[5]};
                    auto lonlat = converter->to_wgs84(point);
                    if (!lonlat)
                    {
                        return std::nullopt;
                    }
                    for (std::size_t a = 0; a < 3; ++a)
                    {
                        out[a] = std::min(out[a], (*lonlat)[a]);
                        out[a + 3] = std::max(out[a + 3], (*lonlat)[a]);
                    }
                }
            }
        }
        return out;
    };
}

// Error lines name files; the manifest holds no absolute paths, so the input and output folders
// are cut off (tile files are then named relative to the input).
class PathScrubber
{
public:
    PathScrubber(const config::RunConfig& config, const std::filesystem::path& out_dir)
    {
        std::filesystem::path input = config.resolve(config.input.path);
        std::error_code error;
        if (!std::filesystem::is_directory(input, error))
        {
            input = input.parent_path();
        }
        for (const auto& folder : {input, out_dir})
        {
            std::string text = folder.lexically_normal().string();
            while (text.size() > 1 && text.back() == '/')
            {
                text.pop_back();
            }
            if (!text.empty() && text != "/")
            {
                prefixes_.push_back(text + "/");
            }
        }
        std::sort(prefixes_.begin(), prefixes_.end(),
                  [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
    }

    void scrub(OrderedJson& entry) const
    {
        for (const char* key : {"error", "fallback"})
        {
            if (!entry.contains(key) || !entry[key].is_string())
            {
                continue;
            }
            std::string text = entry[key].get<std::string>();
            for (const std::string& prefix : prefixes_)
            {
                for (std::size_t at = text.find(prefix); at != std::string::npos;
                     at = text.find(prefix, at))
                {
                    text.erase(at, prefix.size());
                }
            }
            entry[key] = text;
        }
    }

private:
    std::vector<std::string> prefixes_;
};

struct Slot
{
    OrderedJson entry;
    bool computed = false;
};

}  // namespace

tiler::CityInputSpec city_input_spec(const config::RunConfig& config)
{
    tiler::CityInputSpec spec;
    spec.input = config.resolve(config.input.path);
    spec.crs = config.georeference.crs;
    spec.origin = config.georeference.origin;
    spec.allow_local = config.georeference.allow_local;
    spec.split = config.split.strategy == config::SplitStrategy::footprints
                     ? tiler::SplitStrategy::footprints
                     : tiler::SplitStrategy::components;
    spec.footprints = config.resolve(config.split.footprints);
    spec.footprint_id_field = config.split.id_field;
    spec.footprint_margin_m = config.split.margin_m;
    spec.weld_tolerance_m = config.split.weld_tolerance_m;
    spec.min_component_area_m2 = config.split.min_component_area_m2;
    spec.keep_small_components = config.split.keep_small_components;
    spec.split_ground = config.split.split_ground;
    spec.only_tiles = config.select.tiles;
    spec.only_bbox = config.select.bbox;
    spec.tile_cache_bytes = static_cast<std::size_t>(config.tile_cache_mb * 1048576.0);
    return spec;
}

Result<RunSummary> run_city(const config::RunConfig& config, const tiler::City& city,
                            const RunContext& context)
{
    const auto start = Clock::now();
    if (Status status = config::validate_for_run(config); !status)
    {
        return status;
    }
    const std::filesystem::path out_dir = config.resolve(config.output.folder);
    {
        // A re-run would find the reassembled tiles (tiles/<Tile_...>/) as input tiles.
        std::error_code ignored;
        const auto input =
            std::filesystem::weakly_canonical(config.resolve(config.input.path), ignored);
        const auto output = std::filesystem::weakly_canonical(out_dir, ignored);
        const auto [end, rest] =
            std::mismatch(input.begin(), input.end(), output.begin(), output.end());
        if (std::filesystem::is_directory(input, ignored) && end == input.end())
        {
            return Status::error(Errc::bad_params, out_dir.string() +
                                                       ": the output folder must not be inside the "
                                                       "input folder " +
                                                       input.string());
        }
    }
    std::error_code created;
    std::filesystem::create_directories(out_dir, created);
    if (created || !std::filesystem::is_directory(out_dir))
    {
        return Status::error(Errc::io_error,
                             out_dir.string() + ": cannot create the output folder" +
                                 (created ? ": " + created.message() : std::string()));
    }
    if (Status guarded = detail::check_output_folder(out_dir); !guarded)
    {
        return guarded;
    }
    const ErrorParams& error_params = config.metrics;
    const auto hash_start = Clock::now();
    tbb::task_arena arena;
    int threads = 1;
    auto identity = detail::compute_identity_in_arena(arena, config, city, error_params,
                                                      context.tool_version, &threads);
    if (!identity)
    {
        return identity.status;
    }
    const double hash_seconds = seconds_since(hash_start);
    if (context.check_run_id)
    {
        if (Status accepted = context.check_run_id(identity->run_id); !accepted)
        {
            return accepted;
        }
    }

    const auto records = detail::read_journals(out_dir);
    auto journal = detail::Journal::open(out_dir / context.journal_name);
    if (!journal)
    {
        return journal.status;
    }

    // What to build, and what the journal already has: an ok entry under the same key whose files
    // are all still there.
    const std::vector<tiler::BuildingRef>& buildings = city.buildings();
    std::vector<std::size_t> selected;
    for (std::size_t i = 0; i < buildings.size(); ++i)
    {
        if (!context.only || context.only(i))
        {
            selected.push_back(i);
        }
    }
    std::vector<Slot> slots(buildings.size());
    std::vector<std::string> keys(buildings.size());
    std::vector<std::size_t> pending;
    RunSummary summary;
    summary.run_id = identity->run_id;
    for (std::size_t i : selected)
    {
        keys[i] = detail::building_key(*identity, buildings[i]);
        const auto found = records.find(keys[i]);
        bool reusable = found != records.end() && found->second.value("status", "") == "ok" &&
                        found->second.value("id", "") == buildings[i].id;
        if (reusable)
        {
            for (const std::string& file : detail::entry_files(found->second))
            {
                std::error_code missing;
                reusable = reusable && std::filesystem::is_regular_file(out_dir / file, missing);
            }
        }
        if (reusable)
        {
            slots[i].entry = found->second;
            ++summary.resumed;
        }
        else
        {
            pending.push_back(i);
        }
    }
    if (summary.resumed > 0)
    {
        spdlog::info("resuming: {} of {} buildings are done already", summary.resumed,
                     selected.size());
    }
    std::stable_sort(pending.begin(), pending.end(),
                     [&](std::size_t a, std::size_t b)
                     { return buildings[a].face_estimate > buildings[b].face_estimate; });

    const double budget = config.memory_budget_mb > 0.0 ? config.memory_budget_mb * 1048576.0
                                                        : default_budget_bytes();
    const auto cost = [&](std::size_t i)
    {
        return static_cast<double>(std::max<std::size_t>(buildings[i].face_estimate, 1)) *
               detail::kBytesPerFace;
    };
    std::size_t pending_faces = 0;
    for (std::size_t i : pending)
    {
        pending_faces += buildings[i].face_estimate;
    }

    detail::JobSettings settings;
    settings.config = &config;
    settings.city = &city;
    settings.out_dir = out_dir;
    settings.error_params = error_params;
    settings.to_wgs84 = make_wgs84_converter(city.georeference());
    const PathScrubber scrubber(config, out_dir);

    const auto build_start = Clock::now();
    detail::ProgressReporter progress(context.progress, pending.size(), pending_faces);
    Status journal_status;
    arena.execute(
        [&]
        {
            if (context.in_build_arena)
            {
                context.in_build_arena(true);
            }
            namespace flow = tbb::flow;
            struct Freed
            {
                double bytes = 0.0;
                bool start = false;
            };
            struct Finished
            {
                std::size_t index = 0;
                detail::BuildingResult result;
            };
            std::size_t next = 0;
            std::size_t in_flight = 0;
            double in_flight_bytes = 0.0;
            const auto max_in_flight = static_cast<std::size_t>(threads);

            flow::graph graph;
            using Admit = flow::multifunction_node<Freed, std::tuple<std::size_t>>;
            Admit admit(graph, flow::serial,
                        [&](const Freed& freed, Admit::output_ports_type& ports)
                        {
                            if (!freed.start)
                            {
                                --in_flight;
                                in_flight_bytes -= freed.bytes;
                            }
                            while (next < pending.size())
                            {
                                const double bytes = cost(pending[next]);
                                if (in_flight > 0 && (in_flight >= max_in_flight ||
                                                      in_flight_bytes + bytes > budget))
                                {
                                    break;
                                }
                                ++in_flight;
                                in_flight_bytes += bytes;
                                std::get<0>(ports).try_put(pending[next++]);
                            }
                        });
            flow::function_node<std::size_t, Finished> simplify_node(
                graph, flow::unlimited,
                [&](std::size_t index) {
                    return Finished{index, detail::process_building(settings, index)};
                });
            flow::function_node<Finished, Freed> record(
                graph, flow::serial,
                [&](const Finished& finished)
                {
                    const std::size_t i = finished.index;
                    Slot& slot = slots[i];
                    slot.entry = finished.result.entry;
                    scrubber.scrub(slot.entry);
                    slot.computed = true;
                    summary.faces_in += finished.result.faces_in;
                    if (Status appended = (*journal)->append(keys[i], slot.entry);
                        !appended && journal_status.ok())
                    {
                        journal_status = appended;
                        spdlog::error("{} (the run goes on, but cannot resume)", appended.detail);
                    }
                    progress.done(buildings[i].face_estimate, !finished.result.ok);
                    return Freed{cost(i), false};
                });
            flow::make_edge(flow::output_port<0>(admit), simplify_node);
            flow::make_edge(simplify_node, record);
            flow::make_edge(record, admit);
            admit.try_put(Freed{0.0, true});
            graph.wait_for_all();
            if (context.in_build_arena)
            {
                context.in_build_arena(false);
            }
        });
    const double build_seconds = seconds_since(build_start);
    progress.finish();

    std::vector<OrderedJson> entries;
    for (std::size_t i : selected)
    {
        const OrderedJson& entry = slots[i].entry;
        ++summary.buildings;
        if (entry.value("status", "") == "ok")
        {
            ++summary.ok;
        }
        else
        {
            ++summary.failed;
            summary.failures.push_back(
                {buildings[i].id, entry.contains("error") && entry["error"].is_string()
                                      ? entry["error"].get<std::string>()
                                      : std::string("failed")});
        }
        summary.fallbacks += entry.contains("fallback") && !entry["fallback"].is_null() ? 1U : 0U;
        entries.push_back(entry);
    }

    // Tiles are reassembled only by a job that built every building they own.
    const auto tiles_start = Clock::now();
    std::vector<OrderedJson> tile_entries;
    if (config.output.tiles && context.reassemble_tiles && !context.only && !config.select.bbox)
    {
        auto tiles =
            arena.execute([&] { return detail::assemble_tiles(config, city, out_dir, entries); });
        if (!tiles)
        {
            return tiles.status;
        }
        tile_entries = std::move(*tiles);
        summary.tiles = tile_entries.size();
    }
    const double tiles_seconds = seconds_since(tiles_start);

    summary.seconds = seconds_since(start);
    const OrderedJson timing = {{"total_s", summary.seconds},
                                {"hash_s", hash_seconds},
                                {"buildings_s", build_seconds},
                                {"tiles_s", tiles_seconds}};
    OrderedJson manifest = detail::manifest_document(
        *identity, context.tool_version, std::move(entries), std::move(tile_entries), timing);
    // A job over part of the city (cluster shard, selection) leaves the city outputs to the merge.
    if (!context.only && !config.select.bbox && config.select.tiles.empty())
    {
        const auto outputs_start = Clock::now();
        // In the run's arena: the outputs' parallel loops use the run's threads, no more.
        if (Status written = arena.execute(
                [&] { return detail::write_city_outputs(manifest, out_dir, config); });
            !written)
        {
            return written;
        }
        manifest["timing"]["outputs_s"] = seconds_since(outputs_start);
        summary.seconds = seconds_since(start);
        manifest["timing"]["total_s"] = summary.seconds;
    }
    summary.manifest = out_dir / context.manifest_name;
    if (Status written = write_file_atomic(summary.manifest, detail::dump_manifest(manifest));
        !written)
    {
        return written;
    }
    std::sort(summary.failures.begin(), summary.failures.end(),
              [](const FailedBuilding& a, const FailedBuilding& b) { return a.id < b.id; });
    return summary;
}

Result<RunSummary> run(const config::RunConfig& config, const RunContext& context)
{
    if (Status status = config::validate_for_run(config); !status)
    {
        return status;
    }
    auto city = open_city(config);
    if (!city)
    {
        return city.status;
    }
    return run_city(config, **city, context);
}

Result<std::shared_ptr<const tiler::City>> open_city(const config::RunConfig& config)
{
    const auto open_start = Clock::now();
    // A count that does not resolve is reported by the run; the city then opens on the default
    // arena.
    const std::optional<int> threads = resolve_thread_count(config.threads, nullptr);
    tbb::task_arena arena(threads ? *threads : tbb::task_arena::automatic);
    Result<std::shared_ptr<const tiler::City>> city =
        Status::error(Errc::io_error, config.input.path.string() + ": not opened");
    arena.execute([&] { city = tiler::City::open(city_input_spec(config)); });
    if (!city)
    {
        return city.status;
    }
    for (const std::string& warning : (*city)->warnings())
    {
        spdlog::warn("{}", warning);
    }
    spdlog::info("{}: {} tiles, {} buildings ({:.1f} s to index)",
                 config.resolve(config.input.path).string(), (*city)->tiles().size(),
                 (*city)->buildings().size(), seconds_since(open_start));
    return city;
}

}  // namespace citylod::scheduler
