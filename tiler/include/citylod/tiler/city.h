#pragma once
//! \file city.h
//! The tiler's contract with the scheduler: open a city input (one mesh or a tiled export), learn
//! its georeference and its buildings cheaply, then load each building's mesh on demand.
//!
//! The scheduler never sees tiles or footprints directly: it iterates buildings() in their
//! deterministic order and calls load_building() from several threads. Peak memory grows with the
//! largest tile and building, not with the city, so a City holds only indexes (and a bounded cache
//! of tiles), never all meshes. docs/tiler.md describes the inputs recognised, the sidecar
//! precedence, the seam welding, the ownership rule and the clipping.
//!
//! Frames: the tile files hold "export coordinates"; a point p of a tile file is at
//! `georeference().origin + p` in the CRS. Everything a City returns (TileRef::bbox,
//! BuildingRef::bbox and reference_point, BuildingMesh) is in the CRS itself: the mesh of a
//! BuildingMesh has its mesh_origin() in the CRS, so point + mesh_origin is a CRS position.

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/io.h"
#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::tiler
{

//! Where the mesh coordinates are on Earth: a point p of the input's files is at `origin + p` in
//! `crs`, unless `local` is set (no georeference; allowed only on request).
struct GeoReference
{
    std::string crs;      //!< as given: "EPSG:7415", a WKT, or "ENU:lat,lon"; empty when local
    std::string crs_wkt;  //!< the CRS as WKT (GDAL's export), empty when local or ENU
    int epsg = 0;         //!< EPSG code when the CRS has one, else 0
    std::array<double, 3> origin{0.0, 0.0, 0.0};  //!< offset of the export's coordinates in the CRS
    bool local = false;
    std::filesystem::path source;  //!< the sidecar or config the georeference came from
    //! ENU frames only ("ENU:lat,lon"): the tangent point (degrees, height 0 on the ellipsoid).
    bool enu = false;
    double enu_lat_deg = 0.0;
    double enu_lon_deg = 0.0;
};

enum class SplitStrategy
{
    components,  //!< connected components after seam welding
    footprints,  //!< clipped by 2D building footprints read with GDAL/OGR
};

[[nodiscard]] const char* to_string(SplitStrategy strategy);

//! Everything the tiler needs to open a city; filled from the run config (or CLI flags).
struct CityInputSpec
{
    std::filesystem::path input;  //!< a mesh file or the folder of a tiled export
    //! Georeference from the config; completes the sidecars, and must agree with them where both
    //! give a value (empty / unset = use the sidecars).
    std::string crs;
    std::optional<std::array<double, 3>> origin;
    bool allow_local = false;  //!< accept an input without any georeference

    SplitStrategy split = SplitStrategy::components;
    std::filesystem::path footprints;  //!< GeoPackage, Shapefile, GeoJSON or FlatGeobuf
    std::string footprint_id_field;    //!< attribute holding the building id (empty: FID)
    double footprint_margin_m = 0.0;   //!< buffer of each footprint before clipping

    //! Seam welding across tile borders; 0 = derived from the data (kWeldEdgeFraction of the mean
    //! edge length of the tiles).
    double weld_tolerance_m = 0.0;
    //! Components smaller than this are clutter (0 = derived: kClutterFaceAreas mean face areas).
    double min_component_area_m2 = 0.0;
    //! Clutter goes to the tile remainders instead of being dropped.
    bool keep_small_components = false;
    bool split_ground = false;  //!< cut the terrain off by height above ground (components)
    //! Ground rule of split_ground: a face is ground when its corners are at most ground_height_m
    //! above the terrain and its normal is within ground_max_slope_deg of vertical. The terrain is
    //! a morphological opening (window ground_window_m) of the lowest point per ground_cell_m cell.
    double ground_height_m = 0.5;
    double ground_max_slope_deg = 50.0;
    double ground_window_m = 30.0;
    double ground_cell_m = 1.0;

    //! Memory for decoded tiles kept between load calls (least recently used are dropped; a
    //! dropped tile is read back from the open pass's scratch file, which is cheap, so this stays
    //! small: peak memory does not grow with the number of tiles).
    std::size_t tile_cache_bytes = std::size_t{64} << 20U;

    std::vector<std::string> only_tiles;  //!< per-tile jobs: tiles whose buildings to list
    std::optional<std::array<double, 4>> only_bbox;  //!< minx,miny,maxx,maxy in the run CRS
};

//! Derived defaults (docs/tiler.md): seam weld tolerance as a fraction of the mean edge length.
inline constexpr double kWeldEdgeFraction = 0.1;
//! Derived clutter threshold, in mean face areas of the city.
inline constexpr double kClutterFaceAreas = 20.0;

//! bad_params naming the field when a value is impossible (negative, not finite, empty input,
//! footprints strategy without a footprint file, ...). City::open calls it.
[[nodiscard]] Status validate(const CityInputSpec& spec);

//! One tile of the input (a single-mesh input is one tile named after the file).
struct TileRef
{
    std::string name;                 //!< e.g. "Tile_+000_+001"
    std::filesystem::path mesh_path;  //!< finest LOD file of the tile
    std::array<double, 6> bbox{};     //!< minx,miny,minz,maxx,maxy,maxz in the CRS
    std::size_t face_count = 0;
};

//! A building known from the index, before its mesh is loaded.
struct BuildingRef
{
    std::string id;                         //!< footprint id, or "c<k>" for component k
    std::string owner_tile;                 //!< the single tile that owns it (see docs/tiler.md)
    std::vector<std::string> source_tiles;  //!< every tile it is built from, sorted
    //! minx,miny,minz,maxx,maxy,maxz in the CRS (footprints: the footprint's extent in x and y,
    //! the z range of the faces whose centre is inside it).
    std::array<double, 6> bbox{};
    std::size_t face_estimate = 0;  //!< for cost estimates and memory budgeting
    //! Footprint attributes (name, value as text), in the footprint layer's field order.
    std::vector<std::pair<std::string, std::string>> attributes;
    //! The point that decides the owner tile (x, y in the CRS; z is the bbox's minimum).
    std::array<double, 3> reference_point{};
};

//! A loaded building: its mesh in a local frame whose origin (mesh_origin) is in the CRS.
struct BuildingMesh
{
    Mesh mesh;
    //! Per vertex: must not move (tile seams, footprint cuts shared with a neighbour).
    std::vector<char> locked_vertices;
    //! What the mesh builder repaired when the pieces were assembled.
    LoadReport report;
};

//! An opened city input. Thread-safe for concurrent load_* calls after open().
class City
{
public:
    //! Reads every tile once (one at a time) to index the city. \return the city, or a status
    //! with one line naming the file and the problem (missing input, no tiles, missing or
    //! contradictory georeference, unreadable footprints, ...).
    [[nodiscard]] static Result<std::shared_ptr<const City>> open(const CityInputSpec& spec);

    City() = default;
    City(const City&) = delete;
    City& operator=(const City&) = delete;
    virtual ~City() = default;

    [[nodiscard]] virtual const GeoReference& georeference() const = 0;
    //! Every tile of the input, sorted by name (also for per-tile jobs).
    [[nodiscard]] virtual const std::vector<TileRef>& tiles() const = 0;
    //! The buildings selected by the spec, in a deterministic order (sorted by id).
    [[nodiscard]] virtual const std::vector<BuildingRef>& buildings() const = 0;
    //! One line per thing worth telling that did not stop the city from opening (footprints made
    //! valid or skipped, ambiguous seam vertices left unwelded, ...).
    [[nodiscard]] virtual const std::vector<std::string>& warnings() const = 0;
    //! The seam weld tolerance in use (given or derived), in metres.
    [[nodiscard]] virtual double weld_tolerance_m() const = 0;

    //! Builds building `index` of buildings() from every tile it touches.
    [[nodiscard]] virtual Result<BuildingMesh> load_building(std::size_t index) const = 0;
    //! What is left of tile `tile_index` once its buildings are removed (terrain, vegetation); its
    //! vertices on the tile border and those shared with buildings are locked. May have no face.
    [[nodiscard]] virtual Result<BuildingMesh> load_remainder(std::size_t tile_index) const = 0;
};

}  // namespace citylod::tiler
