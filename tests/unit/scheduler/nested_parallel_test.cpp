// A large building's filter runs its parallel loops inside the run's task arena: with threads = N
// no more than N threads ever work on the buildings at once, and the outputs are the same bytes
// for 1 and 2 threads.

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include "citylod/core/filter.h"
#include "citylod/scheduler/manifest.h"
#include "citylod/scheduler/run.h"
#include "citylod/synth/building.h"

#include "cli_runner.h"
#include "test_city.h"

namespace citylod::scheduler
{
namespace
{

using testing::TestBuilding;
using testing::TestCity;

// The threads inside one task arena: entry and exit bracket the time a thread holds one of its
// slots, so the count between them is how many threads work there at once.
class ArenaThreadCount : public tbb::task_scheduler_observer
{
public:
    using tbb::task_scheduler_observer::task_scheduler_observer;
    ~ArenaThreadCount() override { observe(false); }

    void on_scheduler_entry(bool) override
    {
        const int now = ++inside_;
        int seen = most_.load();
        while (now > seen && !most_.compare_exchange_weak(seen, now))
        {
        }
        const std::lock_guard lock(mutex_);
        ids_.insert(std::this_thread::get_id());
    }
    void on_scheduler_exit(bool) override { --inside_; }

    int most_at_once() const { return most_.load(); }
    std::size_t distinct_threads()
    {
        const std::lock_guard lock(mutex_);
        return ids_.size();
    }

private:
    std::atomic<int> inside_{0};
    std::atomic<int> most_{0};
    std::mutex mutex_;
    std::set<std::thread::id> ids_;
};

// One building with many small faces (its filter splits into several blocks) and two small ones.
std::vector<TestBuilding> nested_test_buildings()
{
    return {{"big", "T0", synth::Shape::hip, testing::Sabotage::none, 0.5},
            {"s1", "T0", synth::Shape::gable},
            {"s2", "T1", synth::Shape::flat}};
}

std::map<std::string, std::string> nested_test_outputs(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const std::string name = item.path().filename().string();
        // Timings live in the manifest and timing.js; journals hold them too.
        if (item.is_regular_file() && name != "manifest.json" && name != "timing.js" &&
            item.path().extension() != ".jsonl")
        {
            files[std::filesystem::relative(item.path(), folder).string()] =
                testing::read_text(item.path());
        }
    }
    return files;
}

struct ObservedRun
{
    int arena_concurrency = 0;
    int most_at_once = 0;
    std::size_t distinct_threads = 0;
    std::map<std::string, std::string> outputs;
    std::string manifest;
};

ObservedRun run_observed(const TestCity& city, const std::filesystem::path& out, int threads)
{
    ObservedRun observed;
    ArenaThreadCount count;
    RunContext context = testing::quiet_context();
    context.in_build_arena = [&](bool building)
    {
        if (building)
        {
            observed.arena_concurrency = tbb::this_task_arena::max_concurrency();
        }
        // A default observer watches the arena of the thread that activates it: the run's.
        count.observe(building);
    };
    const auto summary = run_city(testing::small_config(out, threads), city, context);
    EXPECT_TRUE(summary.ok()) << summary.status.detail;
    if (summary.ok())
    {
        EXPECT_EQ(summary->ok, city.buildings().size());
    }
    observed.most_at_once = count.most_at_once();
    observed.distinct_threads = count.distinct_threads();
    observed.outputs = nested_test_outputs(out);
    auto text = without_timing(testing::read_text(out / "manifest.json"));
    EXPECT_TRUE(text.ok());
    observed.manifest = text.ok() ? *text : std::string();
    return observed;
}

TEST(NestedParallelism, LargeBuildingFilterStaysWithinTheRunsThreads)
{
    if (std::thread::hardware_concurrency() < 2)
    {
        GTEST_SKIP() << "one core: no second thread to observe";
    }
    // A pool with more threads than any run asks for, so a run arena that let in more than N
    // threads would show here (the pool of a 2-core machine would hide it).
    const tbb::global_control pool(tbb::global_control::max_allowed_parallelism, 4);
    testing::TempDir dir;
    const TestCity city(dir.path(), nested_test_buildings());

    // The precondition: the big building's filter alone keeps a second thread busy. Run in a
    // two-thread arena with nothing else in it, any thread but the caller is stealing filter work.
    auto big = city.load_building(0);
    ASSERT_TRUE(big.ok());
    ASSERT_EQ(city.buildings()[0].id, "big");
    EXPECT_GT(big->mesh.n_faces(), 4U * 2048U) << "several filter blocks";
    tbb::task_arena two(2);
    int filter_threads = 0;
    for (int attempt = 0; attempt < 5 && filter_threads < 2; ++attempt)
    {
        ArenaThreadCount count(two);
        count.observe(true);
        Mesh mesh = big->mesh;
        two.execute([&] { EXPECT_TRUE(filter(mesh, {.iterations = 3}).ok()); });
        count.observe(false);
        filter_threads = std::max(filter_threads, count.most_at_once());
    }
    EXPECT_EQ(filter_threads, 2) << "the filter of the big building runs in parallel";

    const ObservedRun one = run_observed(city, dir / "one", 1);
    EXPECT_EQ(one.arena_concurrency, 1);
    EXPECT_EQ(one.most_at_once, 1);
    EXPECT_EQ(one.distinct_threads, 1U) << "threads = 1: the calling thread alone, throughout";

    const ObservedRun both = run_observed(city, dir / "two", 2);
    EXPECT_EQ(both.arena_concurrency, 2);
    EXPECT_GE(both.most_at_once, 1);
    EXPECT_LE(both.most_at_once, 2);

    EXPECT_GT(one.outputs.size(), 8U);
    EXPECT_EQ(one.outputs, both.outputs);
    EXPECT_EQ(one.manifest, both.manifest);
}

}  // namespace
}  // namespace citylod::scheduler
