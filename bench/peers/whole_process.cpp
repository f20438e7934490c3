#include "whole_process.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <chrono>
#include <cmath>
#include <iostream>
#include <meshoptimizer.h>

#include <tbb/global_control.h>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"
#include "citylod/synth/building.h"

#include "peer.h"

namespace citylod::peers
{
namespace
{

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

void print(const char* tool, double seconds, std::size_t vertices, std::size_t faces)
{
    std::cout << tool << "\tseconds " << seconds << "\tvertices " << vertices << "\tfaces " << faces
              << '\n'
              << std::flush;
}

bool run_citylod_whole(const std::string& input, std::size_t target, int threads)
{
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    const auto start = Clock::now();
    auto loaded = read_mesh(input);
    if (!loaded)
    {
        std::cerr << loaded.status.detail << '\n';
        return false;
    }
    SimplifyParams params;
    params.collapse.target_vertices = target;
    const auto report = simplify(loaded->mesh, params);
    if (!report)
    {
        std::cerr << report.status.detail << '\n';
        return false;
    }
    if (!write_mesh(loaded->mesh, "whole_citylod.ply"))
    {
        return false;
    }
    const std::string name = "citylod (" + std::to_string(threads) + " threads)";
    print(name.c_str(), seconds_since(start), loaded->mesh.n_vertices(), loaded->mesh.n_faces());
    std::cout << "  load+filter+segment+collapse: filter " << report->filter_seconds
              << " s, segment " << report->segment_seconds << " s, collapse "
              << report->collapse_seconds << " s\n";
    return true;
}

// meshoptimizer has no reader: it gets citylod's (the fastest here) and its writer, so only the
// simplifier differs; \p simplify is one of its runs (peer_meshopt.cpp).
template <class Simplify>
bool run_meshopt_whole(const std::string& input, const char* tool, const char* output,
                       const Simplify& simplify)
{
    const auto start = Clock::now();
    auto loaded = read_mesh(input);
    if (!loaded)
    {
        return false;
    }
    const PeerResult result = simplify(loaded->mesh);
    if (!write_mesh(result.mesh, output))
    {
        return false;
    }
    print(tool, seconds_since(start), result.mesh.n_vertices(), result.mesh.n_faces());
    return true;
}

bool run_cgal_whole(const std::string& input, std::size_t target)
{
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
    namespace PMP = CGAL::Polygon_mesh_processing;
    namespace SMS = CGAL::Surface_mesh_simplification;
    const auto start = Clock::now();
    std::vector<Kernel::Point_3> points;
    std::vector<std::vector<std::size_t>> polygons;
    if (!CGAL::IO::read_polygon_soup(input, points, polygons))
    {
        std::cerr << "CGAL cannot read " << input << '\n';
        return false;
    }
    PMP::repair_polygon_soup(points, polygons);
    PMP::orient_polygon_soup(points, polygons);
    SurfaceMesh mesh;
    PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    // Lindstrom-Turk is edge_collapse's default policy; for a closed mesh E is about 3 V.
    SMS::Count_stop_predicate<SurfaceMesh> stop(3 * target);
    SMS::edge_collapse(mesh, stop);
    mesh.collect_garbage();
    if (!CGAL::IO::write_polygon_mesh("whole_cgal_lt.ply", mesh))
    {
        return false;
    }
    print("CGAL LT (soup repair + collapse)", seconds_since(start), mesh.number_of_vertices(),
          mesh.number_of_faces());
    return true;
}

}  // namespace

int whole_process_main(const std::vector<std::string>& args)
{
    std::string input;
    std::size_t target = 0;
    int threads = 2;
    bool skip_cgal = false;
    for (std::size_t i = 0; i < args.size(); ++i)
    {
        if (args[i] == "--whole" && i + 1 < args.size())
        {
            input = args[++i];
        }
        else if (args[i] == "--vertices" && i + 1 < args.size())
        {
            target = std::stoul(args[++i]);
        }
        else if (args[i] == "--threads" && i + 1 < args.size())
        {
            threads = std::stoi(args[++i]);
        }
        else if (args[i] == "--skip-cgal")
        {
            skip_cgal = true;
        }
    }
    if (input.empty() || target == 0)
    {
        std::cerr << "usage: citylod_peers --whole MESH --vertices N [--threads N] [--skip-cgal]\n";
        return 2;
    }
    bool ok = run_citylod_whole(input, target, threads);
    ok = run_citylod_whole(input, target, 1) && ok;
    // One call at the index budget of a closed mesh of `target` vertices (about 2 faces, so 6
    // indices, per vertex): the reference figure. Then the search for the vertex budget.
    ok = run_meshopt_whole(input, "meshoptimizer (one call, 6 x target indices)",
                           "whole_meshopt_once.ply",
                           [&](const Mesh& mesh) { return run_meshopt_once(mesh, 6 * target); }) &&
         ok;
    ok = run_meshopt_whole(input, "meshoptimizer (search for the vertex budget)",
                           "whole_meshopt.ply",
                           [&](const Mesh& mesh) { return run_meshopt(mesh, target); }) &&
         ok;
    if (!skip_cgal)
    {
        ok = run_cgal_whole(input, target) && ok;
    }
    return ok ? 0 : 1;
}

int make_block_main(const std::vector<std::string>& args)
{
    std::string path;
    double faces = 1.5e6;
    for (std::size_t i = 0; i < args.size(); ++i)
    {
        if (args[i] == "--make-block" && i + 1 < args.size())
        {
            path = args[++i];
        }
        else if (args[i] == "--faces" && i + 1 < args.size())
        {
            faces = std::stod(args[++i]);
        }
    }
    if (path.empty())
    {
        std::cerr << "usage: citylod_peers --make-block PATH [--faces N]\n";
        return 2;
    }
    // Face count scales with 1 / edge^2: measure at a coarse edge, then solve for the target.
    synth::BuildingSpec spec;
    spec.shape = synth::Shape::block;
    spec.edge_length_m = 1.0;
    spec.noise_ratio = 0.2;
    const double coarse_faces = static_cast<double>(synth::make_building(spec).noisy.n_faces());
    spec.edge_length_m = std::sqrt(coarse_faces / faces);
    const auto building = synth::make_building(spec);
    if (!write_mesh(building.noisy, path))
    {
        std::cerr << "cannot write " << path << '\n';
        return 1;
    }
    std::cout << path << ": " << building.noisy.n_faces() << " faces, " << building.planes.size()
              << " truth planes, edge " << spec.edge_length_m << " m\n";
    return 0;
}

}  // namespace citylod::peers
