// citylod info MESH: what a mesh file holds and what the reader had to repair.

#include <iostream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/tiler/components.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

nlohmann::json vec_json(const Vec3d& v)
{
    return nlohmann::json::array({v[0], v[1], v[2]});
}

nlohmann::json report_json(const LoadReport& r)
{
    return {{"format", to_string(r.format)},
            {"input_vertices", r.input_vertices},
            {"input_faces", r.input_faces},
            {"welded_vertices", r.welded_vertices},
            {"polygons_triangulated", r.polygons_triangulated},
            {"repeated_corners_removed", r.repeated_corners_removed},
            {"degenerate_faces", r.degenerate_faces},
            {"duplicate_faces", r.duplicate_faces},
            {"faces_flipped", r.faces_flipped},
            {"non_manifold_edges", r.non_manifold_edges},
            {"non_manifold_vertices", r.non_manifold_vertices},
            {"vertices_added_by_split", r.vertices_added_by_split},
            {"unreferenced_vertices", r.unreferenced_vertices},
            {"materials", r.materials},
            {"had_texcoords", r.had_texcoords},
            {"had_normals", r.had_normals}};
}

struct InfoOptions
{
    std::string path;
    bool json = false;
    double weld_tolerance_m = 0.0;
    ThreadOption threads;
};

int run_info(InfoOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    auto loaded =
        read_mesh(options.path, ReadOptions{.weld_tolerance_m = options.weld_tolerance_m});
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    const Mesh& mesh = loaded->mesh;
    const Vec3d origin = mesh_origin(mesh);
    const BoundingBox box = bounding_box(mesh);
    int components = 0;
    (void)tiler::face_components(mesh, components);
    std::size_t boundary_edges = 0;
    for (auto e : mesh.edges())
    {
        boundary_edges += mesh.is_boundary(e) ? 1U : 0U;
    }

    nlohmann::json info = {
        {"file", options.path},
        {"vertices", mesh.n_vertices()},
        {"faces", mesh.n_faces()},
        {"edges", mesh.n_edges()},
        {"origin", vec_json(origin)},
        {"bbox_min", vec_json(box.min + origin)},
        {"bbox_max", vec_json(box.max + origin)},
        {"bbox_diagonal", box.diagonal()},
        {"mean_edge_length", mean_edge_length(mesh)},
        {"surface_area", surface_area(mesh)},
        {"components", components},
        {"boundary_edges", boundary_edges},
        {"load_report", report_json(loaded->report)},
    };
    if (options.json)
    {
        std::cout << info.dump(2) << '\n';
        return kExitOk;
    }
    const LoadReport& r = loaded->report;
    std::cout << "file            " << options.path << " (" << to_string(r.format) << ")\n"
              << "vertices        " << mesh.n_vertices() << "\n"
              << "faces           " << mesh.n_faces() << "\n"
              << "components      " << components << "\n"
              << "boundary edges  " << boundary_edges << "\n"
              << "origin          " << info["origin"].dump() << "\n"
              << "bbox            " << info["bbox_min"].dump() << " .. " << info["bbox_max"].dump()
              << "\n"
              << "mean edge       " << info["mean_edge_length"].get<double>() << "\n"
              << "load report     " << report_json(r).dump() << "\n";
    return kExitOk;
}

}  // namespace

void add_info_command(CLI::App& app)
{
    auto options = std::make_shared<InfoOptions>();
    CLI::App* command = app.add_subcommand(
        "info", "Counts, bounding box, origin, components, borders and load repairs");
    command->add_option("MESH", options->path, "Mesh file (OBJ, PLY, OFF, STL)")->required();
    command->add_flag("--json", options->json, "Machine-readable output on stdout");
    command->add_option("--weld-tolerance", options->weld_tolerance_m,
                        "Weld vertices closer than this (m)");
    options->threads.add_to(*command);
    set_action(*command, options, run_info);
}

}  // namespace citylod::cli
