#pragma once
//! \file io_layout.h
//! The records of write_mesh's OBJ and PLY files, for writers that produce such a file piece by
//! piece (a mesh too big to hold at once): built from these, their bytes are write_mesh's by
//! construction, and every mesh reader opens them. Text numbers have 17 significant digits, so a
//! double round-trips; binary PLY is little endian whatever the host.

#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "citylod/core/mesh.h"

namespace citylod
{

//! Appends a decimal integer.
template <class Integer>
void append_text_integer(std::string& out, Integer value)
{
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

//! Appends "x y z" (no line end).
void append_text_point(std::string& out, const Vec3d& p);

//! "# citylod mesh: <vertices> vertices, <faces> faces\n".
void append_obj_header(std::string& out, std::size_t vertices, std::size_t faces);
//! "v x y z\n".
void append_obj_vertex(std::string& out, const Vec3d& p);
//! "f a b c\n" for the 0-based \p corners (OBJ counts from 1).
void append_obj_face(std::string& out, const std::array<std::size_t, 3>& corners);

//! What a PLY header declares: double x, y, z per vertex, a uchar/int index list per face, then
//! the optional per-face properties.
struct PlyLayout
{
    bool binary = true;  //!< binary little endian, else ASCII
    std::size_t vertices = 0;
    std::size_t faces = 0;
    bool face_region = false;  //!< int region
    bool face_color = false;   //!< uchar red, green, blue
    //! The header's comment line: says which frame the coordinates are in.
    std::string_view comment = "citylod mesh, world coordinates";
};

//! The header up to and including "end_header\n".
void append_ply_header(std::string& out, const PlyLayout& layout);
//! One vertex record: three doubles (binary) or "x y z\n".
void append_ply_vertex(std::string& out, bool binary, const Vec3d& p);
//! One face record: the count 3 and the 0-based \p corners, then \p region and \p color when
//! given (the header must declare exactly those). \pre corners fit PLY's int.
void append_ply_face(std::string& out, bool binary, const std::array<std::size_t, 3>& corners,
                     const std::int32_t* region = nullptr,
                     const std::array<std::uint8_t, 3>* color = nullptr);

}  // namespace citylod
