#pragma once
// The decoded tiles of an open city, written once to an anonymous scratch file, so that a tile
// dropped from the bounded cache comes back with one read instead of a new parse and repair of its
// mesh file. The file is unlinked as soon as it is created: nothing is left behind, even after a
// crash, and it lives in the page cache (not the process's memory) while the system has room.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <mutex>
#include <optional>
#include <vector>

#include "seam_weld.h"
#include "tile_soup.h"

namespace citylod::tiler::detail
{

class TileSpill
{
public:
    //! \p tile_count slots, empty until put(); unusable (every get() empty) when no scratch file
    //! can be made in the system temp folder.
    explicit TileSpill(std::size_t tile_count);
    ~TileSpill();
    TileSpill(const TileSpill&) = delete;
    TileSpill& operator=(const TileSpill&) = delete;

    //! Appends \p soup as tile \p tile's record; false (and the tile stays unspilled) when the
    //! write fails or would leave less than 1 GiB or 5% of the file system free (the outputs'
    //! space comes first).
    bool put(std::size_t tile, const TileSoup& soup);

    //! The soup put for \p tile, bit for bit; empty when none was put or the read failed. Safe to
    //! call from several threads.
    [[nodiscard]] std::optional<TileSoup> get(std::size_t tile) const;

    [[nodiscard]] bool has(std::size_t tile) const;

    //! Keeps the grid derived from tile \p tile's welded soup (it costs more to build than the
    //! soup costs to read); false when the tile has no record, or a grid already, or the write
    //! fails.
    bool put_grid(std::size_t tile, const TriangleGrid& grid);

    //! The grid put for \p tile, bit for bit; empty when none was put or the read failed.
    [[nodiscard]] std::optional<TriangleGrid> get_grid(std::size_t tile) const;

    //! Keeps tile \p tile's border vertices from the open pass to the seam weld; false when the
    //! write fails (the caller keeps them then).
    bool put_border(std::size_t tile, const TileBorder& border);
    [[nodiscard]] std::optional<TileBorder> get_border(std::size_t tile) const;

    //! Keeps tile \p tile's welded border vertices for the run; false when the write fails.
    bool put_seam(std::size_t tile, const std::vector<SeamVertex>& seam);
    [[nodiscard]] std::optional<std::vector<SeamVertex>> get_seam(std::size_t tile) const;

private:
    struct Record
    {
        std::uint64_t offset = 0;
        std::uint64_t points = 0;
        std::uint64_t triangles = 0;
        std::uint64_t boundary = 0;
        Box3 bbox{};
        bool present = false;
        // The grid, once put: its scalars here, its arrays at grid_offset.
        bool has_grid = false;
        std::uint64_t grid_offset = 0;
        std::uint64_t grid_offsets = 0;
        std::uint64_t grid_items = 0;
        double grid_x0 = 0.0;
        double grid_y0 = 0.0;
        double grid_cell = 1.0;
        int grid_nx = 0;
        int grid_ny = 0;
        // The border (vertices, then positions) and the welded border, once put.
        bool has_border = false;
        std::uint64_t border_offset = 0;
        std::uint64_t border_vertices = 0;
        bool has_seam = false;
        std::uint64_t seam_offset = 0;
        std::uint64_t seam_vertices = 0;
    };

    //! Appends each part (data, bytes) in turn at the end of the file; the offset, or empty.
    //! The caller holds mutex_.
    [[nodiscard]] std::optional<std::uint64_t> append(
        std::initializer_list<std::pair<const void*, std::size_t>> parts);
    //! A copy of \p tile's record when its \p flag is set (and the file usable), taken under
    //! mutex_ so that the reads after it need no lock.
    [[nodiscard]] std::optional<Record> record_with(std::size_t tile, bool Record::*flag) const;
    //! Reads each part (data, bytes) in turn from \p offset on.
    [[nodiscard]] bool read_parts(std::uint64_t offset,
                                  std::initializer_list<std::pair<void*, std::size_t>> parts) const;

    int fd_ = -1;
    std::uint64_t end_ = 0;
    std::vector<Record> records_;
    mutable std::mutex mutex_;  // guards records_ and end_ against put() during get()
};

}  // namespace citylod::tiler::detail
