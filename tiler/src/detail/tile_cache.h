#pragma once
// A bounded, thread-safe cache of decoded tiles: concurrent requests for one tile decode it once,
// the least recently used tiles are dropped when the byte budget is exceeded (a tile in use stays
// alive through its shared_ptr), and failures are not cached.

#include <cstddef>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>

#include "citylod/core/status.h"

namespace citylod::tiler::detail
{

template <class Value>
class TileCache
{
public:
    using Pointer = std::shared_ptr<const Value>;
    using Loader = std::function<Result<Pointer>(std::size_t tile)>;
    using Sizer = std::function<std::size_t(const Value&)>;

    TileCache(std::size_t budget_bytes, Loader loader, Sizer sizer)
        : budget_(budget_bytes), loader_(std::move(loader)), sizer_(std::move(sizer))
    {
    }

    [[nodiscard]] Result<Pointer> get(std::size_t tile) const
    {
        std::unique_lock lock(mutex_);
        auto found = entries_.find(tile);
        if (found != entries_.end())
        {
            Entry& entry = found->second;
            if (entry.value)
            {
                lru_.splice(lru_.begin(), lru_, entry.position);
                return entry.value;
            }
            std::shared_future<Result<Pointer>> pending = entry.pending;
            lock.unlock();
            return pending.get();
        }
        std::promise<Result<Pointer>> promise;
        Entry& entry = entries_[tile];
        entry.pending = promise.get_future().share();
        lock.unlock();

        Result<Pointer> loaded = load(tile);
        lock.lock();
        if (loaded)
        {
            Entry& done = entries_[tile];
            done.value = *loaded;
            done.bytes = sizer_(**loaded);
            lru_.push_front(tile);
            done.position = lru_.begin();
            used_ += done.bytes;
            evict();
        }
        else
        {
            entries_.erase(tile);
        }
        lock.unlock();
        promise.set_value(loaded);
        return loaded;
    }

    //! Puts an already decoded tile in (the open pass hands over what it read).
    void put(std::size_t tile, Pointer value) const
    {
        std::lock_guard lock(mutex_);
        if (entries_.count(tile) != 0)
        {
            return;
        }
        Entry& entry = entries_[tile];
        entry.bytes = sizer_(*value);
        entry.value = std::move(value);
        lru_.push_front(tile);
        entry.position = lru_.begin();
        used_ += entry.bytes;
        evict();
    }

    [[nodiscard]] std::size_t used_bytes() const
    {
        std::lock_guard lock(mutex_);
        return used_;
    }

private:
    struct Entry
    {
        Pointer value;
        std::size_t bytes = 0;
        std::shared_future<Result<Pointer>> pending;
        typename std::list<std::size_t>::iterator position;
    };

    Result<Pointer> load(std::size_t tile) const
    {
        try
        {
            return loader_(tile);
        }
        catch (const std::exception& error)
        {
            return Status::error(Errc::io_error, std::string("tile load failed: ") + error.what());
        }
    }

    // Keeps the most recent tile even when it alone is over the budget.
    void evict() const
    {
        while (used_ > budget_ && lru_.size() > 1)
        {
            const std::size_t victim = lru_.back();
            lru_.pop_back();
            auto found = entries_.find(victim);
            used_ -= found->second.bytes;
            entries_.erase(found);
        }
    }

    std::size_t budget_;
    Loader loader_;
    Sizer sizer_;
    mutable std::mutex mutex_;
    mutable std::map<std::size_t, Entry> entries_;
    mutable std::list<std::size_t> lru_;
    mutable std::size_t used_ = 0;
};

}  // namespace citylod::tiler::detail
