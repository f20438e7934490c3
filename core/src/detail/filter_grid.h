#pragma once
// A hashed uniform grid over face centroids for the isotropic geometric neighbourhood: cells of the
// query radius, hashed into a power-of-two table, so memory follows the face count and not the
// bounding volume. Rebuilt (serially, linear) for every geometric iteration into reused arrays.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

#include "detail/filter_geometry.h"

namespace citylod::detail
{

class FaceGrid
{
public:
    // Fills the grid with the alive faces' centroids; cell_size > 0. Allocates only when the face
    // count grows past what an earlier build held.
    void build(std::span<const FaceGeometry> faces, std::span<const std::uint8_t> alive,
               double cell_size);

    // Calls visit(face) for every face whose centroid lies in one of the 27 cells around p, each
    // face once, in a fixed order (cells in x-y-z order, faces ascending inside a cell). The caller
    // filters by distance.
    template <class Visit>
    void for_each_candidate(const Vec3d& p, const Visit& visit) const
    {
        const std::array<std::int64_t, 3> cell = cell_of(p);
        for (std::int64_t dx = -1; dx <= 1; ++dx)
        {
            for (std::int64_t dy = -1; dy <= 1; ++dy)
            {
                for (std::int64_t dz = -1; dz <= 1; ++dz)
                {
                    // Other cells may share the bucket: the cell key tells them apart, so a face is
                    // visited for its own cell only.
                    const std::uint64_t key = pack({cell[0] + dx, cell[1] + dy, cell[2] + dz});
                    const std::uint64_t bucket = bucket_of(key);
                    const std::uint32_t end = bucket_begin_[bucket + 1];
                    for (std::uint32_t k = bucket_begin_[bucket]; k != end; ++k)
                    {
                        if (entries_[k].key == key)
                        {
                            visit(entries_[k].face);
                        }
                    }
                }
            }
        }
    }

private:
    struct Entry
    {
        std::uint64_t key;
        std::uint32_t face;
    };

    [[nodiscard]] std::array<std::int64_t, 3> cell_of(const Vec3d& p) const
    {
        return {static_cast<std::int64_t>(std::floor(p[0] * inverse_cell_)),
                static_cast<std::int64_t>(std::floor(p[1] * inverse_cell_)),
                static_cast<std::int64_t>(std::floor(p[2] * inverse_cell_))};
    }
    // 21 bits per axis: cells that far apart never meet in one query, so the wrap is harmless (a
    // far face with the same key is rejected by the caller's distance test, and matches one cell
    // only).
    [[nodiscard]] static std::uint64_t pack(const std::array<std::int64_t, 3>& cell)
    {
        constexpr std::uint64_t kMask = (1ULL << 21) - 1;
        return ((static_cast<std::uint64_t>(cell[0]) & kMask) << 42) |
               ((static_cast<std::uint64_t>(cell[1]) & kMask) << 21) |
               (static_cast<std::uint64_t>(cell[2]) & kMask);
    }
    [[nodiscard]] std::uint64_t bucket_of(std::uint64_t key) const
    {
        key ^= key >> 31;
        key *= 0x9E3779B97F4A7C15ULL;
        key ^= key >> 29;
        return key & mask_;
    }

    double inverse_cell_ = 1.0;
    std::uint64_t mask_ = 0;
    std::vector<std::uint32_t> bucket_begin_;  // table size + 1
    std::vector<Entry> entries_;               // alive faces, grouped by bucket, ascending inside
    std::vector<std::uint64_t> face_key_;      // scratch: cell key per face
};

}  // namespace citylod::detail
