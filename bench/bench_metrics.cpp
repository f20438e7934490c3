// measure_surface_error on a ~1M-face mesh against a ~10k-face one (the evaluation's requirement:
// 1M-face meshes in seconds), on 1 and 2 threads. Run: build/release/bench/bench_metrics
//
// The time is the whole call: flattening both meshes, building both BVHs, and the four query sets
// (reference vertices and samples against the result, result vertices and samples against the
// reference). Counters give the sizes and the queries per second.

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "citylod/core/metrics.h"
#include "citylod/synth/building.h"

namespace
{

using namespace citylod;

const Mesh& dense()
{
    static const Mesh mesh =
        synth::make_building(
            {.shape = synth::Shape::gable, .edge_length_m = 0.043, .noise_ratio = 0.2, .seed = 1})
            .noisy;
    return mesh;
}

const Mesh& coarse()
{
    static const Mesh mesh =
        synth::make_building({.shape = synth::Shape::gable, .edge_length_m = 0.35}).clean;
    return mesh;
}

void run(benchmark::State& state, const Mesh& reference, const Mesh& result)
{
    const auto threads = static_cast<std::size_t>(state.range(0));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::size_t queries = 0;
    double seconds = 0.0;
    for (auto _ : state)
    {
        const auto error = measure_surface_error(reference, result);
        if (!error)
        {
            state.SkipWithError(error.status.detail.c_str());
            return;
        }
        benchmark::DoNotOptimize(error->hausdorff);
        queries += error->reference_to_result.samples + error->result_to_reference.samples +
                   error->reference_samples_to_result.samples +
                   error->result_vertices_to_reference.samples;
        seconds += error->seconds;
    }
    state.counters["reference_faces"] = static_cast<double>(reference.n_faces());
    state.counters["result_faces"] = static_cast<double>(result.n_faces());
    state.counters["queries_per_s"] = static_cast<double>(queries) / seconds;
}

void BM_DenseReferenceCoarseResult(benchmark::State& state)
{
    run(state, dense(), coarse());
}

void BM_CoarseReferenceDenseResult(benchmark::State& state)
{
    run(state, coarse(), dense());
}

}  // namespace

BENCHMARK(BM_DenseReferenceCoarseResult)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_CoarseReferenceDenseResult)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_MAIN();
