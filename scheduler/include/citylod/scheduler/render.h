#pragma once
//! \file render.h
//! A still image of one mesh (`citylod render`): the run report's 3D view, drawn by a headless
//! Chromium into a PNG. The browser draws exactly what the report shows, so images in docs and
//! issues match what users see, and no second renderer is maintained.

#include <filesystem>
#include <string>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::scheduler
{

struct RenderOptions
{
    int width = 960;
    int height = 480;
    //! The browser; empty: $CITYLOD_BROWSER, else `chromium` on the PATH.
    std::string browser;
};

//! The browser command a render (and the report's browser test) runs, with the flags for headless
//! WebGL (SwiftShader) and, as root, --no-sandbox.
[[nodiscard]] std::string headless_browser(const RenderOptions& options = {});

//! Draws \p mesh (finest view of the report: faces coloured by the semantic rule) into \p png,
//! written atomically. \return bad_params (empty mesh, size out of 16..4096), io_error (three.js
//! or the browser missing, the browser failing; the detail names the command) .
[[nodiscard]] Status render_png(const Mesh& mesh, const std::filesystem::path& png,
                                const RenderOptions& options = {});

}  // namespace citylod::scheduler
