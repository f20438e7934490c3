#pragma once
// The City behind City::open: the index built by one pass over the tiles, and the loaders.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "citylod/tiler/city.h"

#include "building_soup.h"
#include "cells.h"
#include "footprints.h"
#include "seam_weld.h"
#include "terrain.h"
#include "tile_cache.h"
#include "tile_soup.h"
#include "tile_spill.h"

namespace citylod::tiler::detail
{

//! A tile as the loaders use it: the welded soup plus what the strategy derives from it.
struct TileData
{
    TileSoup soup;
    // components: per face its tile component (-1 ground); faces grouped by component (CSR);
    // per vertex whether its faces belong to more than one component (or to the ground).
    std::vector<std::int32_t> component;
    std::vector<std::uint32_t> component_offsets;
    std::vector<std::uint32_t> component_faces;
    std::vector<char> vertex_mixed;
    // footprints: the triangles on an xy grid.
    TriangleGrid grid;
    //! Its welded border vertices (positions already applied to the soup), sorted by vertex.
    std::vector<SeamVertex> seam;

    [[nodiscard]] std::size_t bytes() const;
};

//! A building of the whole city (before the per-tile selection).
struct BuildingEntry
{
    BuildingRef ref;
    std::vector<std::uint32_t> tiles;  //!< indices of the source tiles
    Box3 box = empty_box();            //!< export coordinates
    // components: its tile components, (tile, component) sorted.
    std::vector<std::pair<std::uint32_t, std::int32_t>> parts;
};

class CityImpl final : public City
{
public:
    [[nodiscard]] static Result<std::shared_ptr<const City>> create(const CityInputSpec& spec);

    [[nodiscard]] const GeoReference& georeference() const override { return georef_; }
    [[nodiscard]] const std::vector<TileRef>& tiles() const override { return tiles_; }
    [[nodiscard]] const std::vector<BuildingRef>& buildings() const override { return listed_; }
    [[nodiscard]] const std::vector<std::string>& warnings() const override { return warnings_; }
    [[nodiscard]] double weld_tolerance_m() const override { return weld_tolerance_; }

    [[nodiscard]] Result<BuildingMesh> load_building(std::size_t index) const override;
    [[nodiscard]] Result<BuildingMesh> load_remainder(std::size_t tile_index) const override;

private:
    Status index_tiles();
    //! The pass over the tiles: statistics into \p total, borders the scratch file cannot take
    //! into \p borders, decoded tiles within the cache budget into \p kept.
    Status read_tiles(TileStats& total, std::vector<std::optional<TileBorder>>& borders,
                      std::vector<std::shared_ptr<TileSoup>>& kept);
    //! Welds, derives and caches the tiles of \p kept (emptied).
    Status cache_derived(std::vector<std::shared_ptr<TileSoup>>& kept);
    Status check_overlaps(double mean_edge_m);
    Status index_components();
    Status index_footprints();
    void select_buildings(std::vector<BuildingEntry> all);
    [[nodiscard]] std::string owner_tile(double x, double y) const;
    [[nodiscard]] Result<std::shared_ptr<const TileData>> decode(std::size_t tile) const;
    void derive(TileData& data) const;
    Status weld(std::vector<std::optional<TileBorder>>& unspilled_borders);
    [[nodiscard]] Result<std::vector<SeamVertex>> seam_of(std::size_t tile) const;
    [[nodiscard]] Status apply_weld(std::size_t tile, TileData& data) const;

    [[nodiscard]] Result<BuildingMesh> load_component_building(const BuildingEntry& entry) const;
    [[nodiscard]] Result<BuildingMesh> load_footprint_building(const BuildingEntry& entry,
                                                               std::int32_t index) const;
    [[nodiscard]] Result<BuildingMesh> load_component_remainder(std::size_t tile) const;
    [[nodiscard]] Result<BuildingMesh> load_footprint_remainder(std::size_t tile) const;
    [[nodiscard]] Result<std::shared_ptr<const TileData>> tile(std::size_t index) const;

    CityInputSpec spec_;
    GeoReference georef_;
    std::vector<TileRef> tiles_;
    std::vector<Box3> tile_boxes_;  //!< export coordinates
    std::vector<BuildingEntry> all_;
    std::vector<std::uint32_t> listed_index_;  //!< listed_[k] is all_[listed_index_[k]]
    std::vector<BuildingRef> listed_;
    std::vector<std::string> warnings_;
    double weld_tolerance_ = 0.0;
    SeamWeldStats weld_stats_;
    //! Welded border vertices of the tiles the scratch file could not take (usually none).
    std::vector<std::vector<SeamVertex>> unspilled_seams_;
    std::vector<char> seam_spilled_;
    // components, while indexing only: the weld's clusters' members (CSR by cluster).
    std::vector<std::uint32_t> cluster_member_offsets_;
    std::vector<SeamMember> cluster_members_;
    TerrainGrid terrain_;
    std::unique_ptr<TileCache<TileData>> cache_;
    //! Every tile as read by the open pass (unwelded): what a cache miss reads back.
    std::unique_ptr<TileSpill> spill_;
    double clutter_area_ = 0.0;

    // components: per tile, per tile component: the building (index in all_), or -1 (clutter).
    std::vector<std::vector<std::int32_t>> component_building_;
    //! components: per seam cluster, whether it joins faces of different owners.
    std::vector<bool> cluster_shared_;
    // footprints
    std::vector<Footprint> footprints_;  //!< parallel to all_
    CellIndex cells_;
};

}  // namespace citylod::tiler::detail
