#include "detail/manifest_buildings.h"

#include <algorithm>

#include "detail/lod_surfaces.h"

namespace citylod::scheduler::detail
{
namespace
{

using ManifestBuildingsJson = nlohmann::ordered_json;

Status bad_manifest_entry(const std::string& where, const std::string& what)
{
    return Status::error(Errc::parse_error, "manifest: " + where + ": " + what);
}

double manifest_number_or_zero(const ManifestBuildingsJson& object, const char* key)
{
    return object.is_object() && object.contains(key) && object[key].is_number()
               ? object[key].get<double>()
               : 0.0;
}

// What a loaded building owns; the BuildingOutput handed out points into it.
struct LoadedManifestBuilding
{
    std::vector<LodSurfaces> lods;
    BuildingOutput output;
};

}  // namespace

Status ManifestBuildings::read(const nlohmann::ordered_json& manifest)
{
    const ManifestBuildingsJson& entries = manifest["buildings"];
    for (std::size_t i = 0; i < entries.size(); ++i)
    {
        const ManifestBuildingsJson& entry = entries[i];
        if (!entry.is_object() || entry.value("status", "") != "ok")
        {
            continue;
        }
        ManifestBuilding building;
        building.where = "/buildings/" + std::to_string(i);
        building.id = entry.value("id", "");
        if (!entry.contains("surfaces") || !entry["surfaces"].is_string())
        {
            return bad_manifest_entry(
                building.where + "/surfaces",
                "missing: building '" + building.id +
                    "' was made by an older citylod; run again to rebuild it");
        }
        building.surfaces = entry["surfaces"].get<std::string>();
        const ManifestBuildingsJson& origin = entry.value("origin", ManifestBuildingsJson());
        if (!origin.is_array() || origin.size() != 3 ||
            !std::all_of(origin.begin(), origin.end(),
                         [](const ManifestBuildingsJson& c) { return c.is_number(); }))
        {
            return bad_manifest_entry(building.where + "/origin", "not three numbers");
        }
        building.frame =
            Vec3d(origin[0].get<double>(), origin[1].get<double>(), origin[2].get<double>());
        if (entry.contains("input_view") && entry["input_view"].is_string())
        {
            building.input_view = entry["input_view"].get<std::string>();
        }
        const ManifestBuildingsJson& input = entry.value("input", ManifestBuildingsJson());
        building.input_vertices =
            static_cast<std::size_t>(manifest_number_or_zero(input, "vertices"));
        building.input_faces = static_cast<std::size_t>(manifest_number_or_zero(input, "faces"));
        const ManifestBuildingsJson& lods = entry.value("lods", ManifestBuildingsJson::array());
        if (!lods.is_array() || lods.empty())
        {
            return bad_manifest_entry(building.where + "/lods",
                                      "does not match the LODs of " + building.surfaces);
        }
        for (const ManifestBuildingsJson& lod : lods)
        {
            const ManifestBuildingsJson& error = lod.value("error", ManifestBuildingsJson());
            building.errors.push_back({manifest_number_or_zero(error, "mean"),
                                       manifest_number_or_zero(error, "rms"),
                                       manifest_number_or_zero(error, "hausdorff")});
        }
        if (entry.contains("attributes") && entry["attributes"].is_object())
        {
            for (const auto& [name, value] : entry["attributes"].items())
            {
                building.attributes.emplace_back(
                    name, value.is_string() ? value.get<std::string>() : value.dump());
            }
        }
        buildings_.push_back(std::move(building));
    }
    return Status::success();
}

Result<std::shared_ptr<const BuildingOutput>> ManifestBuildings::load(std::size_t index) const
{
    const ManifestBuilding& entry = buildings_[index];
    auto lods = read_lod_surfaces(out_dir_ / entry.surfaces, entry.frame);
    if (!lods)
    {
        return lods.status;
    }
    if (lods->size() != entry.errors.size())
    {
        return bad_manifest_entry(entry.where + "/lods",
                                  "does not match the LODs of " + entry.surfaces);
    }
    auto loaded = std::make_shared<LoadedManifestBuilding>();
    loaded->lods = std::move(*lods);
    loaded->output.id = entry.id;
    loaded->output.attributes = entry.attributes;
    for (std::size_t k = 0; k < loaded->lods.size(); ++k)
    {
        loaded->output.lods.push_back(
            {&loaded->lods[k].mesh, loaded->lods[k].face_region, {}, entry.errors[k]});
    }
    return std::shared_ptr<const BuildingOutput>(loaded, &loaded->output);
}

}  // namespace citylod::scheduler::detail
