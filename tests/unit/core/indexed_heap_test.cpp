// The collapse engine's priority queue: every pop must be the smallest (key, index) of the elements
// in the queue, whatever mix of key decreases, recorded increases and removals came before, since
// the collapse order (and so the output mesh) depends on it.

#include "../../../core/src/detail/indexed_heap.h"

#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace citylod::detail
{
namespace
{

// xorshift: deterministic and the same on every standard library.
class HeapTestSequence
{
public:
    explicit HeapTestSequence(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next()
    {
        state_ ^= state_ << 13;
        state_ ^= state_ >> 7;
        state_ ^= state_ << 17;
        return state_;
    }
    std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(next() % n); }

private:
    std::uint64_t state_;
};

// The queue next to a sorted set of (key, element): both must agree on every pop.
class HeapAgainstReference
{
public:
    explicit HeapAgainstReference(std::uint32_t elements) : key_(elements, 0.0), in_(elements, 0)
    {
        heap_.reset(elements);
    }

    void fill(HeapTestSequence& random, std::uint32_t key_values)
    {
        for (std::uint32_t e = 0; e < key_.size(); ++e)
        {
            const auto key = static_cast<double>(random.below(key_values));
            heap_.push_unordered(e, key);
            reference_.insert({key, e});
            key_[e] = key;
            in_[e] = 1;
        }
        heap_.heapify();
    }

    void set(std::uint32_t e, double key)
    {
        if (in_[e] != 0)
        {
            reference_.erase({key_[e], e});
        }
        heap_.set(e, key);
        reference_.insert({key, e});
        key_[e] = key;
        in_[e] = 1;
    }

    void remove(std::uint32_t e)
    {
        heap_.remove(e);
        if (in_[e] != 0)
        {
            reference_.erase({key_[e], e});
            in_[e] = 0;
        }
    }

    // Pops one element from both and checks they agree; false once both are empty.
    bool pop_and_compare()
    {
        EXPECT_EQ(heap_.empty(), reference_.empty());
        if (reference_.empty() || heap_.empty())
        {
            return false;
        }
        const auto expected = *reference_.begin();
        // A larger key, or the same key with a larger index, never precedes the top; the same key
        // with a smaller index does.
        EXPECT_FALSE(heap_.precedes_top(expected.first + 0.5, 0));
        EXPECT_FALSE(heap_.precedes_top(expected.first, expected.second + 1));
        if (expected.second > 0)
        {
            EXPECT_TRUE(heap_.precedes_top(expected.first, expected.second - 1));
        }
        const std::uint32_t popped = heap_.pop();
        EXPECT_EQ(popped, expected.second);
        reference_.erase(reference_.begin());
        in_[expected.second] = 0;
        return popped == expected.second;
    }

    [[nodiscard]] bool contains(std::uint32_t e) const { return heap_.contains(e); }
    [[nodiscard]] bool in_reference(std::uint32_t e) const { return in_[e] != 0; }

private:
    IndexedHeap heap_;
    std::set<std::pair<double, std::uint32_t>> reference_;
    std::vector<double> key_;
    std::vector<std::uint8_t> in_;
};

// Few distinct keys, so ties (broken by index) are common; more elements than the levels the
// heap keeps out of its ancestor prefetch, so every code path runs.
TEST(IndexedHeap, PopsInKeyThenIndexOrderThroughUpdatesAndRemovals)
{
    constexpr std::uint32_t kElements = 40'000;
    constexpr std::uint32_t kKeyValues = 64;
    HeapTestSequence random(12345);
    HeapAgainstReference queue(kElements);
    queue.fill(random, kKeyValues);
    std::size_t pops = 0;
    for (int step = 0; step < 200'000; ++step)
    {
        const std::uint32_t e = random.below(kElements);
        switch (random.below(4))
        {
            case 0:  // decrease or increase, or insert when absent
            case 1:
                queue.set(e, static_cast<double>(random.below(kKeyValues)));
                break;
            case 2:
                queue.remove(e);
                break;
            default:
                ASSERT_TRUE(queue.pop_and_compare()) << "step " << step;
                ++pops;
                break;
        }
        ASSERT_EQ(queue.contains(e), queue.in_reference(e)) << "step " << step;
    }
    while (queue.pop_and_compare())
    {
        ++pops;
    }
    EXPECT_GT(pops, 50'000U);
}

// An empty heap after reset, and one element round trip.
TEST(IndexedHeap, StartsEmptyAndReturnsASingleElement)
{
    IndexedHeap heap;
    heap.reset(3);
    EXPECT_TRUE(heap.empty());
    heap.set(2, 1.5);
    EXPECT_TRUE(heap.contains(2));
    EXPECT_FALSE(heap.contains(1));
    heap.set(2, 4.0);  // a recorded increase
    EXPECT_TRUE(heap.precedes_top(3.0, 0));
    EXPECT_FALSE(heap.precedes_top(5.0, 0));
    EXPECT_EQ(heap.pop(), 2U);
    EXPECT_TRUE(heap.empty());
}

}  // namespace
}  // namespace citylod::detail
