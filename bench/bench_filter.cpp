// Stage 1 throughput: face-iterations per second of the filter on a 0.9M-face noisy gable house,
// on 1 and 2 threads. Run: build/release/bench/bench_filter
//
// Counters: face_iterations_per_s counts only the iterations (the adjacency is built once per call
// and reported as setup_s); the benchmark time is the whole call without the mesh copy.

#include <chrono>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "citylod/core/filter.h"
#include "citylod/synth/building.h"

namespace
{

using namespace citylod;

const synth::SyntheticBuilding& building()
{
    // 0.05 m target edges give 901,120 faces (mean edge 0.033 m); 20% noise makes the house
    // crumpled enough for the automatic mode to start geometric.
    static const synth::SyntheticBuilding b = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.05, .noise_ratio = 0.2, .seed = 1});
    return b;
}

void run_filter(benchmark::State& state, FilterParams params)
{
    const auto threads = static_cast<int>(state.range(0));
    const synth::SyntheticBuilding& b = building();
    params.stop_displacement_ratio = 0.0;  // always the full number of iterations
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    double iteration_seconds = 0.0;
    double setup_seconds = 0.0;
    double face_iterations = 0.0;
    int geometric = 0;
    for (auto _ : state)
    {
        Mesh mesh = b.noisy;
        const auto start = std::chrono::steady_clock::now();
        Result<FilterReport> report = arena.execute([&] { return filter(mesh, params); });
        state.SetIterationTime(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (!report.ok())
        {
            state.SkipWithError(report.status.detail.c_str());
            return;
        }
        for (const double s : report->seconds_per_iteration)
        {
            iteration_seconds += s;
        }
        setup_seconds += report->setup_seconds;
        face_iterations += static_cast<double>(mesh.n_faces()) * report->iterations_run;
        geometric = report->geometric_iterations;
        benchmark::DoNotOptimize(report->face_normals.data());
    }
    const auto runs = static_cast<double>(state.iterations());
    state.counters["faces"] = static_cast<double>(b.noisy.n_faces());
    state.counters["face_iterations_per_s"] = face_iterations / iteration_seconds;
    state.counters["setup_s"] = setup_seconds / runs;
    state.counters["geometric_iterations"] = geometric;
}

void BM_FilterTopological(benchmark::State& state)
{
    run_filter(state, {.neighbourhood = Neighbourhood::topological});
}

void BM_FilterAutomatic(benchmark::State& state)
{
    run_filter(state, {});
}

void BM_FilterGeometric(benchmark::State& state)
{
    run_filter(state, {.iterations = 5, .neighbourhood = Neighbourhood::geometric});
}

BENCHMARK(BM_FilterTopological)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->MinTime(2.0);
BENCHMARK(BM_FilterAutomatic)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->MinTime(2.0);
BENCHMARK(BM_FilterGeometric)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
