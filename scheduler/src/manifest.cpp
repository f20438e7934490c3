#include "citylod/scheduler/manifest.h"

#include <algorithm>
#include <map>

#include "detail/manifest_document.h"

namespace citylod::scheduler
{
namespace detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

void sort_by(std::vector<OrderedJson>& items, const char* key)
{
    std::sort(items.begin(), items.end(),
              [key](const OrderedJson& a, const OrderedJson& b)
              { return a[key].get<std::string>() < b[key].get<std::string>(); });
}

void strip_timing(OrderedJson& value)
{
    if (value.is_object())
    {
        value.erase("timing");
        for (auto& [key, item] : value.items())
        {
            strip_timing(item);
        }
    }
    else if (value.is_array())
    {
        for (auto& item : value)
        {
            strip_timing(item);
        }
    }
}

}  // namespace

OrderedJson assemble_manifest(const OrderedJson& header, std::vector<OrderedJson> buildings,
                              std::vector<OrderedJson> tiles, OrderedJson timing)
{
    sort_by(buildings, "id");
    sort_by(tiles, "name");
    std::size_t ok = 0;
    std::size_t fallbacks = 0;
    for (const OrderedJson& building : buildings)
    {
        ok += building["status"] == "ok" ? 1U : 0U;
        fallbacks += building.contains("fallback") && !building["fallback"].is_null() ? 1U : 0U;
    }
    OrderedJson manifest = OrderedJson::object();
    for (const char* key :
         {"format", "format_version", "run_id", "tool_version", "crs", "inputs", "parameters"})
    {
        manifest[key] = header.contains(key) ? header[key] : OrderedJson();
    }
    manifest["summary"] = {{"buildings", buildings.size()},
                           {"ok", ok},
                           {"failed", buildings.size() - ok},
                           {"fallbacks", fallbacks},
                           {"tiles", tiles.size()}};
    manifest["buildings"] = std::move(buildings);
    manifest["tiles"] = std::move(tiles);
    manifest["timing"] = std::move(timing);
    return manifest;
}

OrderedJson manifest_document(const RunIdentity& identity, const std::string& tool_version,
                              std::vector<OrderedJson> buildings, std::vector<OrderedJson> tiles,
                              OrderedJson timing)
{
    OrderedJson header = OrderedJson::object();
    header["format"] = kManifestFormat;
    header["format_version"] = kManifestVersion;
    header["run_id"] = identity.run_id;
    header["tool_version"] = tool_version;
    header["crs"] = identity.crs;
    header["inputs"] = identity.inputs;
    header["parameters"] = identity.parameters;
    return assemble_manifest(header, std::move(buildings), std::move(tiles), std::move(timing));
}

std::string dump_manifest(const OrderedJson& manifest)
{
    return manifest.dump(2) + "\n";
}

}  // namespace detail

Result<std::string> without_timing(std::string_view manifest_json)
{
    auto document = nlohmann::ordered_json::parse(manifest_json, nullptr, false);
    if (document.is_discarded())
    {
        return Status::error(Errc::parse_error, "manifest: not valid JSON");
    }
    detail::strip_timing(document);
    return detail::dump_manifest(document);
}

Result<std::string> merge_manifests(std::span<const std::string> manifests,
                                    std::span<const std::string> names)
{
    if (manifests.empty())
    {
        return Status::error(Errc::bad_params, "merge: no manifest given");
    }
    nlohmann::ordered_json header;
    // Each entry with the manifest it came from first, so a conflict names both.
    std::map<std::string, std::pair<nlohmann::ordered_json, std::size_t>> buildings;
    std::map<std::string, std::pair<nlohmann::ordered_json, std::size_t>> tiles;
    double seconds = 0.0;
    const auto same_apart_from_timing = [](nlohmann::ordered_json a, nlohmann::ordered_json b)
    {
        detail::strip_timing(a);
        detail::strip_timing(b);
        return a == b;
    };
    const auto name_of = [&](std::size_t k)
    { return k < names.size() ? names[k] : "manifest " + std::to_string(k + 1); };
    for (std::size_t i = 0; i < manifests.size(); ++i)
    {
        auto document = nlohmann::ordered_json::parse(manifests[i], nullptr, false);
        const std::string name = name_of(i);
        if (document.is_discarded() || !document.is_object() ||
            document.value("format", "") != std::string(kManifestFormat) ||
            !document.contains("buildings") || !document["buildings"].is_array())
        {
            return Status::error(Errc::parse_error, name + ": not a citylod manifest");
        }
        if (i == 0)
        {
            header = document;
        }
        else if (document["run_id"] != header["run_id"])
        {
            return Status::error(Errc::bad_params,
                                 name + ": run id " + document["run_id"].dump() + " differs from " +
                                     header["run_id"].dump() +
                                     " (not a job of the same city and parameters)");
        }
        const auto key_of = [&](const nlohmann::ordered_json& entry, const char* key,
                                const std::string& where) -> Result<std::string>
        {
            if (!entry.is_object() || !entry.contains(key) || !entry[key].is_string())
            {
                return Status::error(Errc::parse_error,
                                     name + ": " + where + "/" + key + ": missing or not a string");
            }
            return entry[key].get<std::string>();
        };
        for (std::size_t b = 0; b < document["buildings"].size(); ++b)
        {
            const auto& building = document["buildings"][b];
            auto id = key_of(building, "id", "/buildings/" + std::to_string(b));
            if (!id)
            {
                return id.status;
            }
            auto [it, added] = buildings.try_emplace(*id, building, i);
            if (!added && !same_apart_from_timing(it->second.first, building))
            {
                return Status::error(Errc::bad_params, name + ": building '" + *id +
                                                           "' differs from the one in " +
                                                           name_of(it->second.second));
            }
        }
        if (document.contains("tiles") && document["tiles"].is_array())
        {
            for (std::size_t t = 0; t < document["tiles"].size(); ++t)
            {
                const auto& tile = document["tiles"][t];
                auto tile_name = key_of(tile, "name", "/tiles/" + std::to_string(t));
                if (!tile_name)
                {
                    return tile_name.status;
                }
                auto [it, added] = tiles.try_emplace(*tile_name, tile, i);
                if (!added && !same_apart_from_timing(it->second.first, tile))
                {
                    return Status::error(Errc::bad_params, name + ": tile '" + *tile_name +
                                                               "' differs from the one in " +
                                                               name_of(it->second.second));
                }
            }
        }
        if (document.contains("timing") && document["timing"].is_object() &&
            document["timing"].contains("total_s") && document["timing"]["total_s"].is_number())
        {
            seconds += document["timing"]["total_s"].get<double>();
        }
    }
    std::vector<nlohmann::ordered_json> building_list;
    for (auto& [id, building] : buildings)
    {
        building_list.push_back(std::move(building.first));
    }
    std::vector<nlohmann::ordered_json> tile_list;
    for (auto& [name, tile] : tiles)
    {
        tile_list.push_back(std::move(tile.first));
    }
    const nlohmann::ordered_json timing = {{"total_s", seconds}};
    return detail::dump_manifest(
        detail::assemble_manifest(header, std::move(building_list), std::move(tile_list), timing));
}

}  // namespace citylod::scheduler
