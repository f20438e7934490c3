#pragma once
// Seam welding across tile borders: the border vertices of neighbouring tiles that are within the
// tolerance of each other are merged into one canonical position, the same for every consumer
// (buildings, remainders, any job), so welded pieces from different tiles meet bit for bit.
//
// The weld streams: tiles enter a sweep in the order of their boxes' lowest x, each is paired only
// with the tiles its box touches that are still in the sweep, and a tile's welded vertices are
// handed out (and its border dropped) as soon as no later tile can reach its clusters. What is
// held at once is the sweep front (one column of a tile grid), not the city.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

#include "tile_soup.h"

namespace citylod::tiler::detail
{

struct SeamMember
{
    std::uint32_t tile = 0;
    std::uint32_t vertex = 0;  //!< index in the tile's soup
};

//! Border vertices of one tile: soup index (ascending) and position (export coordinates).
struct TileBorder
{
    std::vector<std::uint32_t> vertices;
    std::vector<Vec3d> positions;
};

//! A welded border vertex of a tile: its soup index, its cluster and the cluster's position (the
//! mean of its members, summed in (tile, vertex) order).
struct SeamVertex
{
    std::uint32_t vertex = 0;
    std::uint32_t cluster = 0;
    Vec3d position;
};

struct SeamWeldStats
{
    std::size_t clusters = 0;
    //! Clusters not welded because two of their vertices came from the same tile (the tolerance is
    //! too large for the data there): their vertices keep their positions.
    std::size_t ambiguous_clusters = 0;
    //! The most tiles whose borders were held at once, and their border vertices.
    std::size_t peak_tiles_held = 0;
    std::size_t peak_vertices_held = 0;
};

//! Reads a tile's border (called once per tile).
using BorderReader = std::function<TileBorder(std::size_t tile)>;
//! Takes a tile's welded vertices, sorted by vertex (called once per tile, maybe empty).
using SeamTileSink = std::function<void(std::size_t tile, std::vector<SeamVertex>&& seam)>;
//! Takes a welded cluster's members, sorted by (tile, vertex); may be empty (not wanted).
using SeamClusterSink =
    std::function<void(std::uint32_t cluster, std::span<const SeamMember> members)>;

//! Pairs each border vertex with its nearest border vertex of every other tile when the two are
//! mutually nearest and closer than \p tolerance_m, then merges the pairs transitively (a tile
//! corner joins four tiles). \p boxes are the tiles' boxes (export coordinates). Serial and in a
//! fixed order: cluster numbers and positions do not depend on the thread count.
SeamWeldStats weld_seams(std::span<const Box3> boxes, double tolerance_m, const BorderReader& read,
                         const SeamTileSink& emit_tile, const SeamClusterSink& emit_cluster);

//! The cluster of a tile vertex in its tile's welded vertices, or -1.
[[nodiscard]] std::int64_t seam_cluster(std::span<const SeamVertex> seam, std::uint32_t vertex);

}  // namespace citylod::tiler::detail
