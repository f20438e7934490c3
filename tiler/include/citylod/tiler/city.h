#pragma once
//! \file city.h
//! The tiler's contract with the scheduler: open a city input (one mesh or a tiled export), learn
//! its georeference and its buildings cheaply, then load each building's mesh on demand.
//!
//! The scheduler never sees tiles or footprints directly: it iterates buildings() in their
//! deterministic order and calls load_building() from several threads. Peak memory grows with the
//! largest tile and building, not with the city, so a City holds only indexes, never all meshes.

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::tiler
{

//! Where the mesh coordinates are on Earth. A mesh point p (after adding mesh_origin) is at
//! `origin + p` in `crs`, unless `local` is set (no georeference; allowed only on request).
struct GeoReference
{
    std::string crs;      //!< as given: "EPSG:7415", a WKT, or "ENU:lat,lon"; empty when local
    std::string crs_wkt;  //!< the CRS as WKT (GDAL's export), empty when local
    int epsg = 0;         //!< EPSG code when the CRS has one, else 0
    std::array<double, 3> origin{0.0, 0.0, 0.0};  //!< offset of the export's coordinates in the CRS
    bool local = false;
    std::filesystem::path source;  //!< the sidecar or config the georeference came from
};

enum class SplitStrategy
{
    components,  //!< connected components after seam welding
    footprints,  //!< clipped by 2D building footprints read with GDAL/OGR
};

//! Everything the tiler needs to open a city; filled from the run config (or CLI flags).
struct CityInputSpec
{
    std::filesystem::path input;  //!< a mesh file or the folder of a tiled export
    //! Georeference from the config; overrides / completes the sidecars (empty = use sidecars).
    std::string crs;
    std::optional<std::array<double, 3>> origin;
    bool allow_local = false;  //!< accept an input without any georeference

    SplitStrategy split = SplitStrategy::components;
    std::filesystem::path footprints;  //!< GeoPackage, Shapefile, GeoJSON or FlatGeobuf
    std::string footprint_id_field;    //!< attribute holding the building id (empty: FID)
    double footprint_margin_m = 0.0;   //!< buffer of each footprint before clipping

    double weld_tolerance_m = 0.0;      //!< 0 = derived from the data (fraction of mean edge)
    double min_component_area_m2 = 0.0;  //!< smaller components are clutter (0 = derived)
    bool keep_small_components = false;
    bool split_ground = false;  //!< cut the terrain off by height above ground (components)

    std::vector<std::string> only_tiles;              //!< per-tile jobs: tiles whose buildings to list
    std::optional<std::array<double, 4>> only_bbox;  //!< minx,miny,maxx,maxy in the run CRS
};

//! One tile of the input (a single-mesh input is one tile named after the file).
struct TileRef
{
    std::string name;                     //!< e.g. "Tile_+000_+001"
    std::filesystem::path mesh_path;      //!< finest LOD file of the tile
    std::array<double, 6> bbox{};         //!< minx,miny,minz,maxx,maxy,maxz in the CRS
    std::size_t face_count = 0;
};

//! A building known from the index, before its mesh is loaded.
struct BuildingRef
{
    std::string id;                      //!< footprint id, or "c<k>" for component k
    std::string owner_tile;              //!< the single tile that owns it (see docs/tiler.md)
    std::vector<std::string> source_tiles;  //!< every tile it was built from, sorted
    std::array<double, 6> bbox{};        //!< minx,miny,minz,maxx,maxy,maxz in the CRS
    std::size_t face_estimate = 0;       //!< for cost estimates and memory budgeting
    //! Footprint attributes (name, value as text), in the footprint layer's field order.
    std::vector<std::pair<std::string, std::string>> attributes;
};

//! A loaded building: its mesh in a local frame whose origin (mesh_origin) is in the CRS.
struct BuildingMesh
{
    Mesh mesh;
    //! Per vertex: must not move (tile seams, footprint cuts shared with a neighbour).
    std::vector<char> locked_vertices;
};

//! An opened city input. Thread-safe for concurrent load_* calls after open().
class City
{
public:
    [[nodiscard]] static Result<std::shared_ptr<const City>> open(const CityInputSpec& spec);

    virtual ~City() = default;

    [[nodiscard]] virtual const GeoReference& georeference() const = 0;
    [[nodiscard]] virtual const std::vector<TileRef>& tiles() const = 0;
    //! The buildings selected by the spec, in a deterministic order (sorted by id).
    [[nodiscard]] virtual const std::vector<BuildingRef>& buildings() const = 0;

    //! Builds building `index` of buildings() from every tile it touches.
    [[nodiscard]] virtual Result<BuildingMesh> load_building(std::size_t index) const = 0;
    //! What is left of tile `tile_index` once its buildings are removed (terrain, vegetation).
    [[nodiscard]] virtual Result<BuildingMesh> load_remainder(std::size_t tile_index) const = 0;
};

}  // namespace citylod::tiler
