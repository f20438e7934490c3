#include "detail/identity.h"

#include <tbb/parallel_for.h>

#include "citylod/config/load.h"

#include "detail/hash.h"

namespace citylod::scheduler::detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

OrderedJson output_parameters(const config::RunConfig& config, const ErrorParams& error_params)
{
    const OrderedJson document = config::to_json(config);
    OrderedJson parameters = OrderedJson::object();
    parameters["georeference"] = document["georeference"];
    parameters["split"] = document["split"];
    // The footprints' bytes are in "inputs"; where they live is not a parameter.
    parameters["split"]["footprints"] = config.split.footprints.empty()
                                            ? std::string()
                                            : config.split.footprints.filename().string();
    parameters["simplify"] = document["simplify"];
    parameters["lods"] = document["lods"];
    OrderedJson output = document["output"];
    output.erase("folder");
    parameters["output"] = output;
    parameters["fallback_gh"] = document["fallback_gh"];
    parameters["metrics"] = {{"samples", error_params.samples},
                             {"min_samples", error_params.min_samples},
                             {"seed", error_params.seed}};
    return parameters;
}

OrderedJson crs_of(const tiler::GeoReference& georef)
{
    OrderedJson crs = OrderedJson::object();
    crs["input"] = georef.crs;
    crs["epsg"] = georef.epsg != 0 ? OrderedJson(georef.epsg) : OrderedJson();
    crs["wkt"] = georef.crs_wkt;
    crs["origin"] = georef.origin;
    crs["local"] = georef.local;
    return crs;
}

}  // namespace

Result<RunIdentity> compute_identity(const config::RunConfig& config, const tiler::City& city,
                                     const ErrorParams& error_params,
                                     const std::string& tool_version)
{
    RunIdentity identity;
    identity.parameters = output_parameters(config, error_params);
    identity.crs = crs_of(city.georeference());

    const auto& tiles = city.tiles();
    std::vector<Result<std::string>> digests(tiles.size(), Result<std::string>(std::string()));
    tbb::parallel_for(std::size_t{0}, tiles.size(),
                      [&](std::size_t i) { digests[i] = sha256_file(tiles[i].mesh_path); });
    OrderedJson tile_list = OrderedJson::array();
    for (std::size_t i = 0; i < tiles.size(); ++i)
    {
        if (!digests[i])
        {
            return digests[i].status;
        }
        identity.tile_sha256[tiles[i].name] = *digests[i];
        tile_list.push_back(
            {{"name", tiles[i].name}, {"sha256", *digests[i]}, {"faces", tiles[i].face_count}});
    }
    OrderedJson footprints;
    std::string footprints_sha;
    if (config.split.strategy == config::SplitStrategy::footprints &&
        !config.split.footprints.empty())
    {
        auto digest = sha256_file(config.resolve(config.split.footprints));
        if (!digest)
        {
            return digest.status;
        }
        footprints_sha = *digest;
        footprints = {{"name", config.split.footprints.filename().string()},
                      {"sha256", footprints_sha}};
    }
    identity.inputs = {{"tiles", tile_list}, {"footprints", footprints}};

    Sha256 run;
    run.field(identity.parameters.dump());
    run.field(identity.crs.dump());
    run.field(identity.inputs.dump());
    identity.run_id = run.hex();

    Sha256 salt;
    salt.field(tool_version);
    salt.field(identity.parameters.dump());
    salt.field(identity.crs.dump());
    salt.field(footprints_sha);
    identity.building_salt = salt.hex();
    return identity;
}

std::string building_key(const RunIdentity& identity, const tiler::BuildingRef& building)
{
    Sha256 key;
    key.field(identity.building_salt);
    key.field(building.id);
    key.field(building.owner_tile);
    for (const std::string& tile : building.source_tiles)
    {
        key.field(tile);
        const auto found = identity.tile_sha256.find(tile);
        key.field(found == identity.tile_sha256.end() ? std::string() : found->second);
    }
    return key.hex();
}

}  // namespace citylod::scheduler::detail
