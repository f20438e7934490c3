#include "citylod/scheduler/input_view.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "detail/format_file.h"

namespace citylod::scheduler
{
namespace
{

using Json = nlohmann::json;

constexpr const char* kFormat = "citylod-input-view";

// Far beyond any building frame, well inside what a double holds exactly as an integer.
constexpr double kMaxMillimetres = 1e15;

// The text is built by hand rather than through a JSON document: an input can have 10^5 faces,
// and the numbers are integers, so their text is the same on every platform.
void append_array(std::string& out, const char* key, const auto& values)
{
    out += ",\"";
    out += key;
    out += "\":[";
    for (std::size_t i = 0; i < values.size(); ++i)
    {
        if (i > 0)
        {
            out.push_back(',');
        }
        out += std::to_string(values[i]);
    }
    out.push_back(']');
}

}  // namespace

Status write_input_view(const std::filesystem::path& path, const Mesh& mesh, const Vec3d& frame,
                        std::size_t face_cap)
{
    InputView view;
    std::vector<int> index(mesh.n_vertices(), -1);
    for (const auto v : mesh.vertices())
    {
        index[static_cast<std::size_t>(v.idx())] = static_cast<int>(view.vertex_count++);
    }
    for ([[maybe_unused]] const auto f : mesh.faces())
    {
        ++view.face_count;
    }
    if (view.face_count > face_cap)
    {
        view.omitted = "more than " + std::to_string(face_cap) + " faces";
    }
    if (view.omitted.empty())
    {
        // point + (origin - frame): the LOD files' sums, so input and LODs share their frame.
        const Vec3d shift = mesh_origin(mesh) - frame;
        view.points_mm.reserve(3 * view.vertex_count);
        for (const auto v : mesh.vertices())
        {
            if (!view.omitted.empty())
            {
                break;
            }
            const Vec3d p = mesh.point(v) + shift;
            for (int axis = 0; axis < 3; ++axis)
            {
                const double mm = std::round(p[axis] * 1000.0);
                if (!(std::abs(mm) < kMaxMillimetres))
                {
                    view.omitted = "a point is not finite or too far from the building's origin";
                    break;
                }
                view.points_mm.push_back(static_cast<std::int64_t>(mm));
            }
        }
    }
    if (view.omitted.empty())
    {
        view.faces.reserve(3 * view.face_count);
        for (const auto f : mesh.faces())
        {
            for (const auto v : mesh.fv_range(f))
            {
                view.faces.push_back(
                    static_cast<std::uint32_t>(index[static_cast<std::size_t>(v.idx())]));
            }
        }
    }
    else
    {
        view.points_mm.clear();
    }
    std::string text = "{\"format\":\"";
    text += kFormat;
    text += "\",\"format_version\":1,\"vertices\":" + std::to_string(view.vertex_count) +
            ",\"faces\":" + std::to_string(view.face_count) + ",\"omitted\":" +
            (view.omitted.empty() ? std::string("null") : Json(view.omitted).dump());
    append_array(text, "points_mm", view.points_mm);
    append_array(text, "triangles", view.faces);
    text += "}\n";
    return write_file_atomic(path, text);
}

Result<InputView> read_input_view(const std::filesystem::path& path)
{
    Result<Json> read = detail::read_format_file<Json>(path, kFormat);
    if (!read)
    {
        return read.status;
    }
    const Json& document = *read;
    for (const char* key : {"vertices", "faces"})
    {
        if (!document.contains(key) || !document[key].is_number_unsigned())
        {
            return detail::format_error(path, std::string("/") + key, "missing or not a count");
        }
    }
    for (const char* key : {"points_mm", "triangles"})
    {
        if (!document.contains(key) || !document[key].is_array())
        {
            return detail::format_error(path, std::string("/") + key, "missing or not an array");
        }
    }
    InputView view;
    view.vertex_count = document["vertices"].get<std::size_t>();
    view.face_count = document["faces"].get<std::size_t>();
    const Json& omitted = document.value("omitted", Json());
    if (!omitted.is_null() && !omitted.is_string())
    {
        return detail::format_error(path, "/omitted", "neither null nor text");
    }
    view.omitted = omitted.is_string() ? omitted.get<std::string>() : std::string();
    const Json& points = document["points_mm"];
    const Json& faces = document["triangles"];
    const bool kept = view.omitted.empty();
    // Divided, not multiplied: a crafted count must not wrap around to the array's size.
    if (points.size() % 3 != 0 || points.size() / 3 != (kept ? view.vertex_count : 0))
    {
        return detail::format_error(path, "/points_mm",
                                    kept ? "not three numbers per vertex" : "not empty");
    }
    if (faces.size() % 3 != 0 || faces.size() / 3 != (kept ? view.face_count : 0))
    {
        return detail::format_error(path, "/triangles",
                                    kept ? "not three indices per face" : "not empty");
    }
    view.points_mm.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        if (!points[i].is_number_integer())
        {
            return detail::format_error(path, "/points_mm/" + std::to_string(i), "not an integer");
        }
        view.points_mm.push_back(points[i].get<std::int64_t>());
    }
    view.faces.reserve(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        if (!faces[i].is_number_unsigned() || faces[i].get<std::uint64_t>() >= view.vertex_count)
        {
            return detail::format_error(path, "/triangles/" + std::to_string(i),
                                        "not a vertex index");
        }
        view.faces.push_back(faces[i].get<std::uint32_t>());
    }
    return view;
}

}  // namespace citylod::scheduler
