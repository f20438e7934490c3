#pragma once
// Per-building work of a city output made in parallel and taken in building order: how a writer
// that streams one file (CityJSON, CityJSONSeq) uses every thread of the run and still writes the
// same bytes for any thread count.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <optional>
#include <utility>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! make(i) for every i in [0, count) on the threads of the current arena, then take(i, made) in
//! the order of i, one at a time. At most two items per thread are made and not yet taken, so a
//! writer holds a few buildings, never the city. \return the first failure of take (which sees
//! the failures of make as it takes them), or success; nothing is taken after it.
template <class Made, class Make, class Take>
[[nodiscard]] Status make_in_parallel_take_in_order(std::size_t count, Make&& make, Take&& take)
{
    using Item = std::pair<std::size_t, std::optional<Made>>;
    Status failure = Status::success();
    std::atomic<bool> failed{false};
    std::size_t next = 0;
    const auto tokens =
        static_cast<std::size_t>(2 * std::max(1, tbb::this_task_arena::max_concurrency()));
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

}  // namespace citylod::scheduler::detail
