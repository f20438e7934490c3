#pragma once
//! \file report_view.h
//! The interactive 3D view of the run report (and of `citylod render`): three.js, vendored from
//! Debian's libjs-three into the report's asset folder so the page opens offline from disk, and
//! one small data script per building loaded on demand. Classic scripts, not ES modules or
//! fetch(): browsers refuse both for pages opened from file://.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"
#include "citylod/scheduler/input_view.h"

namespace citylod::scheduler::detail
{

//! \p text with the HTML special characters as entities, for element text and quoted attributes.
[[nodiscard]] std::string escape_html(std::string_view text);

//! The three.js files a view page loads, in order, relative to the asset folder.
inline constexpr const char* kThreeScripts[] = {"three.min.js", "OrbitControls.js"};

//! Copies three.js (three.min.js, OrbitControls.js and its copyright file) into \p dir from
//! $CITYLOD_THREE_DIR, else /usr/share/javascript/three (libjs-three). \return the copied names
//! relative to \p dir, or io_error naming the missing or unwritable file.
[[nodiscard]] Result<std::vector<std::string>> vendor_three(const std::filesystem::path& dir);

//! The data script of one building: `citylodView.add(id, {input, lods: [{points, faces}]})`,
//! points point + mesh_origin - \p frame on a millimetre grid, finest LOD first. `input` is absent
//! without \p input, else {vertex_count, face_count, omitted (null or why not drawn), scale
//! (metres per unit of its points), points, faces}; its points are in \p frame already.
[[nodiscard]] std::string view_data_script(const std::string& id, std::span<const Mesh* const> lods,
                                           const InputView* input = nullptr,
                                           const Vec3d& frame = Vec3d(0.0, 0.0, 0.0));

//! One view's entry of the page: its id and data script (relative to the page).
struct ViewEntry
{
    std::string id;
    std::string script;
};

//! The HTML of the view: a building chooser, a canvas, the three.js script tags (\p assets is
//! the asset folder relative to the page), the viewer, and the first entry shown on load.
[[nodiscard]] std::string view_section_html(std::span<const ViewEntry> entries,
                                            const std::string& assets, int width = 960,
                                            int height = 480);

}  // namespace citylod::scheduler::detail
