// The baseline of the city benchmark (scripts/bench-city.sh): the core's work on every building of
// a city, one building after another on one thread, without the scheduler. Per building: load it
// from the city (as a run does), simplify with the config's LOD chain and locked vertices, and
// measure each LOD's error against the input (the manifest's figures). Prints one JSON line.
//
// Usage: bench_city_core CONFIG.json

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "citylod/config/load.h"
#include "citylod/core/metrics.h"
#include "citylod/core/simplify.h"
#include "citylod/scheduler/run.h"
#include "citylod/tiler/city.h"

#include "allocator.h"
#include "huge_pages.h"

namespace
{

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

int fail(const std::string& message)
{
    std::fprintf(stderr, "bench_city_core: %s\n", message.c_str());
    return 1;
}

}  // namespace

int main(int argc, char** argv)
{
    using namespace citylod;
    // The same start as the CLI's `run`, so that the comparison is of the scheduler alone.
    cli::restart_with_huge_pages(argv);
    cli::tune_allocator();
    if (argc != 2)
    {
        return fail("usage: bench_city_core CONFIG.json");
    }
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    auto config = config::load_run_config(argv[1]);
    if (!config)
    {
        return fail(config.status.detail);
    }
    const auto open_start = Clock::now();
    auto city = tiler::City::open(scheduler::city_input_spec(*config));
    if (!city)
    {
        return fail(city.status.detail);
    }
    const double open_s = seconds_since(open_start);

    double load_s = 0.0;
    double core_s = 0.0;
    std::size_t faces_in = 0;
    std::size_t failed = 0;
    const auto& buildings = (*city)->buildings();
    for (std::size_t i = 0; i < buildings.size(); ++i)
    {
        const auto load_start = Clock::now();
        auto loaded = (*city)->load_building(i);
        load_s += seconds_since(load_start);
        if (!loaded || loaded->mesh.n_faces() == 0)
        {
            ++failed;
            continue;
        }
        const auto core_start = Clock::now();
        Mesh& mesh = loaded->mesh;
        faces_in += mesh.n_faces();
        const Mesh reference = mesh;
        std::vector<std::uint8_t> locks(loaded->locked_vertices.begin(),
                                        loaded->locked_vertices.end());
        locks.resize(locks.empty() ? 0 : mesh.n_vertices(), 0);
        auto report = simplify(mesh, config->simplify, config->lods, locks);
        if (!report)
        {
            ++failed;
            continue;
        }
        std::vector<LodSnapshot> lods = std::move(report->collapse.lods);
        if (lods.empty())
        {
            mesh.garbage_collection();
            LodSnapshot only;
            only.mesh = std::move(mesh);
            lods.push_back(std::move(only));
        }
        for (const LodSnapshot& lod : lods)
        {
            if (!measure_surface_error(reference, lod.mesh, config->metrics))
            {
                ++failed;
            }
        }
        core_s += seconds_since(core_start);
    }
    std::printf(
        "{\"buildings\": %zu, \"failed\": %zu, \"faces_in\": %zu, \"open_s\": %.3f, "
        "\"load_s\": %.3f, \"core_s\": %.3f, \"core_faces_per_s\": %.0f}\n",
        buildings.size(), failed, faces_in, open_s, load_s, core_s,
        core_s > 0.0 ? static_cast<double>(faces_in) / core_s : 0.0);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
