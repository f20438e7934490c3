// citylod render MESH OUT.png: a still image of a building, as the run report's 3D view shows it.

#include <spdlog/spdlog.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/render.h"

#include "cli.h"
#include "commands.h"

namespace citylod::cli
{
namespace
{

struct RenderCommandOptions
{
    std::string input;
    std::string output;
    scheduler::RenderOptions render;
};

int run_render(RenderCommandOptions& options)
{
    auto loaded = read_mesh(options.input);
    if (!loaded)
    {
        return report_failure(loaded.status);
    }
    if (Status drawn = scheduler::render_png(loaded->mesh, options.output, options.render); !drawn)
    {
        return report_failure(drawn);
    }
    spdlog::info("wrote {} ({}x{} pixels, {} faces)", options.output, options.render.width,
                 options.render.height, loaded->mesh.n_faces());
    return kExitOk;
}

}  // namespace

void add_render_command(CLI::App& app)
{
    auto options = std::make_shared<RenderCommandOptions>();
    CLI::App* command = app.add_subcommand(
        "render", "Draw a mesh into a PNG, as the run report's 3D view (headless Chromium)");
    command->add_option("MESH", options->input, "Mesh (OBJ, PLY, OFF, STL)")->required();
    command->add_option("OUT", options->output, "PNG to write")->required();
    command->add_option("--width", options->render.width, "Image width in pixels")
        ->capture_default_str();
    command->add_option("--height", options->render.height, "Image height in pixels")
        ->capture_default_str();
    command->add_option("--browser", options->render.browser,
                        "Chromium executable (default: $CITYLOD_BROWSER, else chromium)");
    set_action(*command, options, run_render);
}

}  // namespace citylod::cli
