#pragma once
// A 4-ary min-heap over element indices with updatable keys, ties broken by index so the order is
// a total one and deterministic.
//
// Each element is in the heap at most once. Keys that go down are applied at once (sift up); keys
// that go up are only recorded, and the entry is moved down when it reaches the top: pop() still
// returns exactly the element a heap with eager updates would, but most updates (after a collapse
// the edges around it mostly get dearer) cost O(1) instead of a sift through cold memory. Entries
// hold their key next to the element, and the four children of a node share a cache line.

#include <cstdint>
#include <vector>

namespace citylod::detail
{

class IndexedHeap
{
public:
    void reset(std::size_t elements)
    {
        position_.assign(elements, kAbsent);
        key_.assign(elements, 0.0);
        heap_.clear();
        heap_.reserve(elements);
    }

    [[nodiscard]] bool empty() const { return heap_.empty(); }
    [[nodiscard]] bool contains(std::uint32_t element) const
    {
        return position_[element] != kAbsent;
    }

    //! Inserts the element or changes its key.
    void set(std::uint32_t element, double key)
    {
        key_[element] = key;
        const std::uint32_t at = position_[element];
        if (at == kAbsent)
        {
            const auto end = static_cast<std::uint32_t>(heap_.size());
            heap_.push_back({key, element});
            position_[element] = end;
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
        key_[element] = key;
        position_[element] = static_cast<std::uint32_t>(heap_.size());
        heap_.push_back({key, element});
    }

    void heapify()
    {
        const auto size = static_cast<std::uint32_t>(heap_.size());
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
        const std::uint32_t at = position_[element];
        if (at == kAbsent)
        {
            return;
        }
        position_[element] = kAbsent;
        const Entry last = heap_.back();
        heap_.pop_back();
        if (last.element != element)
        {
            heap_[at] = last;
            position_[last.element] = at;
            sift_up(at);
            sift_down(position_[last.element]);
        }
    }

    //! Whether (key, element) comes before every element in the heap. \pre !empty()
    [[nodiscard]] bool precedes_top(double key, std::uint32_t element)
    {
        settle_top();
        return before({key, element}, heap_.front());
    }

    //! Removes and returns the element of smallest (key, index).
    std::uint32_t pop()
    {
        settle_top();
        const std::uint32_t element = heap_.front().element;
        position_[element] = kAbsent;
        const Entry last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty())
        {
            // Floyd: walk the hole at the root down to a leaf along the smaller children, then put
            // the last entry there and sift it up (it rarely moves: it came from the bottom).
            const auto size = static_cast<std::uint32_t>(heap_.size());
            std::uint32_t at = 0;
            while (kArity * at + 1 < size)
            {
                const std::uint32_t best = smallest_child(at, size);
                heap_[at] = heap_[best];
                position_[heap_[at].element] = at;
                at = best;
            }
            heap_[at] = last;
            position_[last.element] = at;
            sift_up(at);
        }
        return element;
    }

private:
    // Brings recorded key increases in until the top entry holds its element's key.
    void settle_top()
    {
        while (heap_.front().key < key_[heap_.front().element])
        {
            heap_.front().key = key_[heap_.front().element];
            sift_down(0);
        }
    }

    static constexpr std::uint32_t kAbsent = 0xffffffffU;
    static constexpr std::uint32_t kArity = 4;

    struct Entry
    {
        double key;
        std::uint32_t element;
    };

    [[nodiscard]] static bool before(const Entry& a, const Entry& b)
    {
        return a.key < b.key || (a.key == b.key && a.element < b.element);
    }

    void sift_up(std::uint32_t at)
    {
        const Entry entry = heap_[at];
        while (at > 0)
        {
            const std::uint32_t parent = (at - 1) / kArity;
            if (!before(entry, heap_[parent]))
            {
                break;
            }
            heap_[at] = heap_[parent];
            position_[heap_[at].element] = at;
            at = parent;
        }
        heap_[at] = entry;
        position_[entry.element] = at;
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
        const auto size = static_cast<std::uint32_t>(heap_.size());
        while (kArity * at + 1 < size)
        {
            const std::uint32_t best = smallest_child(at, size);
            if (!before(heap_[best], entry))
            {
                break;
            }
            heap_[at] = heap_[best];
            position_[heap_[at].element] = at;
            at = best;
        }
        heap_[at] = entry;
        position_[entry.element] = at;
    }

    std::vector<std::uint32_t> position_;
    std::vector<double> key_;  // each element's current key; heap entries may hold a lower one
    std::vector<Entry> heap_;
};

}  // namespace citylod::detail
