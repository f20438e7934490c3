#pragma once
// Small city fixtures for the tiler's tests: triangle soups of boxes and ground, cut into tiles
// exactly like a photogrammetry export (ContextCapture layout, metadata.xml), footprints as
// GeoJSON, and measurements (area, area-weighted centroid) to compare results.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/tiler/city.h"

namespace citylod::tiler::testing
{

using Tri = std::array<Vec3d, 3>;
using TriList = std::vector<Tri>;
using Polygon2 = std::vector<std::array<double, 2>>;

//! The RD New (EPSG:28992/7415) point the Delft-like fixtures are placed around.
inline constexpr std::array<double, 3> kDelftOrigin{84000.0, 447000.0, 0.0};
//! One triangle as OBJ text: the smallest valid tile.
inline constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

//! A regular grid of nu x nv cells on the parallelogram corner + [0,1]u + [0,1]v, two triangles
//! per cell, facing along u x v. Lattice points are computed from integers, so coordinates that
//! are multiples of a power of two come out exact and shared edges of grids match bit for bit.
void add_grid(TriList& out, const Vec3d& corner, const Vec3d& u, const Vec3d& v, int nu, int nv);

//! A building on a polygon footprint (counter-clockwise): walls of height \p height densified to
//! about \p edge, and a flat roof (ear-clipped, or a grid for axis-aligned rectangles).
void add_prism_building(TriList& out, const Polygon2& footprint, double base_z, double height,
                        double edge);

//! An axis-aligned box building with a gable roof along x (eaves at \p height, ridge \p ridge
//! higher), walls and roof densified on an exact lattice of \p edge.
void add_gable_building(TriList& out, double x0, double y0, double x1, double y1, double height,
                        double ridge, double edge);

//! Axis-aligned rectangle footprint, counter-clockwise.
[[nodiscard]] Polygon2 rectangle(double x0, double y0, double x1, double y1);
//! A rectangle of size w x d centred at (cx, cy), rotated by \p angle_deg.
[[nodiscard]] Polygon2 rotated_rectangle(double cx, double cy, double w, double d,
                                         double angle_deg);

struct TilingSpec
{
    double tile_size_m = 20.0;
    std::array<double, 2> grid_offset_m{0.0, 0.0};
    bool data_folder = true;
    //! Random move of each tile's copy of its border vertices along the border and in z.
    double border_jitter_m = 0.0;
    std::uint64_t seed = 7;
};

//! Cuts the soup at the tile borders (exactly: cut points from canonical edge endpoints) and
//! writes one OBJ per non-empty tile: dir/[Data/]Tile_+III_+JJJ/Tile_+III_+JJJ.obj.
//! \return the tile names written.
std::vector<std::string> write_tiles(const TriList& soup, const std::filesystem::path& dir,
                                     const TilingSpec& spec);

//! Writes the whole soup as one OBJ (17 significant digits).
void write_obj(const TriList& soup, const std::filesystem::path& file);

//! ContextCapture metadata.xml with <SRS> and, when \p origin is given, <SRSOrigin>.
void write_metadata(const std::filesystem::path& dir, const std::string& srs,
                    const std::array<double, 3>* origin);

struct FootprintFeature
{
    std::string id;
    Polygon2 outer;
    std::vector<Polygon2> holes;
    std::string name;  //!< an extra attribute
};

//! GeoJSON FeatureCollection with properties "id" and "name"; \p crs_urn empty = no crs member.
void write_geojson(const std::filesystem::path& file, const std::vector<FootprintFeature>& features,
                   const std::string& crs_urn, const std::array<double, 2>& offset = {0.0, 0.0});

void write_text(const std::filesystem::path& file, const std::string& text);

struct SurfaceMeasure
{
    double area = 0.0;
    Vec3d centroid{0.0, 0.0, 0.0};  //!< area-weighted, world coordinates
};

[[nodiscard]] SurfaceMeasure measure(const Mesh& mesh);
[[nodiscard]] SurfaceMeasure measure(const TriList& soup);
[[nodiscard]] double soup_area(const TriList& soup);

//! The same buildings, remainders and locks, vertex for vertex, from two opens of one city
//! (gtest assertions).
void expect_same_city(const City& reference, const City& other);

//! Connected components of a mesh (by shared vertices).
[[nodiscard]] int component_count(const Mesh& mesh);

//! Distance of (x, y) to a polygon's outline, and whether it is inside (even-odd).
[[nodiscard]] bool inside_or_on(const Polygon2& polygon, double x, double y, double tolerance);

//! A fresh folder under the temp dir, removed at destruction.
class ScratchDir
{
public:
    ScratchDir();
    ~ScratchDir();
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

}  // namespace citylod::tiler::testing
