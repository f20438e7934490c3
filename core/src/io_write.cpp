// write_mesh: OBJ, PLY (binary little endian by default, or ASCII) and OFF, in world coordinates
// (point + mesh origin). Text formats print 17 significant digits, which round-trips every double;
// PLY stores the doubles themselves. The file is serialised in memory, then written atomically.

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstring>
#include <string>
#include <vector>

#include "citylod/core/io.h"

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

void append_double(std::string& out, double value)
{
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 17);
    out.append(buffer, result.ptr);
}

template <class Integer>
void append_integer(std::string& out, Integer value)
{
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

void append_point(std::string& out, const Vec3d& p)
{
    append_double(out, p[0]);
    out += ' ';
    append_double(out, p[1]);
    out += ' ';
    append_double(out, p[2]);
}

template <class T>
void append_le(std::string& out, T value)
{
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
    if constexpr (std::endian::native == std::endian::big)
    {
        std::reverse(bytes.begin(), bytes.end());
    }
    out.append(bytes.data(), bytes.size());
}

std::string obj_bytes(const Compact& mesh)
{
    std::string out;
    out.reserve(mesh.points.size() * 64 + mesh.triangles.size() * 32 + 64);
    out += "# citylod mesh: ";
    append_integer(out, mesh.points.size());
    out += " vertices, ";
    append_integer(out, mesh.triangles.size());
    out += " faces\n";
    for (const Vec3d& p : mesh.points)
    {
        out += "v ";
        append_point(out, p);
        out += '\n';
    }
    for (const auto& t : mesh.triangles)
    {
        out += 'f';
        for (int v : t)
        {
            out += ' ';
            append_integer(out, v + 1);
        }
        out += '\n';
    }
    return out;
}

std::string off_bytes(const Compact& mesh)
{
    std::string out;
    out.reserve(mesh.points.size() * 62 + mesh.triangles.size() * 32 + 64);
    out += "OFF\n";
    append_integer(out, mesh.points.size());
    out += ' ';
    append_integer(out, mesh.triangles.size());
    out += " 0\n";
    for (const Vec3d& p : mesh.points)
    {
        append_point(out, p);
        out += '\n';
    }
    for (const auto& t : mesh.triangles)
    {
        out += '3';
        for (int v : t)
        {
            out += ' ';
            append_integer(out, v);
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
    out += "ply\nformat ";
    out += options.binary ? "binary_little_endian" : "ascii";
    out += " 1.0\ncomment citylod mesh, world coordinates\nelement vertex ";
    append_integer(out, mesh.points.size());
    out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
    append_integer(out, mesh.triangles.size());
    out += "\nproperty list uchar int vertex_indices\n";
    if (region)
    {
        out += "property int region\n";
    }
    if (color)
    {
        out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    out += "end_header\n";

    if (options.binary)
    {
        for (const Vec3d& p : mesh.points)
        {
            append_le(out, p[0]);
            append_le(out, p[1]);
            append_le(out, p[2]);
        }
        for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        {
            out += static_cast<char>(3);
            for (int v : mesh.triangles[f])
            {
                append_le(out, static_cast<std::int32_t>(v));
            }
            const auto source = static_cast<std::size_t>(mesh.face_source[f]);
            if (region)
            {
                append_le(out, options.face_region[source]);
            }
            if (color)
            {
                for (std::uint8_t channel : options.face_color[source])
                {
                    out += static_cast<char>(channel);
                }
            }
        }
        return out;
    }
    for (const Vec3d& p : mesh.points)
    {
        append_point(out, p);
        out += '\n';
    }
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    {
        out += '3';
        for (int v : mesh.triangles[f])
        {
            out += ' ';
            append_integer(out, v);
        }
        const auto source = static_cast<std::size_t>(mesh.face_source[f]);
        if (region)
        {
            out += ' ';
            append_integer(out, options.face_region[source]);
        }
        if (color)
        {
            for (std::uint8_t channel : options.face_color[source])
            {
                out += ' ';
                append_integer(out, static_cast<unsigned>(channel));
            }
        }
        out += '\n';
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
