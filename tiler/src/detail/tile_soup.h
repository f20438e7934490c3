#pragma once
// A tile as the tiler keeps it: a compact triangle soup in export coordinates (about 60 bytes per
// face, a fraction of an OpenMesh mesh), with the vertices on its open borders.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::tiler::detail
{

using Triangle = std::array<std::uint32_t, 3>;
using Box3 = std::array<double, 6>;  //!< minx,miny,minz,maxx,maxy,maxz

[[nodiscard]] Box3 empty_box();
void grow(Box3& box, const Vec3d& p);
void grow(Box3& box, const Box3& other);
[[nodiscard]] bool box_is_empty(const Box3& box);
//! The xy extents overlap (closed, with \p margin).
[[nodiscard]] bool boxes_overlap_xy(const Box3& a, const Box3& b, double margin);

struct TileSoup
{
    std::vector<Vec3d> points;  //!< export coordinates (welded seam positions once welded)
    std::vector<Triangle> triangles;
    std::vector<std::uint32_t> boundary_vertices;  //!< on an open border of the tile mesh, sorted
    Box3 bbox = empty_box();

    [[nodiscard]] std::size_t bytes() const;
};

//! Reads a tile with core's reader (cleaned and repaired as any mesh) into a soup.
[[nodiscard]] Result<TileSoup> load_tile_soup(const std::filesystem::path& path);

//! Sums over a tile for the derived defaults.
struct TileStats
{
    double edge_length_sum = 0.0;
    std::size_t edge_count = 0;  //!< triangle sides (inner edges counted twice)
    double area_sum = 0.0;
    std::size_t face_count = 0;
};

[[nodiscard]] TileStats tile_stats(const TileSoup& soup);

[[nodiscard]] double triangle_area(const Vec3d& a, const Vec3d& b, const Vec3d& c);

//! Triangles of a soup bucketed on a uniform xy grid, for "which triangles may touch this area".
class TriangleGrid
{
public:
    TriangleGrid() = default;
    explicit TriangleGrid(const TileSoup& soup);

    //! The triangles of the cells [minx,maxx] x [miny,maxy] touches (a superset of those whose
    //! xy bbox overlaps it), sorted, each once.
    [[nodiscard]] std::vector<std::uint32_t> query(double minx, double miny, double maxx,
                                                   double maxy) const;
    [[nodiscard]] std::size_t bytes() const;

private:
    friend class TileSpill;  // keeps grids with their tiles, bit for bit

    double x0_ = 0.0;
    double y0_ = 0.0;
    double cell_ = 1.0;
    int nx_ = 0;
    int ny_ = 0;
    std::vector<std::uint32_t> offsets_;
    std::vector<std::uint32_t> items_;
};

}  // namespace citylod::tiler::detail
