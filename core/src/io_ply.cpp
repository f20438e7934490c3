// PLY reader: ASCII and binary (little and big endian). The vertex element's x/y/z may have any
// numeric type and sit among any other properties (normals, colours, labels: skipped); the face
// element's vertex_indices (or vertex_index) list may have any count and index integer types; other
// elements are skipped record by record. This file finds the layout and holds the shared checks;
// the two encodings have a file each.

#include <array>
#include <string>

#include "detail/io_ply_body.h"
#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{

Status find_ply_layout(const PlyHeader& header, std::string_view name, PlyLayout& layout)
{
    for (std::size_t e = 0; e < header.elements.size(); ++e)
    {
        if (header.elements[e].name == "vertex")
        {
            layout.vertex_element = static_cast<int>(e);
        }
        else if (header.elements[e].name == "face")
        {
            layout.face_element = static_cast<int>(e);
        }
    }
    if (layout.vertex_element < 0)
    {
        return Status::error(Errc::parse_error,
                             in_file(name, "PLY header declares no 'vertex' element"));
    }
    const PlyElement& vertex = header.elements[static_cast<std::size_t>(layout.vertex_element)];
    constexpr std::array<std::string_view, 3> kAxes = {"x", "y", "z"};
    for (std::size_t a = 0; a < 3; ++a)
    {
        layout.xyz[a] = vertex.find(kAxes[a]);
        if (layout.xyz[a] < 0 || vertex.properties[static_cast<std::size_t>(layout.xyz[a])].is_list)
        {
            return Status::error(Errc::parse_error,
                                 in_file(name, "PLY vertex element has no scalar property " +
                                                   std::string(kAxes[a])));
        }
    }
    if (vertex.count > kMaxSoupVertices)
    {
        return Status::error(Errc::parse_error,
                             in_file(name, "more vertices than 32-bit indices can address"));
    }
    if (layout.face_element >= 0)
    {
        const PlyElement& face = header.elements[static_cast<std::size_t>(layout.face_element)];
        layout.indices = face.find("vertex_indices");
        if (layout.indices < 0)
        {
            layout.indices = face.find("vertex_index");
        }
        if (layout.indices < 0 ||
            !face.properties[static_cast<std::size_t>(layout.indices)].is_list)
        {
            return Status::error(
                Errc::parse_error,
                in_file(name, "PLY face element has no vertex_indices list property"));
        }
        if (!ply_type_is_integer(face.properties[static_cast<std::size_t>(layout.indices)].type))
        {
            return Status::error(Errc::parse_error,
                                 in_file(name, "PLY face vertex_indices are not integers"));
        }
    }
    return Status::success();
}

Status PlySink::check_index(long long index, const PlyElement& element, std::size_t face,
                            std::size_t at) const
{
    if (index < 0 || index > static_cast<long long>(kMaxSoupVertices) ||
        (vertices_known_before_faces() && static_cast<std::size_t>(index) >= soup_.points.size()))
    {
        return face_error(element, face, at,
                          "vertex index " + std::to_string(index) + " out of range (" +
                              std::to_string(vertex_count()) + " vertices)");
    }
    return Status::success();
}

Status PlySink::check_late_indices() const
{
    if (layout_.face_element < 0 || vertices_known_before_faces())
    {
        return Status::success();
    }
    const PlyElement& face = header_.elements[static_cast<std::size_t>(layout_.face_element)];
    for (std::size_t f = 0; f < soup_.face_count(); ++f)
    {
        for (std::uint32_t i = soup_.offsets[f]; i < soup_.offsets[f + 1]; ++i)
        {
            if (soup_.indices[i] >= soup_.points.size())
            {
                return face_error(face, f, 0,
                                  "vertex index " + std::to_string(soup_.indices[i]) +
                                      " out of range (" + std::to_string(soup_.points.size()) +
                                      " vertices)");
            }
        }
    }
    return Status::success();
}

Status PlySink::face_error(const PlyElement& element, std::size_t face, std::size_t at,
                           const std::string& problem) const
{
    const std::string text = ordinal_of(element, face) + ": " + problem;
    return Status::error(Errc::parse_error,
                         at > 0 ? at_line(name_, at, text) : in_file(name_, text));
}

Status PlySink::truncated(const PlyElement& element, std::size_t record) const
{
    return Status::error(Errc::parse_error, in_file(name_, "truncated: the data ends in " +
                                                               ordinal_of(element, record)));
}

Status parse_ply(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                 LoadReport& report)
{
    PlyHeader header;
    Status status = parse_ply_header(bytes, name, header);
    if (!status)
    {
        return status;
    }
    PlyLayout layout;
    status = find_ply_layout(header, name, layout);
    if (!status)
    {
        return status;
    }
    const std::string_view data = bytes.substr(header.data_offset);
    return header.encoding == PlyEncoding::ascii
               ? parse_ply_ascii(header, layout, name, data, soup, report)
               : parse_ply_binary(header, layout, name, data, soup, report);
}

}  // namespace citylod::detail
