#pragma once
// A 4-ary min-heap over element indices with updatable keys, ties broken by index so the order is
// a total one and deterministic.
//
// Each element is in the heap at most once. Keys that go down are applied at once (sift up); keys
// that go up are only recorded, and the entry is moved down when it reaches the top: pop() still
// returns exactly the element a heap with eager updates would, but most updates (after a collapse
// the edges around it mostly get dearer) cost O(1) instead of a sift through cold memory. Entries
// hold their key next to the element, and the four children of a node share a cache line (the
// array is placed so that they do); walks down prefetch the grandchildren, walks up the ancestors,
// since the lower levels of a heap of millions of entries are cache (and TLB) misses.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

namespace citylod::detail
{

class IndexedHeap
{
public:
    void reset(std::size_t elements)
    {
        slot_.assign(elements, Slot{0.0, kAbsent});
        // Entry 0 sits kLeadEntries before a line boundary: the children 4k+1 .. 4k+4 of node k
        // then fill exactly one line.
        storage_.reset(static_cast<Entry*>(::operator new(
            (elements + kLeadEntries + 1) * sizeof(Entry), std::align_val_t(kLine))));
        heap_ = storage_.get() + kLeadEntries;
        size_ = 0;
    }

    [[nodiscard]] bool empty() const { return size_ == 0; }
    [[nodiscard]] bool contains(std::uint32_t element) const
    {
        return slot_[element].position != kAbsent;
    }

    //! Inserts the element or changes its key.
    void set(std::uint32_t element, double key)
    {
        slot_[element].key = key;
        const std::uint32_t at = slot_[element].position;
        if (at == kAbsent)
        {
            const std::uint32_t end = size_++;
            heap_[end] = {key, element};
            slot_[element].position = end;
            sift_up(end);
            return;
        }
        if (key < heap_[at].key)
        {
            heap_[at].key = key;
            sift_up(at);
        }
        // A larger key waits until the entry reaches the top (see pop).
    }

    //! Adds an element without ordering the heap: call heapify() before the next pop or set.
    void push_unordered(std::uint32_t element, double key)
    {
        slot_[element].key = key;
        slot_[element].position = size_;
        heap_[size_++] = {key, element};
    }

    void heapify()
    {
        const std::uint32_t size = size_;
        for (std::uint32_t at = size / kArity + 1; at-- > 0;)
        {
            if (at < size)
            {
                sift_down(at);
            }
        }
    }

    void remove(std::uint32_t element)
    {
        const std::uint32_t at = slot_[element].position;
        if (at == kAbsent)
        {
            return;
        }
        slot_[element].position = kAbsent;
        const Entry last = heap_[--size_];
        if (last.element != element)
        {
            heap_[at] = last;
            slot_[last.element].position = at;
            sift_up(at);
            sift_down(slot_[last.element].position);
        }
    }

    //! Whether (key, element) comes before every element in the heap. \pre !empty()
    [[nodiscard]] bool precedes_top(double key, std::uint32_t element)
    {
        settle_top();
        return before({key, element}, heap_[0]);
    }

    //! Removes and returns the element of smallest (key, index).
    std::uint32_t pop()
    {
        settle_top();
        const std::uint32_t element = heap_[0].element;
        slot_[element].position = kAbsent;
        const Entry last = heap_[--size_];
        if (size_ > 0)
        {
            // Floyd: walk the hole at the root down to a leaf along the smaller children, then put
            // the last entry there and sift it up (it rarely moves: it came from the bottom).
            const std::uint32_t size = size_;
            std::uint32_t at = 0;
            while (kArity * at + 1 < size)
            {
                prefetch_grandchildren(at, size);
                const std::uint32_t best = smallest_child(at, size);
                heap_[at] = heap_[best];
                slot_[heap_[at].element].position = at;
                at = best;
            }
            heap_[at] = last;
            slot_[last.element].position = at;
            sift_up(at);
        }
        return element;
    }

private:
    // Brings recorded key increases in until the top entry holds its element's key.
    void settle_top()
    {
        while (heap_[0].key < slot_[heap_[0].element].key)
        {
            heap_[0].key = slot_[heap_[0].element].key;
            sift_down(0);
        }
    }

    static constexpr std::uint32_t kAbsent = 0xffffffffU;
    static constexpr std::uint32_t kArity = 4;
    static constexpr std::size_t kLine = 64;

    struct Entry
    {
        double key;
        std::uint32_t element;
    };
    static_assert(kArity * sizeof(Entry) == kLine);
    static constexpr std::size_t kLeadEntries = kLine / sizeof(Entry) - 1;

    struct AlignedDelete
    {
        void operator()(Entry* p) const { ::operator delete(p, std::align_val_t(kLine)); }
    };

    // The lines of the children of at's children (each child's four children are one line).
    void prefetch_grandchildren(std::uint32_t at, std::uint32_t size) const
    {
        const std::uint64_t first = kArity * (kArity * static_cast<std::uint64_t>(at) + 1) + 1;
        for (std::uint64_t k = 0; k < kArity; ++k)
        {
            const std::uint64_t g = first + kArity * k;
            if (g < size)
            {
                __builtin_prefetch(heap_ + g);
            }
        }
    }

    // The lines of at's ancestors below the levels that stay in cache anyway.
    void prefetch_ancestors(std::uint32_t at) const
    {
        constexpr std::uint32_t kCachedNodes = 1U << 14;
        while (at >= kCachedNodes)
        {
            at = (at - 1) / kArity;
            __builtin_prefetch(heap_ + at);
        }
    }

    [[nodiscard]] static bool before(const Entry& a, const Entry& b)
    {
        return a.key < b.key || (a.key == b.key && a.element < b.element);
    }

    void sift_up(std::uint32_t at)
    {
        prefetch_ancestors(at);
        const Entry entry = heap_[at];
        while (at > 0)
        {
            const std::uint32_t parent = (at - 1) / kArity;
            if (!before(entry, heap_[parent]))
            {
                break;
            }
            heap_[at] = heap_[parent];
            slot_[heap_[at].element].position = at;
            at = parent;
        }
        heap_[at] = entry;
        slot_[entry.element].position = at;
    }

    // The smallest child of a node that has children.
    [[nodiscard]] std::uint32_t smallest_child(std::uint32_t at, std::uint32_t size) const
    {
        const std::uint32_t first = kArity * at + 1;
        const std::uint32_t last = first + kArity < size ? first + kArity : size;
        std::uint32_t best = first;
        for (std::uint32_t child = first + 1; child < last; ++child)
        {
            if (before(heap_[child], heap_[best]))
            {
                best = child;
            }
        }
        return best;
    }

    void sift_down(std::uint32_t at)
    {
        const Entry entry = heap_[at];
        const std::uint32_t size = size_;
        while (kArity * at + 1 < size)
        {
            prefetch_grandchildren(at, size);
            const std::uint32_t best = smallest_child(at, size);
            if (!before(heap_[best], entry))
            {
                break;
            }
            heap_[at] = heap_[best];
            slot_[heap_[at].element].position = at;
            at = best;
        }
        heap_[at] = entry;
        slot_[entry.element].position = at;
    }

    // Per element, its current key (heap entries may hold a lower one) and its place in the heap,
    // side by side: an update reads both.
    struct Slot
    {
        double key;
        std::uint32_t position;
    };
    std::vector<Slot> slot_;
    std::unique_ptr<Entry, AlignedDelete>
        storage_;            // uninitialised: entries are written before read
    Entry* heap_ = nullptr;  // storage_ + kLeadEntries
    std::uint32_t size_ = 0;
};

}  // namespace citylod::detail
