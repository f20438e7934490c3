#pragma once
// A flat open-addressing set of element ids whose keys live in the caller's arrays (vertex
// positions, triangle corners): no per-entry allocation, which matters at millions of elements.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace citylod::detail
{

//! splitmix64's finaliser: spreads the bits of a key over the whole word.
inline std::uint64_t mix_bits(std::uint64_t x)
{
    x ^= x >> 30U;
    x *= 0xBF58476D1CE4E5B9ULL;
    x ^= x >> 27U;
    x *= 0x94D049BB133111EBULL;
    x ^= x >> 31U;
    return x;
}

class IdHashTable
{
public:
    //! \p capacity bounds the number of ids that will be inserted.
    explicit IdHashTable(std::size_t capacity)
    {
        std::size_t size = 16;
        while (size < 2 * capacity)
        {
            size <<= 1U;
        }
        slots_.assign(size, kEmpty);
        mask_ = size - 1;
    }

    //! The id stored earlier under an equal key (equal(stored_id) is true), or \p id, which is then
    //! inserted.
    template <class Equal>
    std::uint32_t find_or_insert(std::uint64_t hash, std::uint32_t id, Equal&& equal)
    {
        std::size_t slot = static_cast<std::size_t>(hash) & mask_;
        while (true)
        {
            const std::uint32_t stored = slots_[slot];
            if (stored == kEmpty)
            {
                slots_[slot] = id;
                return id;
            }
            if (equal(stored))
            {
                return stored;
            }
            slot = (slot + 1) & mask_;
        }
    }

private:
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFU;
    std::vector<std::uint32_t> slots_;
    std::size_t mask_ = 0;
};

}  // namespace citylod::detail
