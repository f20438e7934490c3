#pragma once
// The ok buildings of a manifest as a BuildingSource: what the city outputs need of each building
// without its meshes (id, frame, attributes, errors, the report's input) is read from the manifest
// up front; the LOD meshes are read from the building's surfaces file when a writer loads it.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "citylod/core/status.h"
#include "citylod/scheduler/building_source.h"

namespace citylod::scheduler::detail
{

struct ManifestBuilding
{
    std::string id;
    std::string surfaces;  //!< relative to the output folder
    Vec3d frame{0.0, 0.0, 0.0};
    std::vector<std::pair<std::string, std::string>> attributes;
    std::vector<LodError> errors;  //!< per LOD of the manifest entry
    //! Empty: the entry has none (made before the report showed the input).
    std::string input_view;
    std::size_t input_vertices = 0;
    std::size_t input_faces = 0;
    std::string where;  //!< the entry's JSON path, for messages
};

class ManifestBuildings final : public BuildingSource
{
public:
    explicit ManifestBuildings(std::filesystem::path out_dir) : out_dir_(std::move(out_dir)) {}

    //! Takes the ok entries of \p manifest["buildings"], in order. \return parse_error naming the
    //! JSON path of an entry without a surfaces file, an origin or an LOD list.
    [[nodiscard]] Status read(const nlohmann::ordered_json& manifest);

    [[nodiscard]] std::size_t size() const override { return buildings_.size(); }
    [[nodiscard]] const std::string& id(std::size_t index) const override
    {
        return buildings_[index].id;
    }
    //! Reads the surfaces file. \return its io_error or parse_error, or parse_error naming the
    //! entry's lods when the file holds another number of LODs.
    [[nodiscard]] Result<std::shared_ptr<const BuildingOutput>> load(
        std::size_t index) const override;

    [[nodiscard]] const ManifestBuilding& entry(std::size_t index) const
    {
        return buildings_[index];
    }

private:
    std::filesystem::path out_dir_;
    std::vector<ManifestBuilding> buildings_;
};

}  // namespace citylod::scheduler::detail
