// make_in_parallel_take_in_order: made on every thread, taken in order, bounded in flight, and the
// first failure in order is the one returned whatever the threads did.

#include "citylod/tiler/in_order.h"

#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

namespace citylod::tiler
{
namespace
{

// Items made and not yet taken, and the most of them at once.
struct InFlight
{
    std::atomic<int> now{0};
    std::atomic<int> most{0};

    void made()
    {
        const int count = ++now;
        int seen = most.load();
        while (count > seen && !most.compare_exchange_weak(seen, count))
        {
        }
    }
};

TEST(InOrder, TakesEveryItemInOrderWithAtMostPerThreadItemsInFlight)
{
    constexpr std::size_t kCount = 40;
    tbb::task_arena two_threads(2);
    for (const int per_thread : {1, 2})
    {
        InFlight flight;
        std::vector<std::size_t> taken;
        const Status status = two_threads.execute(
            [&]
            {
                return make_in_parallel_take_in_order<std::size_t>(
                    kCount, per_thread,
                    [&](std::size_t i)
                    {
                        flight.made();
                        // Uneven work, so later items are often made before earlier ones.
                        std::this_thread::sleep_for(
                            std::chrono::microseconds(i % 3 == 0 ? 900 : 50));
                        return i * i;
                    },
                    [&](std::size_t i, std::size_t&& square)
                    {
                        EXPECT_EQ(square, i * i);
                        taken.push_back(i);
                        --flight.now;
                        return Status::success();
                    });
            });
        ASSERT_TRUE(status.ok()) << status.detail;
        ASSERT_EQ(taken.size(), kCount);
        for (std::size_t i = 0; i < kCount; ++i)
        {
            EXPECT_EQ(taken[i], i);
        }
        EXPECT_LE(flight.most.load(), 2 * per_thread);
    }
}

TEST(InOrder, TheFirstFailureInOrderIsReturnedAndNothingIsTakenAfterIt)
{
    tbb::task_arena two_threads(2);
    for (int attempt = 0; attempt < 20; ++attempt)
    {
        std::vector<std::size_t> taken;
        const Status status = two_threads.execute(
            [&]
            {
                return make_in_parallel_take_in_order<Result<std::size_t>>(
                    30, 2,
                    [](std::size_t i) -> Result<std::size_t>
                    {
                        // Item 7 fails late and item 9 early: the failure taken first is 7's.
                        if (i == 7)
                        {
                            std::this_thread::sleep_for(std::chrono::milliseconds(2));
                            return Status::error(Errc::io_error, "item 7");
                        }
                        if (i == 9)
                        {
                            return Status::error(Errc::io_error, "item 9");
                        }
                        return i;
                    },
                    [&](std::size_t i, Result<std::size_t>&& made)
                    {
                        if (!made)
                        {
                            return made.status;
                        }
                        taken.push_back(i);
                        return Status::success();
                    });
            });
        ASSERT_FALSE(status.ok());
        EXPECT_EQ(status.detail, "item 7");
        EXPECT_EQ(taken, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6}));
    }
}

}  // namespace
}  // namespace citylod::tiler
