// citylod convert IN OUT: read, clean up and write a mesh in another format.

#include <spdlog/spdlog.h>

#include "citylod/core/io.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct ConvertOptions
{
    std::string input;
    std::string output;
    bool ascii = false;
    double weld_tolerance_m = 0.0;
    ThreadOption threads;
};

int run_convert(ConvertOptions& options)
{
    if (!options.threads.apply())
    {
        return kExitUsage;
    }
    if (format_from_path(options.output) == MeshFormat::unknown)
    {
        return report_failure(
            Status::error(Errc::unknown_format,
                          options.output + ": unknown output format (use .obj, .ply or .off)"));
    }
    auto loaded =
        read_mesh(options.input, ReadOptions{.weld_tolerance_m = options.weld_tolerance_m});
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    const Status written =
        write_mesh(loaded->mesh, options.output, WriteOptions{.binary = !options.ascii});
    if (!written)
    {
        return report_failure(written);
    }
    spdlog::info("wrote {} ({} vertices, {} faces)", options.output, loaded->mesh.n_vertices(),
                 loaded->mesh.n_faces());
    return kExitOk;
}

}  // namespace

void add_convert_command(CLI::App& app)
{
    auto options = std::make_shared<ConvertOptions>();
    CLI::App* command = app.add_subcommand(
        "convert", "Convert a mesh between formats (with the reader's clean-up)");
    command->add_option("IN", options->input, "Input mesh (OBJ, PLY, OFF, STL)")->required();
    command->add_option("OUT", options->output, "Output mesh (OBJ, PLY, OFF)")->required();
    command->add_flag("--ascii", options->ascii, "Write ASCII PLY instead of binary");
    command->add_option("--weld-tolerance", options->weld_tolerance_m,
                        "Weld vertices closer than this (m)");
    options->threads.add_to(*command);
    set_action(*command, options, run_convert);
}

}  // namespace citylod::cli
