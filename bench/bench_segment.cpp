// Stage 2 throughput: segment() on the ~1M-face noisy gable house of bench_filter, after the
// default filter (the pipeline's case) and on the raw noisy normals (a stress case for region
// refinement: region growing then leaves hundreds of thousands of coarse regions). BM_Filter times
// the default filter on the same mesh, for the requirement that segmentation costs less than
// filtering. Run: build/release/bench/bench_segment
//
// The benchmark time is the segment() call without the mesh copy; counters give the phases.

#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "citylod/core/filter.h"
#include "citylod/core/segment.h"
#include "citylod/synth/building.h"

namespace
{

using namespace citylod;

const synth::SyntheticBuilding& building()
{
    // 0.043 m edges give 1,303,552 faces on the gable house.
    static const synth::SyntheticBuilding b = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.043, .noise_ratio = 0.2, .seed = 1});
    return b;
}

struct Filtered
{
    Mesh mesh;
    std::vector<Vec3d> normals;
    bool ok = false;
};

const Filtered& filtered()
{
    static const Filtered f = []
    {
        Filtered out;
        out.mesh = building().noisy;
        Result<FilterReport> report = filter(out.mesh);
        out.ok = report.ok();
        if (out.ok)
        {
            out.normals = std::move(report->face_normals);
        }
        return out;
    }();
    return f;
}

void run_segment(benchmark::State& state, const Mesh& input, const std::vector<Vec3d>& normals)
{
    const auto threads = static_cast<int>(state.range(0));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    SegmentStats stats;
    double grow = 0.0;
    double refine = 0.0;
    double fit = 0.0;
    double contour = 0.0;
    for (auto _ : state)
    {
        Mesh mesh = input;
        const auto start = std::chrono::steady_clock::now();
        Result<Structure> result = arena.execute([&] { return segment(mesh, normals); });
        state.SetIterationTime(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (!result.ok())
        {
            state.SkipWithError(result.status.detail.c_str());
            return;
        }
        stats = result->stats;
        grow += stats.grow_seconds;
        refine += stats.refine_seconds;
        fit += stats.fit_seconds;
        contour += stats.contour_seconds;
        benchmark::DoNotOptimize(result->face_region.data());
    }
    const auto runs = static_cast<double>(state.iterations());
    state.counters["faces"] = static_cast<double>(input.n_faces());
    state.counters["faces_per_s"] = benchmark::Counter(
        static_cast<double>(input.n_faces()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["coarse_regions"] = static_cast<double>(stats.coarse_regions);
    state.counters["regions"] = static_cast<double>(stats.regions);
    state.counters["grow_s"] = grow / runs;
    state.counters["refine_s"] = refine / runs;
    state.counters["fit_s"] = fit / runs;
    state.counters["contour_s"] = contour / runs;
}

void BM_SegmentFiltered(benchmark::State& state)
{
    const Filtered& f = filtered();
    if (!f.ok)
    {
        state.SkipWithError("filter failed");
        return;
    }
    run_segment(state, f.mesh, f.normals);
}

void BM_SegmentRawNoisy(benchmark::State& state)
{
    run_segment(state, building().noisy, {});
}

void BM_Filter(benchmark::State& state)
{
    const auto threads = static_cast<int>(state.range(0));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    for (auto _ : state)
    {
        Mesh mesh = building().noisy;
        const auto start = std::chrono::steady_clock::now();
        Result<FilterReport> report = arena.execute([&] { return filter(mesh); });
        state.SetIterationTime(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (!report.ok())
        {
            state.SkipWithError(report.status.detail.c_str());
            return;
        }
        benchmark::DoNotOptimize(report->face_normals.data());
    }
    state.counters["faces"] = static_cast<double>(building().noisy.n_faces());
}

BENCHMARK(BM_SegmentFiltered)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->MinTime(2.0);
BENCHMARK(BM_SegmentRawNoisy)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->MinTime(2.0);
BENCHMARK(BM_Filter)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
