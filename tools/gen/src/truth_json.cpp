// TiledCityTruth as JSON (truth.json).

#include "citylod/gen/tiled_city.h"

// GCC 12 at -O2 reports a false "potential null pointer dereference" inside nlohmann's number
// assignment when many values are built in one function; the library code is correct.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <nlohmann/json.hpp>

namespace citylod::gen
{

std::string truth_to_json(const TiledCityTruth& truth)
{
    using nlohmann::ordered_json;
    ordered_json buildings = ordered_json::array();
    for (const CityBuildingTruth& b : truth.buildings)
    {
        ordered_json planes = ordered_json::array();
        for (const CityTruthPlane& p : b.planes)
        {
            planes.push_back({{"normal", {p.plane.normal[0], p.plane.normal[1], p.plane.normal[2]}},
                              {"d", p.plane.d},
                              {"area", p.area_m2},
                              {"faces", p.faces}});
        }
        ordered_json attributes = ordered_json::object();
        for (const auto& [name, value] : b.attributes)
        {
            attributes[name] = value;
        }
        buildings.push_back({{"id", b.id},
                             {"shape", b.shape},
                             {"footprint", b.footprint},
                             {"ground_z", b.ground_z},
                             {"height_m", b.height_m},
                             {"tiles", b.tiles},
                             {"clean_area_m2", b.clean_area_m2},
                             {"export_area_m2", b.export_area_m2},
                             {"faces", b.faces},
                             {"clipped_faces", b.clipped_faces},
                             {"bbox", b.bbox},
                             {"planes", planes},
                             {"ungrouped_faces", b.ungrouped_faces},
                             {"attributes", attributes}});
    }
    ordered_json tiles = ordered_json::array();
    for (const CityTileTruth& t : truth.tiles)
    {
        tiles.push_back({{"name", t.name},
                         {"mesh", t.mesh_path.generic_string()},
                         {"square", t.square},
                         {"vertices", t.vertices},
                         {"faces", t.faces},
                         {"area_m2", t.area_m2},
                         {"buildings", t.buildings}});
    }
    const ordered_json root{{"crs", truth.crs},
                            {"footprint_crs", truth.footprint_crs},
                            {"srs_origin", truth.srs_origin},
                            {"extent", truth.extent},
                            {"mean_edge_length_m", truth.mean_edge_length_m},
                            {"noise_sigma_m", truth.noise_sigma_m},
                            {"total_area_m2", truth.total_area_m2},
                            {"ground_area_m2", truth.ground_area_m2},
                            {"metadata_xml", truth.metadata_xml.generic_string()},
                            {"footprints_geojson", truth.footprints_geojson.generic_string()},
                            {"footprints_gpkg", truth.footprints_gpkg.generic_string()},
                            {"buildings", buildings},
                            {"tiles", tiles}};
    return root.dump(2) + "\n";
}

}  // namespace citylod::gen

#pragma GCC diagnostic pop
