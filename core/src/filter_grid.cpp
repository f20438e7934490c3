#include "detail/filter_grid.h"

#include <algorithm>
#include <bit>

namespace citylod::detail
{

void FaceGrid::build(std::span<const FaceGeometry> faces, std::span<const std::uint8_t> alive,
                     double cell_size)
{
    inverse_cell_ = 1.0 / cell_size;
    const std::size_t n = faces.size();
    // At least twice as many buckets as faces keeps the buckets short.
    const std::size_t table = std::bit_ceil(std::max<std::size_t>(2 * n, 64));
    mask_ = table - 1;
    bucket_begin_.assign(table + 1, 0);
    face_key_.resize(n);
    std::size_t alive_count = 0;
    for (std::size_t f = 0; f < n; ++f)
    {
        if (alive[f] == 0)
        {
            continue;
        }
        const std::uint64_t key = pack(cell_of(faces[f].centroid));
        face_key_[f] = key;
        ++bucket_begin_[bucket_of(key) + 1];
        ++alive_count;
    }
    for (std::size_t b = 0; b < table; ++b)
    {
        bucket_begin_[b + 1] += bucket_begin_[b];
    }
    entries_.resize(alive_count);
    // Fill from the back so each bucket ends up ascending, using bucket_begin_[b + 1] as the
    // cursor.
    for (std::size_t f = n; f-- > 0;)
    {
        if (alive[f] == 0)
        {
            continue;
        }
        const std::uint64_t key = face_key_[f];
        entries_[--bucket_begin_[bucket_of(key) + 1]] = Entry{key, static_cast<std::uint32_t>(f)};
    }
    // bucket_begin_[b + 1] now holds the start of bucket b; shift back into place.
    for (std::size_t b = 0; b < table; ++b)
    {
        bucket_begin_[b] = bucket_begin_[b + 1];
    }
    bucket_begin_[table] = static_cast<std::uint32_t>(alive_count);
}

}  // namespace citylod::detail
