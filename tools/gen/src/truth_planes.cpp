#include "citylod/gen/truth_planes.h"

#include <nlohmann/json.hpp>

namespace citylod::gen
{

std::string truth_planes_json(const synth::SyntheticBuilding& building, const Vec3d& origin,
                              const std::vector<std::pair<std::string, std::string>>& info)
{
    std::vector<std::size_t> faces(building.planes.size(), 0);
    std::size_t ungrouped = 0;
    for (const int plane : building.face_plane)
    {
        if (plane < 0)
        {
            ++ungrouped;
        }
        else
        {
            ++faces[static_cast<std::size_t>(plane)];
        }
    }
    nlohmann::json planes = nlohmann::json::array();
    for (std::size_t p = 0; p < building.planes.size(); ++p)
    {
        const Vec3d& n = building.planes[p].plane.normal;
        // Adding 0.0 turns -0.0 into 0.0, so no "-0.0" reaches the file.
        planes.push_back({{"normal", {n[0] + 0.0, n[1] + 0.0, n[2] + 0.0}},
                          {"d", building.planes[p].plane.d - OpenMesh::dot(n, origin) + 0.0},
                          {"area", building.planes[p].area_m2},
                          {"faces", faces[p]}});
    }
    nlohmann::json root{{"planes", planes}, {"ungrouped_faces", ungrouped}};
    for (const auto& [key, value] : info)
    {
        root[key] = value;
    }
    return root.dump(2) + "\n";
}

}  // namespace citylod::gen
