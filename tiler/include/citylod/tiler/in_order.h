#pragma once
//! \file in_order.h
//! Work made in parallel and taken in order: how opening a city decodes its tiles on every thread
//! and still folds them in tile order, and how a city writer that streams one file (CityJSON,
//! CityJSONSeq) encodes buildings on every thread and still writes the same bytes for any thread
//! count.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <optional>
#include <utility>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "citylod/core/status.h"

namespace citylod::tiler
{

//! make(i) for every i in [0, count) on the threads of the current arena, then take(i, made) in
//! the order of i, one at a time. At most \p per_thread items per thread are made and not yet
//! taken, so memory holds a few items, never all of them. \return the first failure of take (which
//! sees the failures of make as it takes them), or success; nothing is taken after it.
template <class Made, class Make, class Take>
[[nodiscard]] Status make_in_parallel_take_in_order(std::size_t count, int per_thread, Make&& make,
                                                    Take&& take)
{
    using Item = std::pair<std::size_t, std::optional<Made>>;
    Status failure = Status::success();
    std::atomic<bool> failed{false};
    std::size_t next = 0;
    const auto tokens =
        static_cast<std::size_t>(std::max(1, per_thread * tbb::this_task_arena::max_concurrency()));
    tbb::parallel_pipeline(
        tokens,
        tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                            [&](tbb::flow_control& control) -> std::size_t
                                            {
                                                if (next == count ||
                                                    failed.load(std::memory_order_relaxed))
                                                {
                                                    control.stop();
                                                    return 0;
                                                }
                                                return next++;
                                            }) &
            tbb::make_filter<std::size_t, Item>(tbb::filter_mode::parallel,
                                                [&](std::size_t i) {
                                                    return Item{i, std::optional<Made>(make(i))};
                                                }) &
            tbb::make_filter<Item, void>(tbb::filter_mode::serial_in_order,
                                         [&](Item item)
                                         {
                                             if (failed.load(std::memory_order_relaxed))
                                             {
                                                 return;
                                             }
                                             Status taken =
                                                 take(item.first, std::move(*item.second));
                                             if (!taken)
                                             {
                                                 failure = std::move(taken);
                                                 failed.store(true, std::memory_order_relaxed);
                                             }
                                         }));
    return failure;
}

}  // namespace citylod::tiler
