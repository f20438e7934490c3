#pragma once
// A binary min-heap over element indices with updatable keys: each element is in the heap at most
// once, so no stale entries pile up, and ties are broken by index for deterministic order.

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
    }

    [[nodiscard]] bool empty() const { return heap_.empty(); }
    [[nodiscard]] bool contains(std::uint32_t element) const
    {
        return position_[element] != kAbsent;
    }
    [[nodiscard]] std::uint32_t top() const { return heap_.front(); }

    // Inserts the element or changes its key.
    void set(std::uint32_t element, double key)
    {
        key_[element] = key;
        if (position_[element] == kAbsent)
        {
            position_[element] = static_cast<std::uint32_t>(heap_.size());
            heap_.push_back(element);
            sift_up(position_[element]);
            return;
        }
        sift_up(position_[element]);
        sift_down(position_[element]);
    }

    void remove(std::uint32_t element)
    {
        const std::uint32_t at = position_[element];
        if (at == kAbsent)
        {
            return;
        }
        const std::uint32_t last = heap_.back();
        heap_.pop_back();
        position_[element] = kAbsent;
        if (last != element)
        {
            heap_[at] = last;
            position_[last] = at;
            sift_up(at);
            sift_down(position_[last]);
        }
    }

    std::uint32_t pop()
    {
        const std::uint32_t element = heap_.front();
        remove(element);
        return element;
    }

private:
    static constexpr std::uint32_t kAbsent = 0xffffffffU;

    [[nodiscard]] bool before(std::uint32_t a, std::uint32_t b) const
    {
        return key_[a] < key_[b] || (key_[a] == key_[b] && a < b);
    }

    void place(std::uint32_t at, std::uint32_t element)
    {
        heap_[at] = element;
        position_[element] = at;
    }

    void sift_up(std::uint32_t at)
    {
        const std::uint32_t element = heap_[at];
        while (at > 0)
        {
            const std::uint32_t parent = (at - 1) / 2;
            if (!before(element, heap_[parent]))
            {
                break;
            }
            place(at, heap_[parent]);
            at = parent;
        }
        place(at, element);
    }

    void sift_down(std::uint32_t at)
    {
        const std::uint32_t element = heap_[at];
        const auto size = static_cast<std::uint32_t>(heap_.size());
        while (true)
        {
            std::uint32_t child = 2 * at + 1;
            if (child >= size)
            {
                break;
            }
            if (child + 1 < size && before(heap_[child + 1], heap_[child]))
            {
                ++child;
            }
            if (!before(heap_[child], element))
            {
                break;
            }
            place(at, heap_[child]);
            at = child;
        }
        place(at, element);
    }

    std::vector<std::uint32_t> position_;
    std::vector<double> key_;
    std::vector<std::uint32_t> heap_;
};

}  // namespace citylod::detail
