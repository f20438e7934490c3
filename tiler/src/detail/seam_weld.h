#pragma once
// Seam welding across tile borders: the border vertices of neighbouring tiles that are within the
// tolerance of each other are merged into one canonical position, the same for every consumer
// (buildings, remainders, any job), so welded pieces from different tiles meet bit for bit.

#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::tiler::detail
{

struct SeamMember
{
    std::uint32_t tile = 0;
    std::uint32_t vertex = 0;  //!< index in the tile's soup
};

//! Border vertices of one tile: soup index and position (export coordinates).
struct TileBorder
{
    std::vector<std::uint32_t> vertices;
    std::vector<Vec3d> positions;
};

struct SeamWeld
{
    //! Per cluster: its members sorted by (tile, vertex), and the canonical position (their mean).
    std::vector<std::vector<SeamMember>> clusters;
    std::vector<Vec3d> positions;
    //! Per tile: (vertex, cluster) sorted by vertex.
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> tile_vertices;
    //! Clusters not welded because two of their vertices came from the same tile (the tolerance is
    //! too large for the data there): their vertices keep their positions.
    std::size_t ambiguous_clusters = 0;
};

//! Pairs each border vertex with its nearest border vertex of every other tile when the two are
//! mutually nearest and closer than \p tolerance_m, then merges the pairs transitively (a tile
//! corner joins four tiles).
[[nodiscard]] SeamWeld weld_seams(const std::vector<TileBorder>& borders, double tolerance_m);

//! The cluster of a tile vertex, or -1.
[[nodiscard]] std::int64_t seam_cluster(const SeamWeld& weld, std::uint32_t tile,
                                        std::uint32_t vertex);

}  // namespace citylod::tiler::detail
