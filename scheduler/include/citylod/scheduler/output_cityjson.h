#pragma once
//! \file output_cityjson.h
//! CityJSON 2.0 output: one file for the run (`city.city.json`) or CityJSONSeq (`city.city.jsonl`,
//! the CityJSON header object on the first line, then one CityJSONFeature per building per line).
//! See docs/outputs.md for the geometry, semantics and vertex rules.

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/status.h"
#include "citylod/scheduler/building_output.h"
#include "citylod/scheduler/building_source.h"
#include "citylod/tiler/city.h"

namespace citylod::scheduler
{

//! Which LOD of BuildingOutput::lods is written, under which CityJSON "lod" value.
struct CityJsonLod
{
    int index = -1;             //!< into BuildingOutput::lods; negative counts from the end
    std::string label = "2.2";  //!< one of the CityJSON LoD values ("2.2", "1.3", ...)
};

struct CityJsonOptions
{
    //! One geometry per entry on every Building; empty = the coarsest LOD as "2.2".
    std::vector<CityJsonLod> lods;
    //! Vertex quantisation step (the transform's scale), in CRS units.
    double scale_m = 0.001;
    //! The transform's translate, in the CRS. Default: the buildings' bbox minimum floored to whole
    //! metres. Give the run's own value (e.g. from the BuildingRef bboxes) when outputs of
    //! separate jobs must share one vertex grid.
    std::optional<std::array<double, 3>> translate;
    SurfaceParams surfaces;
    //! Write `Solid` when the written LOD is one closed, outward-oriented 2-manifold shell
    //! (else `MultiSurface`); false always writes MultiSurface.
    bool solids = true;
    //! metadata.title; empty = none.
    std::string title;
};

//! What was written (for the manifest and the logs).
struct CityJsonReport
{
    std::size_t buildings = 0;
    std::size_t geometries = 0;
    std::size_t solids = 0;           //!< geometries written as Solid
    std::size_t multi_surfaces = 0;   //!< geometries written as MultiSurface
    std::size_t polygons = 0;         //!< surfaces written
    std::size_t merged_polygons = 0;  //!< polygons made of more than one triangle
    std::size_t polygons_with_holes = 0;
    //! Regions written as their triangles: not planar within planarity_tolerance_m, or a boundary
    //! that does not form one outer ring with holes (pinched).
    std::size_t regions_split = 0;
    std::size_t vertices = 0;  //!< distinct quantised vertices
    //! Faces lost because quantisation collapsed them (edges shorter than scale_m).
    std::size_t degenerate_faces_dropped = 0;
};

//! \return bad_params (bad option, unknown LoD label, LOD index out of range, missing mesh, a
//! face_region of the wrong size, empty id or duplicate ids) or io_error naming \p path; the file
//! is written atomically, so a failure leaves no partial output.
[[nodiscard]] Result<CityJsonReport> write_cityjson(const std::filesystem::path& path,
                                                    std::span<const BuildingOutput> buildings,
                                                    const tiler::GeoReference& georef,
                                                    const CityJsonOptions& options = {});

//! write_cityjson with one building in memory at a time: the buildings' bounds first (loading
//! each once, unless \p buildings already keeps them), then each building loaded, written to the
//! file and released. Only the shared vertex list grows with the city. Same bytes and errors as
//! the overload above given the same buildings.
[[nodiscard]] Result<CityJsonReport> write_cityjson(const std::filesystem::path& path,
                                                    const BuildingSource& buildings,
                                                    const tiler::GeoReference& georef,
                                                    const CityJsonOptions& options = {});

//! CityJSONSeq (`.city.jsonl`): every feature's vertices are local to the feature and quantised
//! with the header's transform. Same errors as write_cityjson.
[[nodiscard]] Result<CityJsonReport> write_cityjson_seq(const std::filesystem::path& path,
                                                        std::span<const BuildingOutput> buildings,
                                                        const tiler::GeoReference& georef,
                                                        const CityJsonOptions& options = {});

//! write_cityjson_seq with one building in memory at a time (as the write_cityjson overload).
[[nodiscard]] Result<CityJsonReport> write_cityjson_seq(const std::filesystem::path& path,
                                                        const BuildingSource& buildings,
                                                        const tiler::GeoReference& georef,
                                                        const CityJsonOptions& options = {});

// Streaming use: the scheduler can encode each building as it finishes and keep only the text.

//! CityJSON's `transform`: CRS = translate + scale * integer vertex.
struct CityJsonTransform
{
    std::array<double, 3> scale{0.001, 0.001, 0.001};
    std::array<double, 3> translate{0.0, 0.0, 0.0};
};

//! One building as a CityJSONFeature on one line (no newline), its vertices local to the feature.
//! Adds its counts to \p report when given. Errors as write_cityjson.
[[nodiscard]] Result<std::string> encode_cityjson_feature(const BuildingOutput& building,
                                                          const tiler::GeoReference& georef,
                                                          const CityJsonTransform& transform,
                                                          const CityJsonOptions& options = {},
                                                          CityJsonReport* report = nullptr);

//! The first line of a CityJSONSeq file (a CityJSON object with empty CityObjects and vertices).
[[nodiscard]] std::string encode_cityjson_seq_header(const tiler::GeoReference& georef,
                                                     const CityJsonTransform& transform,
                                                     const CityJsonOptions& options = {});

//! Writes \p header and \p features as a CityJSONSeq file (atomic).
[[nodiscard]] Status write_cityjson_seq_lines(const std::filesystem::path& path,
                                              std::string_view header,
                                              std::span<const std::string> features);

//! Merges feature lines made with one transform into a single CityJSON file (atomic): vertices
//! shared between buildings are written once. \return parse_error when a line is not a
//! CityJSONFeature of this writer, io_error naming \p path.
[[nodiscard]] Status write_cityjson_from_features(const std::filesystem::path& path,
                                                  std::string_view header,
                                                  std::span<const std::string> features);

//! "https://www.opengis.net/def/crs/EPSG/0/<code>" for georef.epsg > 0, else empty.
[[nodiscard]] std::string reference_system_uri(const tiler::GeoReference& georef);

}  // namespace citylod::scheduler
