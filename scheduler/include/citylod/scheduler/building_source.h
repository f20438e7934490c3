#pragma once
//! \file building_source.h
//! The buildings a city writer (CityJSON, CityJSONSeq, 3D Tiles) goes through, a few at a time: a
//! city's meshes do not fit in memory together, so the writers ask for a building, write it and
//! let it go. What a writer needs of the whole city first (CityJSON's transform and extent, the
//! tileset's origin) comes from the LODs' bounding boxes, which a source keeps once seen.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/building_output.h"

namespace citylod::scheduler
{

//! Where one LOD's points lie: the mesh origin and the bounding box of the mesh-local points
//! (bounding_box of the mesh), so a point's CRS coordinate is georef.origin + origin + p.
struct LodBounds
{
    Vec3d origin{0.0, 0.0, 0.0};
    BoundingBox box;
};

//! Buildings in output order, loaded on demand.
class BuildingSource
{
public:
    BuildingSource() = default;
    BuildingSource(const BuildingSource&) = delete;
    BuildingSource& operator=(const BuildingSource&) = delete;
    virtual ~BuildingSource() = default;

    [[nodiscard]] virtual std::size_t size() const = 0;
    //! The id of building \p index without loading it (ids are checked before anything loads).
    [[nodiscard]] virtual const std::string& id(std::size_t index) const = 0;
    //! Building \p index with its LOD meshes; they stay alive as long as the returned pointer. The
    //! CityJSON writers call it from several threads at once (two buildings per thread of the
    //! arena in flight), the 3D Tiles writer one building at a time. \return the error of a
    //! building that cannot be read (io_error or parse_error naming its file).
    [[nodiscard]] virtual Result<std::shared_ptr<const BuildingOutput>> load(
        std::size_t index) const = 0;

    //! Every LOD's bounds of building \p index, finest first. The first call loads the building and
    //! checks it as the writers do (bad_params for a missing or empty mesh, a face_region of the
    //! wrong size, no LOD); later calls return the kept bounds without loading. From one thread
    //! only: the writers take every building's bounds before they load any in parallel.
    [[nodiscard]] Result<std::vector<LodBounds>> bounds(std::size_t index) const;

private:
    // A few numbers per LOD: what lets the writers that each need the whole city's extent first
    // load every building once for it rather than once per writer.
    mutable std::vector<std::optional<std::vector<LodBounds>>> bounds_;
};

//! Buildings the caller already holds (every mesh in memory): for small sets and tests.
class SpanBuildingSource final : public BuildingSource
{
public:
    explicit SpanBuildingSource(std::span<const BuildingOutput> buildings) : buildings_(buildings)
    {
    }

    [[nodiscard]] std::size_t size() const override { return buildings_.size(); }
    [[nodiscard]] const std::string& id(std::size_t index) const override
    {
        return buildings_[index].id;
    }
    //! A non-owning pointer into the span.
    [[nodiscard]] Result<std::shared_ptr<const BuildingOutput>> load(
        std::size_t index) const override;

private:
    std::span<const BuildingOutput> buildings_;
};

}  // namespace citylod::scheduler
