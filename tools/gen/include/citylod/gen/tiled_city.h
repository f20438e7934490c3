#pragma once
//! \file tiled_city.h
//! A tiled, georeferenced city export with ground truth, for the tiler's and the scheduler's tests
//! and for the bundled sample city.
//!
//! write_tiled_city() builds one city surface (a ground TIN with holes at the footprints, and the
//! buildings standing on it, walls meeting the ground edge to edge), densifies it irregularly, adds
//! Gaussian noise along the normals, and writes it the way ContextCapture / DJI Terra do:
//!
//! \code
//!   out_dir/metadata.xml                          <SRS>EPSG:7415</SRS>,
//!   <SRSOrigin>x,y,z</SRSOrigin> out_dir/[Data/]Tile_+000_+001/Tile_+000_+001.obj       finest
//!   level (the only mesh by default) out_dir/[Data/]Tile_+000_+001/Tile_+000_+001_L16.obj optional
//!   coarser level (write_coarse_lod) out_dir/footprints.geojson, out_dir/footprints.gpkg    layer
//!   "footprints": id, shape, height_m out_dir/truth.json                                     the
//!   TiledCityTruth below, as JSON out_dir/truth/<id>_clean.obj, <id>_noisy.obj           optional
//!   (write_building_meshes)
//! \endcode
//!
//! Conventions the tiler can rely on:
//! - Tile `Tile_+III_+JJJ` (ContextCapture naming: sign and 3 digits or more) covers
//!   x in [grid_offset_m[0] + I * tile_size_m, grid_offset_m[0] + (I + 1) * tile_size_m], likewise
//!   y with J, in coordinates relative to SRSOrigin. Tile OBJ vertices are relative to SRSOrigin
//!   (add it to get CRS coordinates). Tiles that would be empty are not written.
//! - Triangles are clipped exactly at the tile borders (x = const, y = const lines), so every face
//!   of a tile lies inside its tile square. Each tile writes its own copy of the vertices on its
//!   border; with border_jitter_m > 0 each copy is moved by up to that amount (seeded, per tile),
//!   so neighbouring tiles share border vertices only approximately. With border_jitter_m = 0 the
//!   copies are bit-identical and face areas over all tiles sum to the untiled city's.
//! - Walls stand exactly on the footprint outline and the ground has holes exactly there (without
//!   noise); the ground meets the walls edge to edge (one connected surface), unless
//!   connect_ground is false (then the ground keeps its own copies of the outline vertices).
//! - Moving the tile grid (grid_offset_m) changes nothing but the clipping: the city surface, its
//!   noise and every truth value except `tiles` stay the same, so a building on a border can be
//!   compared with the same building inside a tile.
//! - Deterministic: the same spec gives the same bytes in every file.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/synth/building.h"

namespace citylod::gen
{

//! Where the buildings of a tiled city come from.
enum class CitySource
{
    synthetic,  //!< seeded synth shapes on a lattice of lots, plus deliberate border straddlers
    cityjson,   //!< the buildings of a CityJSON file (finest LoD), see cityjson.h
};

struct TiledCitySpec
{
    CitySource source = CitySource::synthetic;

    // --- tiling ---------------------------------------------------------------------------------
    //! Tiles of the city extent along x and y. 3 x 2 has two interior tile corners, so the default
    //! city has buildings on 2, 3 and 4 tiles; 2 x 2 has one corner (4 tiles wins over 3).
    int tiles_x = 3;
    int tiles_y = 2;
    double tile_size_m = 60.0;
    //! Moves the tile grid (not the city) by this much in x and y; tiles are added as needed to
    //! cover the city extent, named by their index in the moved grid (indices may be negative).
    std::array<double, 2> grid_offset_m{0.0, 0.0};
    bool data_folder = false;  //!< put the tile folders under out_dir/Data/ (as ContextCapture)
    bool write_coarse_lod = false;  //!< also write <tile>_L16.obj: the undensified (exact) surface
    //! Random displacement of each tile's copy of its border vertices, in metres: uniform in
    //! [-j, j] along the two axes of the border's own plane (y and z on an x = const border), so
    //! the copy stays on the border and inside the tile square.
    double border_jitter_m = 1e-5;
    //! Decimals of the OBJ coordinates; < 0 writes 17 significant digits (exact round trip).
    int obj_decimals = -1;

    // --- georeference ---------------------------------------------------------------------------
    std::string crs = "EPSG:7415";  //!< written to metadata.xml <SRS> (EPSG:7415, EPSG:32631, ...)
    //! <SRSOrigin>: the CRS position of the city's local (0, 0, 0), the city extent's south-west
    //! corner. Unset: (84000, 447000, 0) (RD New, Delft) for synthetic cities; for CityJSON the
    //! buildings' bbox minimum less ground_margin_m, floored to the metre, z = 0 (real heights).
    std::optional<std::array<double, 3>> srs_origin;
    //! CRS of the written footprints; empty: the horizontal part of `crs` (EPSG:7415 -> 28992).
    //! e.g. "EPSG:4326" (written lon/lat, traditional GIS order) to test reprojection.
    std::string footprint_crs;
    bool write_geojson = true;
    bool write_geopackage = true;

    // --- the city surface -----------------------------------------------------------------------
    double edge_length_m = 0.5;         //!< target edge length of the dense triangulation
    double ground_edge_length_m = 0.0;  //!< of the ground; 0 = edge_length_m
    double noise_ratio = 0.0;   //!< Gaussian sigma along the normal, fraction of mean edge length
    double jitter_ratio = 0.3;  //!< tangential jitter of the triangulation (synth's meaning)
    std::uint64_t seed = 1;
    bool connect_ground = true;  //!< ground and walls share the outline vertices
    //! Margin of ground around the buildings; the city extent is the tile grid for synthetic
    //! cities, and the buildings' bbox plus this margin, rounded up to whole tiles, for CityJSON.
    double ground_margin_m = 8.0;

    // --- synthetic buildings ---------------------------------------------------------------------
    //! Number of buildings; 0 fills every lot of the extent. The straddlers come first (one on
    //! each interior tile border, one on 4 tiles and one on 3 tiles per interior corner, as long as
    //! there are corners and borders), then seeded lots in seeded order.
    std::size_t building_count = 0;
    //! Shapes drawn for the lots (the straddlers on 3 tiles are l_shape). Closed, non-curved shapes
    //! only: flat, gable, hip, l_shape, dormers; others are rejected (bad_params).
    std::vector<synth::Shape> shapes{synth::Shape::flat, synth::Shape::gable, synth::Shape::hip,
                                     synth::Shape::l_shape, synth::Shape::dormers};
    double lot_size_m = 20.0;  //!< lattice of lots; a building fits in a lot whatever its yaw
    bool random_yaw =
        true;  //!< rotate lot buildings by a seeded angle (straddlers stay axis-aligned)

    // --- CityJSON buildings ----------------------------------------------------------------------
    std::filesystem::path cityjson;         //!< for CitySource::cityjson
    std::vector<std::string> building_ids;  //!< only these CityObjects (empty: all buildings)
    std::size_t max_buildings = 0;          //!< 0 = no limit (after building_ids, in id order)
    //! true keeps the real positions (the grid then covers them); false moves each building (by a
    //! translation in x and y only) onto a compact lattice with straddlers, like a synthetic city.
    bool keep_positions = false;

    // --- extra outputs
    // ----------------------------------------------------------------------------
    bool write_truth_json = true;
    bool write_building_meshes = false;  //!< truth/<id>_clean.obj and truth/<id>_noisy.obj (CRS)
};

//! bad_params with one line naming the field when the spec cannot work (tiles < 1, sizes <= 0,
//! curved or open shapes, unknown CRS, ...). Called by write_tiled_city.
[[nodiscard]] Status validate(const TiledCitySpec& spec);

//! A truth plane in the export CRS: normal . (x, y, z) + d = 0 with (x, y, z) absolute CRS
//! coordinates (SRSOrigin added), unit normal pointing out of the building.
struct CityTruthPlane
{
    Plane plane;
    double area_m2 = 0.0;   //!< clean surface area on the plane
    std::size_t faces = 0;  //!< dense (unclipped) faces on the plane
};

struct CityBuildingTruth
{
    std::string id;
    std::string shape;  //!< synth shape name, or "cityjson"
    //! Footprint outline(s) in the export CRS (x, y absolute), counter-clockwise, first point not
    //! repeated; one ring per polygon part, holes are not used.
    std::vector<std::vector<std::array<double, 2>>> footprint;
    double ground_z = 0.0;  //!< CRS height of the footprint (lowest wall bottom)
    double height_m = 0.0;  //!< roof top above ground_z
    //! Tiles holding a part of the building (positive area after clipping), sorted by name.
    std::vector<std::string> tiles;
    double clean_area_m2 = 0.0;  //!< area of the building's faces on the clean truth surface
    double export_area_m2 =
        0.0;                //!< area of its faces as exported (noisy, unclipped = clipped sum)
    std::size_t faces = 0;  //!< dense faces before clipping
    std::size_t clipped_faces = 0;  //!< faces written to the tiles (after clipping)
    std::array<double, 6> bbox{};   //!< minx,miny,minz,maxx,maxy,maxz of the exported faces, CRS
    std::vector<CityTruthPlane> planes;
    std::size_t ungrouped_faces = 0;  //!< faces on no truth plane (real data only)
    //! Footprint attributes as written to the layers (besides id), in field order.
    std::vector<std::pair<std::string, std::string>> attributes;
};

struct CityTileTruth
{
    std::string name;                 //!< "Tile_+000_+001"
    std::filesystem::path mesh_path;  //!< relative to out_dir
    std::array<double, 4> square{};   //!< minx,miny,maxx,maxy of the tile, CRS (absolute)
    std::size_t vertices = 0;
    std::size_t faces = 0;
    double area_m2 = 0.0;  //!< of the faces as computed before writing (no border jitter)
    std::vector<std::string> buildings;  //!< ids of the buildings with a part in the tile
};

struct TiledCityTruth
{
    std::string crs;
    std::string footprint_crs;
    std::array<double, 3> srs_origin{};
    std::array<double, 4> extent{};   //!< minx,miny,maxx,maxy of the city surface, CRS
    double mean_edge_length_m = 0.0;  //!< of the clean dense surface
    double noise_sigma_m = 0.0;
    double total_area_m2 = 0.0;  //!< exported surface (ground + buildings), untiled
    double ground_area_m2 = 0.0;
    std::vector<CityBuildingTruth> buildings;  //!< sorted by id
    std::vector<CityTileTruth> tiles;          //!< sorted by name
    std::filesystem::path metadata_xml;        //!< relative to out_dir
    std::filesystem::path footprints_geojson;  //!< relative; empty when not written
    std::filesystem::path footprints_gpkg;     //!< relative; empty when not written
};

//! Writes the tiled city into \p out_dir (created if missing), all or nothing: every file goes to a
//! temporary name and all are renamed into place once each is written (StagedFiles). Only then are
//! the tile folders (Tile_*) and tile files an earlier export left, and this one did not write,
//! removed, so the folder holds this city's tiles only; unrelated files are left alone.
//! \return the truth, or bad_params (see validate), io_error / parse_error (CityJSON input) naming
//! the file; on an error the folder is as it was.
[[nodiscard]] Result<TiledCityTruth> write_tiled_city(const TiledCitySpec& spec,
                                                      const std::filesystem::path& out_dir);

//! TiledCityTruth as the JSON written to truth.json (stable key order, full precision).
[[nodiscard]] std::string truth_to_json(const TiledCityTruth& truth);

}  // namespace citylod::gen
