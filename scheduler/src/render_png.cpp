#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/render.h"

#include "detail/report_view.h"

namespace citylod::scheduler
{
namespace
{

std::string shell_quoted(const std::string& text)
{
    std::string out = "'";
    for (const char c : text)
    {
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return out + "'";
}

std::string last_line(const std::filesystem::path& path)
{
    std::ifstream in(path);
    std::string line;
    std::string last;
    while (std::getline(in, line))
    {
        if (!line.empty())
        {
            last = line;
        }
    }
    return last;
}

// Removes the scratch folder however the render ends.
class Scratch
{
public:
    Scratch()
    {
        std::random_device device;
        path_ = std::filesystem::temp_directory_path() /
                ("citylod-render-" + std::to_string(::getpid()) + "-" + std::to_string(device()));
        std::filesystem::create_directories(path_);
    }
    ~Scratch()
    {
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    Scratch(const Scratch&) = delete;
    Scratch& operator=(const Scratch&) = delete;
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

}  // namespace

std::string headless_browser(const RenderOptions& options)
{
    std::string browser = options.browser;
    if (browser.empty())
    {
        const char* env = std::getenv("CITYLOD_BROWSER");
        browser = env != nullptr && *env != '\0' ? env : "chromium";
    }
    // SwiftShader: WebGL without a GPU (CI machines, containers). The virtual time budget lets
    // the page's scripts run to the end before the screenshot or DOM dump is taken.
    std::string command = shell_quoted(browser) +
                          " --headless=new --disable-gpu --use-angle=swiftshader "
                          "--enable-unsafe-swiftshader --hide-scrollbars --mute-audio "
                          "--no-first-run --disable-extensions --virtual-time-budget=5000";
    if (::geteuid() == 0)
    {
        command += " --no-sandbox";  // Chromium refuses to start its sandbox as root
    }
    return command;
}

Status render_png(const Mesh& mesh, const std::filesystem::path& png, const RenderOptions& options)
{
    if (mesh.n_faces() == 0)
    {
        return Status::error(Errc::bad_params, "render: the mesh has no face");
    }
    if (options.width < 16 || options.width > 4096 || options.height < 16 || options.height > 4096)
    {
        return Status::error(Errc::bad_params, "render: the image size must be 16..4096 pixels");
    }
    const Scratch scratch;
    auto three = detail::vendor_three(scratch.path() / "assets");
    if (!three)
    {
        return three.status;
    }
    const Mesh* lods[] = {&mesh};
    if (Status written = write_file_atomic(scratch.path() / "assets/mesh.js",
                                           detail::view_data_script("mesh", lods));
        !written)
    {
        return written;
    }
    const detail::ViewEntry entries[] = {{"mesh", "assets/mesh.js"}};
    const std::string page =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>citylod "
        "render</title></head><body>\n" +
        detail::view_section_html(entries, "assets", options.width, options.height) +
        "</body></html>\n";
    if (Status written = write_file_atomic(scratch.path() / "page.html", page); !written)
    {
        return written;
    }
    const std::filesystem::path shot = scratch.path() / "shot.png";
    const std::filesystem::path log = scratch.path() / "browser.log";
    const std::string command =
        headless_browser(options) + " --user-data-dir=" + shell_quoted(scratch.path() / "profile") +
        " --window-size=" + std::to_string(options.width) + "," + std::to_string(options.height) +
        " --screenshot=" + shell_quoted(shot) + " " +
        shell_quoted("file://" + (scratch.path() / "page.html").string() + "#view-only") + " >" +
        shell_quoted(log) + " 2>&1";
    const int status = std::system(command.c_str());
    std::error_code error;
    if (status != 0 || !std::filesystem::is_regular_file(shot, error))
    {
        return Status::error(Errc::io_error, png.string() +
                                                 ": the browser did not draw the mesh (" +
                                                 headless_browser(options) + "): " +
                                                 (WIFEXITED(status) && WEXITSTATUS(status) == 127
                                                      ? std::string("not found (Debian: chromium)")
                                                      : last_line(log)));
    }
    std::ifstream in(shot, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    return write_file_atomic(png, bytes.str());
}

}  // namespace citylod::scheduler
