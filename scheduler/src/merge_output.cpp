#include "detail/merge_output.h"

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/io.h"

#include "detail/city_outputs.h"
#include "detail/manifest_document.h"
#include "detail/tile_assembly.h"

namespace citylod::scheduler::detail
{

Result<MergeSummary> write_merged_outputs(const config::RunConfig& config, const tiler::City& city,
                                          tbb::task_arena& arena,
                                          const std::filesystem::path& out_dir,
                                          nlohmann::ordered_json united,
                                          std::chrono::steady_clock::time_point start)
{
    std::map<std::string, nlohmann::ordered_json> by_id;
    for (auto& entry : united["buildings"])
    {
        // The id first: json's assignment takes its operand by value, moved before the key.
        std::string id = entry["id"].get<std::string>();
        by_id[id] = std::move(entry);
    }
    // In the city's order, as a local run hands them to the tile assembly.
    std::vector<nlohmann::ordered_json> entries;
    for (const tiler::BuildingRef& building : city.buildings())
    {
        entries.push_back(std::move(by_id[building.id]));
    }
    std::vector<nlohmann::ordered_json> tiles;
    const auto tiles_start = std::chrono::steady_clock::now();
    if (config.output.tiles && !config.select.bbox)
    {
        auto assembled =
            arena.execute([&] { return assemble_tiles(config, city, out_dir, entries); });
        if (!assembled)
        {
            return assembled.status;
        }
        tiles = std::move(*assembled);
    }
    const auto seconds = [](auto from)
    { return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count(); };
    nlohmann::ordered_json timing = united["timing"];
    timing["tiles_s"] = seconds(tiles_start);
    timing["merge_s"] = seconds(start);
    nlohmann::ordered_json manifest =
        assemble_manifest(united, std::move(entries), std::move(tiles), timing);
    // The whole-city outputs a local run writes after its buildings, from the same manifest
    // (a local run over a selection writes none).
    if (!config.select.bbox && config.select.tiles.empty())
    {
        const auto outputs_start = std::chrono::steady_clock::now();
        if (Status written =
                arena.execute([&] { return write_city_outputs(manifest, out_dir, config); });
            !written)
        {
            return written;
        }
        manifest["timing"]["outputs_s"] = seconds(outputs_start);
    }
    MergeSummary summary;
    summary.buildings = manifest["summary"]["buildings"].get<std::size_t>();
    summary.ok = manifest["summary"]["ok"].get<std::size_t>();
    summary.failed = manifest["summary"]["failed"].get<std::size_t>();
    summary.tiles = manifest["summary"]["tiles"].get<std::size_t>();
    summary.manifest = out_dir / "manifest.json";
    if (Status written = write_file_atomic(summary.manifest, dump_manifest(manifest)); !written)
    {
        return written;
    }
    return summary;
}

}  // namespace citylod::scheduler::detail
