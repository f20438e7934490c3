// Collapse-stage throughput: collapses per second on synthetic blocks of buildings, segmented once,
// collapsed to the automatic target (2 x planes).
//
//   bench_collapse [--benchmark_filter=...]
//
// BM_Collapse/<edge mm>/<chunk faces, thousands>/<threads>: the clean block (258k faces at 200 mm,
// 1.0M at 100 mm), so the figure is the engine's, not the filter's; chunk faces 0 collapses the
// mesh whole (CollapseParams::chunk_faces). BM_CollapseFiltered/...: the block with noise of 20%
// of the edge length, filtered first as `citylod simplify` does (the realistic case: costs are no
// longer ~0 inside the planes). Counters: collapses_per_s (wall time of the collapse call),
// per_core (the same per thread), faces, evaluations and heap pops per collapse.

#include <map>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "citylod/core/collapse.h"
#include "citylod/core/filter.h"
#include "citylod/core/segment.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

namespace
{

using namespace citylod;

struct Prepared
{
    Mesh mesh;
    Structure structure;
};

const Prepared& prepared(double edge_m, bool noisy)
{
    static std::map<std::pair<double, bool>, Prepared> cache;
    auto it = cache.find({edge_m, noisy});
    if (it == cache.end())
    {
        Prepared p;
        const auto building = synth::make_building({.shape = synth::Shape::block,
                                                    .edge_length_m = edge_m,
                                                    .noise_ratio = noisy ? 0.2 : 0.0});
        std::vector<Vec3d> normals;
        SegmentParams params;
        if (noisy)
        {
            p.mesh = building.noisy;
            auto filtered = filter(p.mesh, {});
            normals = std::move(filtered->face_normals);
            params = segment_params_after_filter(params, *filtered);
        }
        else
        {
            p.mesh = building.clean;
            p.mesh.update_face_normals();
        }
        auto structure = segment(p.mesh, normals, params);
        p.structure = std::move(*structure);
        it = cache.emplace(std::make_pair(edge_m, noisy), std::move(p)).first;
    }
    return it->second;
}

void run_collapse(benchmark::State& state, bool noisy)
{
    const double edge_m = static_cast<double>(state.range(0)) / 1000.0;
    const Prepared& input = prepared(edge_m, noisy);
    CollapseParams params;
    params.chunk_faces = static_cast<std::size_t>(state.range(1)) * 1024;
    const auto threads = static_cast<std::size_t>(state.range(2));
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::size_t collapses = 0;
    std::size_t evaluations = 0;
    std::size_t pops = 0;
    double seconds = 0.0;
    for (auto _ : state)
    {
        state.PauseTiming();
        Mesh mesh = input.mesh;
        state.ResumeTiming();
        const auto report = collapse(mesh, input.structure, params);
        collapses += report->collapses;
        evaluations += report->evaluations;
        pops += report->heap_pops;
        seconds += report->seconds;
    }
    const auto per_collapse = [&](std::size_t count)
    { return static_cast<double>(count) / static_cast<double>(collapses); };
    state.counters["faces"] = static_cast<double>(input.mesh.n_faces());
    state.counters["collapses_per_s"] = static_cast<double>(collapses) / seconds;
    state.counters["per_core"] =
        static_cast<double>(collapses) / seconds / static_cast<double>(threads);
    state.counters["evals_per_collapse"] = per_collapse(evaluations);
    state.counters["pops_per_collapse"] = per_collapse(pops);
}

void BM_Collapse(benchmark::State& state)
{
    run_collapse(state, false);
}

void BM_CollapseFiltered(benchmark::State& state)
{
    run_collapse(state, true);
}

}  // namespace

// Whole at both sizes, then the million faces in chunks of 64k on one thread and on two.
void collapse_cases(benchmark::internal::Benchmark* b)
{
    b->Args({200, 0, 1})->Args({100, 0, 1})->Args({100, 64, 1})->Args({100, 64, 2});
    b->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
}

BENCHMARK(BM_Collapse)->Apply(collapse_cases);
BENCHMARK(BM_CollapseFiltered)->Apply(collapse_cases);
BENCHMARK_MAIN();
