// citylod_peers: runs citylod and its peers on the same inputs and vertex budgets and writes one
// JSON line per (case, budget, method) with time, size and the measured errors. The tables and
// plots of docs/benchmarks.md are rendered from that file by scripts/render-peers.py.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "citylod/core/metrics.h"

#include "allocator.h"
#include "cases.h"
#include "huge_pages.h"
#include "peer.h"
#include "whole_process.h"

namespace
{

using citylod::peers::BenchCase;
using citylod::peers::Method;
using nlohmann::json;

json distance_json(const citylod::DistanceStats& stats)
{
    return {{"mean", stats.mean}, {"rms", stats.rms}, {"max", stats.max}};
}

json measure(const BenchCase& bench_case, const citylod::Mesh& result)
{
    json record;
    const auto vs_input = citylod::measure_surface_error(bench_case.input, result);
    if (vs_input)
    {
        record["error_input"] = distance_json(vs_input->reference_to_result);
        record["error_input"]["hausdorff"] = vs_input->hausdorff;
        record["diagonal"] = vs_input->bbox_diagonal;
    }
    if (bench_case.truth)
    {
        const auto vs_truth = citylod::measure_surface_error(*bench_case.truth, result);
        if (vs_truth)
        {
            record["error_truth"] = {{"mean", vs_truth->mean_symmetric},
                                     {"hausdorff", vs_truth->hausdorff}};
        }
    }
    if (!bench_case.planes.empty() && bench_case.truth)
    {
        std::vector<citylod::ReferencePlane> planes;
        for (const auto& plane : bench_case.planes)
        {
            planes.push_back({plane.plane, plane.area_m2});
        }
        citylod::PlaneFidelityParams params;
        params.diagonal_m = bounding_box(*bench_case.truth).diagonal();
        const auto fidelity = citylod::measure_plane_fidelity(planes, result, params);
        if (fidelity)
        {
            record["planes"] = {
                {"truth", fidelity->true_planes},
                {"kept", fidelity->planes_present},
                {"share", fidelity->share_present},
                {"normal_deviation_deg", fidelity->area_weighted_normal_deviation_deg}};
        }
    }
    return record;
}

void run_case(const BenchCase& bench_case,
              const std::vector<std::pair<std::string, std::size_t>>& budgets,
              const std::string& series, std::ostream& out)
{
    for (const auto& [label, target] : budgets)
    {
        for (const Method method : citylod::peers::all_methods())
        {
            const auto result = citylod::peers::run_peer(method, bench_case.input, target);
            json record{{"series", series},
                        {"case", bench_case.name},
                        {"noise", bench_case.noise},
                        {"budget", label},
                        {"target_vertices", target},
                        {"input_vertices", bench_case.input.n_vertices()},
                        {"input_faces", bench_case.input.n_faces()},
                        {"method", citylod::peers::to_string(method)},
                        {"ok", result.ok}};
            if (result.ok)
            {
                record["seconds"] = result.seconds;
                record["vertices"] = result.mesh.n_vertices();
                record["faces"] = result.mesh.n_faces();
                record.update(measure(bench_case, result.mesh));
            }
            else
            {
                record["error"] = result.error;
            }
            out << record.dump() << '\n' << std::flush;
            std::cerr << "peers: " << series << ' ' << bench_case.name << " noise "
                      << bench_case.noise << ' ' << label << ' '
                      << citylod::peers::to_string(method) << '\n';
        }
    }
}

int usage()
{
    std::cerr << "usage: citylod_peers OUT.jsonl [--quick] [--real DIR]\n"
                 "       citylod_peers --whole MESH --vertices N [--threads N] [--skip-cgal]\n"
                 "       citylod_peers --make-block PATH [--faces N]\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv)
{
    citylod::cli::restart_with_huge_pages(argv);
    citylod::cli::tune_allocator();
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty())
    {
        return usage();
    }
    if (args[0] == "--whole")
    {
        return citylod::peers::whole_process_main(args);
    }
    if (args[0] == "--make-block")
    {
        return citylod::peers::make_block_main(args);
    }
    citylod::peers::CaseOptions options;
    bool quick = false;
    for (std::size_t i = 1; i < args.size(); ++i)
    {
        if (args[i] == "--quick")
        {
            quick = true;
        }
        else if (args[i] == "--real" && i + 1 < args.size())
        {
            options.real_mesh_dir = args[++i];
        }
        else
        {
            return usage();
        }
    }
    if (quick)
    {
        options.shapes = {"gable", "block"};
        options.noise_levels = {0.2};
    }
    // One thread: times compare single-threaded implementations (CGAL and meshoptimizer are).
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    std::ofstream out(args[0]);
    if (!out)
    {
        std::cerr << "citylod_peers: cannot write " << args[0] << '\n';
        return 1;
    }
    for (const auto& bench_case : citylod::peers::synthetic_cases(options))
    {
        run_case(bench_case, bench_case.budgets, "synthetic", out);
        if (bench_case.noise == 0.2)
        {
            run_case(bench_case,
                     citylod::peers::curve_budgets(bench_case.planes.size(),
                                                   bench_case.input.n_vertices()),
                     "curve", out);
        }
    }
    const BenchCase torus = citylod::peers::torus_case(options.seed);
    run_case(torus, torus.budgets, "torus", out);
    for (const auto& bench_case : citylod::peers::real_cases(options.real_mesh_dir))
    {
        run_case(bench_case, bench_case.budgets, "real", out);
    }
    return 0;
}
