#pragma once
// What the two PLY body parsers (binary, ASCII) share: where x/y/z and the face indices are, the
// soup they fill and the checks and messages on the records.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/io.h"

#include "detail/io_ply_header.h"

namespace citylod::detail
{

//! Where the parser finds what it needs; -1 when absent.
struct PlyLayout
{
    int vertex_element = -1;
    int face_element = -1;
    std::array<int, 3> xyz = {-1, -1, -1};
    int indices = -1;
};

//! Finds the vertex element's x/y/z and the face element's index list; parse_error when missing.
[[nodiscard]] Status find_ply_layout(const PlyHeader& header, std::string_view name,
                                     PlyLayout& layout);

//! "face 12 of 40", to name a record in messages.
inline std::string ordinal_of(const PlyElement& element, std::size_t record)
{
    return element.name + " " + std::to_string(record) + " of " + std::to_string(element.count);
}

//! The soup being filled and the record checks both encodings share.
class PlySink
{
public:
    PlySink(const PlyHeader& header, const PlyLayout& layout, std::string_view name,
            PolygonSoup& soup, LoadReport& report)
        : header_(header), layout_(layout), name_(name), soup_(soup), report_(report)
    {
    }

protected:
    //! \p at: the line for ASCII files, 0 for binary ones.
    [[nodiscard]] Status check_index(long long index, const PlyElement& element, std::size_t face,
                                     std::size_t at) const;
    //! Faces declared before the vertices are checked once the vertex count is known.
    [[nodiscard]] Status check_late_indices() const;
    [[nodiscard]] Status face_error(const PlyElement& element, std::size_t face, std::size_t at,
                                    const std::string& problem) const;
    [[nodiscard]] Status truncated(const PlyElement& element, std::size_t record) const;

    const PlyHeader& header_;
    const PlyLayout& layout_;
    std::string_view name_;
    PolygonSoup& soup_;
    LoadReport& report_;
    std::vector<std::uint32_t> corners_;

private:
    [[nodiscard]] bool vertices_known_before_faces() const
    {
        return layout_.vertex_element < layout_.face_element;
    }
    [[nodiscard]] std::size_t vertex_count() const
    {
        return header_.elements[static_cast<std::size_t>(layout_.vertex_element)].count;
    }
};

[[nodiscard]] Status parse_ply_binary(const PlyHeader& header, const PlyLayout& layout,
                                      std::string_view name, std::string_view data,
                                      PolygonSoup& soup, LoadReport& report);
[[nodiscard]] Status parse_ply_ascii(const PlyHeader& header, const PlyLayout& layout,
                                     std::string_view name, std::string_view data,
                                     PolygonSoup& soup, LoadReport& report);

}  // namespace citylod::detail
