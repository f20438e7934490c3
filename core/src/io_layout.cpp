// The OBJ and PLY records of write_mesh (io_write.cpp) and of the scheduler's streamed whole-run
// mesh: one definition, so the two cannot drift apart byte by byte.

#include "citylod/core/io_layout.h"

#include <algorithm>
#include <bit>

namespace citylod
{
namespace
{

void append_text_double(std::string& out, double value)
{
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 17);
    out.append(buffer, result.ptr);
}

template <class T>
void append_little_endian(std::string& out, T value)
{
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
    if constexpr (std::endian::native == std::endian::big)
    {
        std::reverse(bytes.begin(), bytes.end());
    }
    out.append(bytes.data(), bytes.size());
}

}  // namespace

void append_text_point(std::string& out, const Vec3d& p)
{
    append_text_double(out, p[0]);
    out += ' ';
    append_text_double(out, p[1]);
    out += ' ';
    append_text_double(out, p[2]);
}

void append_obj_header(std::string& out, std::size_t vertices, std::size_t faces)
{
    out += "# citylod mesh: ";
    append_text_integer(out, vertices);
    out += " vertices, ";
    append_text_integer(out, faces);
    out += " faces\n";
}

void append_obj_vertex(std::string& out, const Vec3d& p)
{
    out += "v ";
    append_text_point(out, p);
    out += '\n';
}

void append_obj_face(std::string& out, const std::array<std::size_t, 3>& corners)
{
    out += 'f';
    for (std::size_t v : corners)
    {
        out += ' ';
        append_text_integer(out, v + 1);
    }
    out += '\n';
}

void append_ply_header(std::string& out, const PlyLayout& layout)
{
    out += "ply\nformat ";
    out += layout.binary ? "binary_little_endian" : "ascii";
    out += " 1.0\ncomment ";
    out += layout.comment;
    out += "\nelement vertex ";
    append_text_integer(out, layout.vertices);
    out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
    append_text_integer(out, layout.faces);
    out += "\nproperty list uchar int vertex_indices\n";
    if (layout.face_region)
    {
        out += "property int region\n";
    }
    if (layout.face_color)
    {
        out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    out += "end_header\n";
}

void append_ply_vertex(std::string& out, bool binary, const Vec3d& p)
{
    if (binary)
    {
        append_little_endian(out, p[0]);
        append_little_endian(out, p[1]);
        append_little_endian(out, p[2]);
        return;
    }
    append_text_point(out, p);
    out += '\n';
}

void append_ply_face(std::string& out, bool binary, const std::array<std::size_t, 3>& corners,
                     const std::int32_t* region, const std::array<std::uint8_t, 3>* color)
{
    if (binary)
    {
        out += static_cast<char>(3);
        for (std::size_t v : corners)
        {
            append_little_endian(out, static_cast<std::int32_t>(v));
        }
        if (region != nullptr)
        {
            append_little_endian(out, *region);
        }
        if (color != nullptr)
        {
            for (std::uint8_t channel : *color)
            {
                out += static_cast<char>(channel);
            }
        }
        return;
    }
    out += '3';
    for (std::size_t v : corners)
    {
        out += ' ';
        append_text_integer(out, v);
    }
    if (region != nullptr)
    {
        out += ' ';
        append_text_integer(out, *region);
    }
    if (color != nullptr)
    {
        for (std::uint8_t channel : *color)
        {
            out += ' ';
            append_text_integer(out, static_cast<unsigned>(channel));
        }
    }
    out += '\n';
}

}  // namespace citylod
