#include "citylod/scheduler/building_source.h"

#include "detail/output_surfaces.h"

namespace citylod::scheduler
{

Result<std::vector<LodBounds>> BuildingSource::bounds(std::size_t index) const
{
    if (bounds_.size() != size())
    {
        bounds_.resize(size());
    }
    if (bounds_[index])
    {
        return *bounds_[index];
    }
    auto building = load(index);
    if (!building)
    {
        return building.status;
    }
    if (Status checked = detail::check_building(**building); !checked)
    {
        return checked;
    }
    std::vector<LodBounds> lods;
    lods.reserve((*building)->lods.size());
    for (const LodOutput& lod : (*building)->lods)
    {
        lods.push_back({mesh_origin(*lod.mesh), bounding_box(*lod.mesh)});
    }
    bounds_[index] = lods;
    return lods;
}

Result<std::shared_ptr<const BuildingOutput>> SpanBuildingSource::load(std::size_t index) const
{
    // Aliasing an empty owner: the span's caller keeps the building alive.
    return std::shared_ptr<const BuildingOutput>(std::shared_ptr<const BuildingOutput>(),
                                                 &buildings_[index]);
}

}  // namespace citylod::scheduler
