// write_mesh: OBJ, PLY (binary little endian by default, or ASCII) and OFF, in world coordinates
// (point + mesh origin). The records are io_layout.h's (17 significant digits in text, the doubles
// themselves in binary PLY). The file is serialised in memory, then written atomically.

#include <array>
#include <string>
#include <vector>

#include "citylod/core/io.h"
#include "citylod/core/io_layout.h"

#include "detail/io_guard.h"
#include "detail/io_text.h"

namespace citylod
{
namespace
{

// The non-deleted part of a mesh with compact indices, and where per-face attributes come from.
struct Compact
{
    std::vector<Vec3d> points;                  // world coordinates
    std::vector<std::array<int, 3>> triangles;  // compact vertex indices
    std::vector<int> face_source;               // FaceHandle::idx() of each triangle
};

Compact compact(const Mesh& mesh)
{
    Compact out;
    const Vec3d origin = mesh_origin(mesh);
    std::vector<int> index(mesh.n_vertices(), -1);
    out.points.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices())
    {
        index[static_cast<std::size_t>(v.idx())] = static_cast<int>(out.points.size());
        out.points.push_back(mesh.point(v) + origin);
    }
    out.triangles.reserve(mesh.n_faces());
    out.face_source.reserve(mesh.n_faces());
    for (auto f : mesh.faces())
    {
        std::array<int, 3> t = {0, 0, 0};
        std::size_t k = 0;
        for (auto v : f.vertices())
        {
            if (k < 3)
            {
                t[k] = index[static_cast<std::size_t>(v.idx())];
            }
            ++k;
        }
        out.triangles.push_back(t);
        out.face_source.push_back(f.idx());
    }
    return out;
}

std::array<std::size_t, 3> compact_corners(const std::array<int, 3>& t)
{
    return {static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
            static_cast<std::size_t>(t[2])};
}

std::string obj_bytes(const Compact& mesh)
{
    std::string out;
    out.reserve(mesh.points.size() * 64 + mesh.triangles.size() * 32 + 64);
    append_obj_header(out, mesh.points.size(), mesh.triangles.size());
    for (const Vec3d& p : mesh.points)
    {
        append_obj_vertex(out, p);
    }
    for (const auto& t : mesh.triangles)
    {
        append_obj_face(out, compact_corners(t));
    }
    return out;
}

std::string off_bytes(const Compact& mesh)
{
    std::string out;
    out.reserve(mesh.points.size() * 62 + mesh.triangles.size() * 32 + 64);
    out += "OFF\n";
    append_text_integer(out, mesh.points.size());
    out += ' ';
    append_text_integer(out, mesh.triangles.size());
    out += " 0\n";
    for (const Vec3d& p : mesh.points)
    {
        append_text_point(out, p);
        out += '\n';
    }
    for (const auto& t : mesh.triangles)
    {
        out += '3';
        for (int v : t)
        {
            out += ' ';
            append_text_integer(out, v);
        }
        out += '\n';
    }
    return out;
}

std::string ply_bytes(const Compact& mesh, const WriteOptions& options)
{
    const bool region = !options.face_region.empty();
    const bool color = !options.face_color.empty();
    std::string out;
    const std::size_t per_face = options.binary ? 13 + 4 + 3 : 48;
    out.reserve(mesh.points.size() * (options.binary ? 24 : 62) + mesh.triangles.size() * per_face +
                512);
    append_ply_header(
        out, {.binary = options.binary,
              .vertices = mesh.points.size(),
              .faces = mesh.triangles.size(),
              .face_region = region,
              .face_color = color,
              .comment = options.ply_comment.empty() ? PlyLayout{}.comment : options.ply_comment});
    for (const Vec3d& p : mesh.points)
    {
        append_ply_vertex(out, options.binary, p);
    }
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    {
        const auto source = static_cast<std::size_t>(mesh.face_source[f]);
        append_ply_face(out, options.binary, compact_corners(mesh.triangles[f]),
                        region ? &options.face_region[source] : nullptr,
                        color ? &options.face_color[source] : nullptr);
    }
    return out;
}

// The file write_mesh writes, in memory; the errors are write_mesh's.
Status mesh_file_bytes(const Mesh& mesh, const std::filesystem::path& path,
                       const WriteOptions& options, std::string& bytes)
{
    const std::string name = path.string();
    return detail::guarded(
        name,
        [&]() -> Status
        {
            const MeshFormat format =
                options.format != MeshFormat::unknown ? options.format : format_from_path(path);
            if (format == MeshFormat::unknown || format == MeshFormat::stl)
            {
                return Status::error(
                    Errc::unknown_format,
                    detail::in_file(name,
                                    std::string("no writer for ") +
                                        (format == MeshFormat::stl ? "STL" : "this extension") +
                                        " (use .obj, .ply or .off)"));
            }
            const auto check_size = [&](std::size_t size, const char* what)
            {
                return size == 0 || size == mesh.n_faces()
                           ? Status::success()
                           : Status::error(
                                 Errc::bad_params,
                                 detail::in_file(
                                     name, std::string(what) + " has " + std::to_string(size) +
                                               " entries, the mesh " +
                                               std::to_string(mesh.n_faces()) + " faces"));
            };
            Status status = check_size(options.face_region.size(), "face_region");
            if (status)
            {
                status = check_size(options.face_color.size(), "face_color");
            }
            if (!status)
            {
                return status;
            }
            const Compact data = compact(mesh);
            switch (format)
            {
                case MeshFormat::obj:
                    bytes = obj_bytes(data);
                    break;
                case MeshFormat::off:
                    bytes = off_bytes(data);
                    break;
                case MeshFormat::ply:
                    bytes = ply_bytes(data, options);
                    break;
                case MeshFormat::stl:
                case MeshFormat::unknown:
                    break;
            }
            return Status::success();
        });
}

}  // namespace

Status write_mesh(const Mesh& mesh, const std::filesystem::path& path, const WriteOptions& options)
{
    std::string bytes;
    Status status = mesh_file_bytes(mesh, path, options, bytes);
    return status ? write_file_atomic(path, bytes) : status;
}

Status StagedFiles::write_mesh(const Mesh& mesh, const std::filesystem::path& path,
                               const WriteOptions& options)
{
    std::string bytes;
    Status status = mesh_file_bytes(mesh, path, options, bytes);
    if (!status)
    {
        discard();
        return status;
    }
    return write(path, bytes);
}

}  // namespace citylod
