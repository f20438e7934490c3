#pragma once
//! \file run_config.h
//! The run configuration of `citylod run`: one JSON document (docs/config.md, schema in
//! docs/config.schema.json) parsed into these structs. Defaults are the paper's values for the core
//! parameters (SimplifyParams) and documented choices for the rest.

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "citylod/core/metrics.h"
#include "citylod/core/simplify.h"

namespace citylod::config
{

enum class SplitStrategy
{
    components,  //!< connected components after seam welding
    footprints,  //!< clipped by 2D building footprints
};

//! Per building and LOD: obj, ply, glb. Per city, after the buildings (docs/outputs.md):
//! cityjson (city.city.json), cityjsonseq (city.city.jsonl), tiles3d (tiles/tileset.json).
enum class OutputFormat
{
    obj,
    ply,
    glb,
    cityjson,
    cityjsonseq,
    tiles3d,
};

//! How the .glb files are stored (docs/outputs.md): none (32-bit float positions), quantize
//! (KHR_mesh_quantization: 16-bit positions) or meshopt (quantize, then EXT_meshopt_compression
//! of every buffer view).
enum class GlbCompression
{
    none,
    quantize,
    meshopt,
};

[[nodiscard]] const char* to_string(SplitStrategy strategy);
[[nodiscard]] const char* to_string(OutputFormat format);
//! ".obj", ".ply", ".glb"; "" for the city formats.
[[nodiscard]] const char* extension(OutputFormat format);
//! obj, ply and glb: one file per building and LOD.
[[nodiscard]] bool is_mesh_format(OutputFormat format);

struct InputConfig
{
    //! A mesh file or the folder of a tiled export; relative paths are relative to the folder of
    //! the config file (RunConfig::base_dir).
    std::filesystem::path path;
};

struct GeoreferenceConfig
{
    //! "EPSG:nnnn", a WKT or "ENU:lat,lon"; empty = from the input's sidecars.
    std::string crs;
    //! Offset of the input's coordinates in the CRS; unset = from the sidecars (or 0).
    std::optional<std::array<double, 3>> origin;
    //! Accept an input without any georeference (outputs get no WGS84 boxes).
    bool allow_local = false;
};

struct SplitConfig
{
    SplitStrategy strategy = SplitStrategy::components;
    std::filesystem::path footprints;  //!< GeoPackage, Shapefile, GeoJSON or FlatGeobuf
    std::string id_field;              //!< footprint attribute holding the building id; empty = FID
    //! Buffer of each footprint before clipping. Not 0 by default: walls stand on their outline and
    //! noise puts them on both sides of it, so an exact cut splits every facade between the
    //! building and the terrain and locks the cut's vertices (the sample city's LODs kept 13,187
    //! vertices at 0 m, 1,736 at 0.5 m). A buffer never takes what lies in another footprint.
    double margin_m = 0.5;
    double weld_tolerance_m = 0.0;       //!< seam welding; 0 = derived from the data
    double min_component_area_m2 = 0.0;  //!< smaller components are clutter; 0 = derived
    bool keep_small_components = false;
    bool split_ground = false;  //!< cut the terrain off by height above ground (components)
};

struct OutputConfig
{
    //! Output folder; relative paths are relative to RunConfig::base_dir.
    std::filesystem::path folder = "out";
    //! One mesh per building and LOD in each mesh format (the first is the manifest's `file`),
    //! and the city files of the city formats.
    std::vector<OutputFormat> formats{OutputFormat::obj};
    bool ply_binary = true;  //!< PLY only: binary little endian (doubles), else ASCII
    //! Every .glb of the run: the per-building and tile meshes and the 3D Tiles content.
    GlbCompression glb_compression = GlbCompression::none;
    //! Reassemble each input tile from its buildings' LODs and its simplified terrain remainder.
    bool tiles = true;
    //! Also one mesh per LOD for the whole run (city/lodK.obj, .ply), streamed from the tiles'
    //! meshes in the frame of the first tile (docs/outputs.md); needs `tiles` and obj or ply.
    bool city_mesh = false;
};

struct LimitsConfig
{
    //! Wall-clock limit for one building; 0 = none. Checked between the core's stages.
    double building_seconds = 0.0;
    //! Estimated memory limit for one building (from its face count); 0 = none.
    double building_memory_mb = 0.0;
};

//! Which part of the city this job builds (per-tile LOD jobs). Not part of the run id: jobs over
//! disjoint selections merge into the manifest of the whole city.
struct SelectConfig
{
    std::vector<std::string> tiles;             //!< tile names; empty = every tile
    std::optional<std::array<double, 4>> bbox;  //!< minx, miny, maxx, maxy in the run CRS
};

struct RunConfig
{
    InputConfig input;
    GeoreferenceConfig georeference;
    SplitConfig split;
    SimplifyParams simplify;  //!< the paper's defaults
    //! How each LOD's error against the input is measured (the manifest's lods[].error). Chosen by
    //! us: 2,000 samples at least (the core's default, 200,000, is for evaluations), so measuring
    //! costs about what simplifying does; a building of more faces gets one sample per face.
    ErrorParams metrics{.samples = 0, .min_samples = 2'000, .seed = 1};
    //! The LOD chain taken in one collapse pass; numbered from finest (lod0) to coarsest.
    std::vector<LodTarget> lods{{LodTarget::Kind::ratio, 0.1}, {LodTarget::Kind::automatic, 0.0}};
    OutputConfig output;
    std::optional<int> threads;   //!< unset = SLURM_CPUS_PER_TASK when set, else all cores
    double memory_budget_mb = 0;  //!< buildings in flight stay under this; 0 = half the RAM
    //! Decoded tiles kept for the next building (MB); the rest are read back from the run's scratch
    //! file. On top of memory_budget_mb; 0 keeps only the tile last used.
    double tile_cache_mb = 64;
    LimitsConfig limits;
    //! Retry a building whose simplification fails with the plain Garland-Heckbert quadric and no
    //! segmentation.
    bool fallback_gh = true;
    //! Shards of a cluster run (citylod plan); 0 = sized from the city.
    int shards = 0;
    SelectConfig select;

    //! Folder relative paths are resolved against (the config file's folder); not serialized.
    std::filesystem::path base_dir;

    //! \p path made absolute against base_dir (unchanged when already absolute or empty).
    [[nodiscard]] std::filesystem::path resolve(const std::filesystem::path& path) const;
};

}  // namespace citylod::config
