// Collapse-stage throughput: collapses per second on a dense synthetic building, segmented once.
//
//   bench_collapse [--benchmark_filter=...]   (counters: collapses_per_s, faces)

#include <map>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "citylod/core/collapse.h"
#include "citylod/core/segment.h"
#include "citylod/synth/building.h"

namespace
{

using namespace citylod;

struct Prepared
{
    Mesh mesh;
    Structure structure;
};

const Prepared& prepared(double edge_m)
{
    static std::map<double, Prepared> cache;
    auto it = cache.find(edge_m);
    if (it == cache.end())
    {
        Prepared p;
        // The clean block: the bench measures the collapse, not how well noise was filtered away.
        p.mesh = synth::make_building(
                     {.shape = synth::Shape::block, .edge_length_m = edge_m, .noise_ratio = 0.0})
                     .clean;
        p.mesh.update_face_normals();
        auto structure = segment(p.mesh, {});
        p.structure = std::move(*structure);
        it = cache.emplace(edge_m, std::move(p)).first;
    }
    return it->second;
}

void BM_Collapse(benchmark::State& state)
{
    const double edge_m = static_cast<double>(state.range(0)) / 1000.0;
    const Prepared& input = prepared(edge_m);
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    std::size_t collapses = 0;
    double seconds = 0.0;
    for (auto _ : state)
    {
        state.PauseTiming();
        Mesh mesh = input.mesh;
        state.ResumeTiming();
        const auto report = collapse(mesh, input.structure, {});
        collapses += report->collapses;
        seconds += report->seconds;
    }
    state.counters["faces"] = static_cast<double>(input.mesh.n_faces());
    state.counters["collapses_per_s"] = static_cast<double>(collapses) / seconds;
}

}  // namespace

BENCHMARK(BM_Collapse)->Arg(200)->Arg(60)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
