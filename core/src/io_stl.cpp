// STL reader, ASCII and binary. A binary file is recognised by its size (84 + 50 n bytes for the n
// triangles its header declares), not by the "solid" keyword: many binary exporters start their
// 80-byte header with "solid". STL has no shared vertices: every triangle brings its own three
// corners, which build_mesh welds.

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <vector>

#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

constexpr std::size_t kHeaderSize = 84;
constexpr std::size_t kTriangleSize = 50;

std::uint32_t load_u32_le(const char* p)
{
    std::array<unsigned char, 4> b;
    std::memcpy(b.data(), p, 4);
    return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8U) |
           (static_cast<std::uint32_t>(b[2]) << 16U) | (static_cast<std::uint32_t>(b[3]) << 24U);
}

float load_f32_le(const char* p)
{
    return std::bit_cast<float>(load_u32_le(p));
}

bool equals_lower(std::string_view token, std::string_view keyword)
{
    if (token.size() != keyword.size())
    {
        return false;
    }
    for (std::size_t i = 0; i < token.size(); ++i)
    {
        const char c = token[i];
        const char lower = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
        if (lower != keyword[i])
        {
            return false;
        }
    }
    return true;
}

Status parse_binary(std::string_view bytes, std::string_view name, PolygonSoup& soup)
{
    const std::size_t count = load_u32_le(bytes.data() + 80);
    if (3 * count > kMaxSoupVertices)
    {
        return Status::error(Errc::parse_error,
                             in_file(name, "more vertices than 32-bit indices can address"));
    }
    soup.points.reserve(3 * count);
    soup.indices.reserve(3 * count);
    soup.offsets.reserve(count + 1);
    for (std::size_t t = 0; t < count; ++t)
    {
        const char* record = bytes.data() + kHeaderSize + kTriangleSize * t;
        std::array<std::uint32_t, 3> corners{};
        for (std::size_t c = 0; c < 3; ++c)
        {
            const char* p = record + 12 + 12 * c;  // after the facet normal, which is recomputed
            const double x = load_f32_le(p);
            const double y = load_f32_le(p + 4);
            const double z = load_f32_le(p + 8);
            if (!all_finite(x, y, z))
            {
                return Status::error(Errc::invalid_geometry,
                                     in_file(name, "triangle " + std::to_string(t) +
                                                       ": coordinate is NaN or infinite"));
            }
            corners[c] = static_cast<std::uint32_t>(soup.points.size());
            soup.points.emplace_back(x, y, z);
        }
        soup.add_face(corners);
    }
    return Status::success();
}

class AsciiStlParser
{
public:
    AsciiStlParser(std::string_view bytes, std::string_view name, PolygonSoup& soup)
        : name_(name), soup_(soup), lines_(bytes)
    {
    }

    Status parse()
    {
        const char* begin = nullptr;
        const char* end = nullptr;
        while (lines_.next(begin, end))
        {
            const char* p = skip_blanks(begin, end);
            if (p == end)
            {
                continue;
            }
            const char* q = skip_token(p, end);
            Status status = statement({p, static_cast<std::size_t>(q - p)}, q, end);
            if (!status)
            {
                return status;
            }
        }
        if (in_facet_)
        {
            return error("truncated: the file ends inside a facet");
        }
        return Status::success();
    }

private:
    Status statement(std::string_view keyword, const char* p, const char* end)
    {
        if (equals_lower(keyword, "vertex"))
        {
            return vertex(p, end);
        }
        if (equals_lower(keyword, "facet"))
        {
            if (in_facet_)
            {
                return error("facet inside a facet (missing endfacet)");
            }
            in_facet_ = true;
            corners_.clear();
            return Status::success();
        }
        if (equals_lower(keyword, "endfacet"))
        {
            if (!in_facet_)
            {
                return error("endfacet without facet");
            }
            in_facet_ = false;
            if (corners_.size() < 3)
            {
                return error("facet with " + std::to_string(corners_.size()) +
                             " vertices (need at least 3)");
            }
            soup_.add_face(corners_);
            return Status::success();
        }
        if (equals_lower(keyword, "outer") || equals_lower(keyword, "endloop") ||
            equals_lower(keyword, "solid") || equals_lower(keyword, "endsolid"))
        {
            return Status::success();
        }
        if (has_binary_byte({keyword.data(), static_cast<std::size_t>(end - keyword.data())}))
        {
            return error("binary data in an ASCII STL file");
        }
        return error("unexpected " + quoted(keyword) + " (not an STL keyword)");
    }

    Status vertex(const char* p, const char* end)
    {
        if (!in_facet_)
        {
            return error("vertex outside a facet");
        }
        double xyz[3] = {0.0, 0.0, 0.0};
        for (double& value : xyz)
        {
            p = parse_double(p, end, value);
            if (p == nullptr)
            {
                return error("bad vertex coordinate");
            }
        }
        if (!all_finite(xyz[0], xyz[1], xyz[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                at_line(name_, lines_.line(), "vertex coordinate is NaN or infinite"));
        }
        if (soup_.points.size() >= kMaxSoupVertices)
        {
            return error("more vertices than 32-bit indices can address");
        }
        corners_.push_back(static_cast<std::uint32_t>(soup_.points.size()));
        soup_.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        return Status::success();
    }

    [[nodiscard]] Status error(const std::string& problem) const
    {
        return Status::error(Errc::parse_error, at_line(name_, lines_.line(), problem));
    }

    std::string_view name_;
    PolygonSoup& soup_;
    LineCursor lines_;
    bool in_facet_ = false;
    std::vector<std::uint32_t> corners_;
};

}  // namespace

Status parse_stl(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                 LoadReport& /*report*/)
{
    if (bytes.size() >= kHeaderSize)
    {
        const std::uint64_t declared = load_u32_le(bytes.data() + 80);
        if (kHeaderSize + kTriangleSize * declared == bytes.size())
        {
            return parse_binary(bytes, name, soup);
        }
    }
    const std::string_view text = bytes.substr(static_cast<std::size_t>(
        skip_blanks(bytes.data(), bytes.data() + bytes.size()) - bytes.data()));
    // ASCII files start with "solid" and are text; a binary file whose header starts with "solid"
    // but whose size is wrong is a truncated binary file, not bad ASCII.
    constexpr std::size_t kSniff = 4096;
    const bool ascii = text.size() >= 5 && equals_lower(text.substr(0, 5), "solid") &&
                       !has_binary_byte(bytes.substr(0, std::min(bytes.size(), kSniff)));
    if (ascii)
    {
        AsciiStlParser parser(bytes, name, soup);
        return parser.parse();
    }
    if (bytes.size() >= kHeaderSize)
    {
        const std::uint64_t declared = load_u32_le(bytes.data() + 80);
        return Status::error(
            Errc::parse_error,
            in_file(name, "binary STL declares " + std::to_string(declared) + " triangles (" +
                              std::to_string(kHeaderSize + kTriangleSize * declared) +
                              " bytes) but the file has " + std::to_string(bytes.size()) +
                              " bytes (truncated or not an STL file)"));
    }
    return Status::error(Errc::parse_error,
                         in_file(name, "not an STL file (no 'solid' and too short for binary)"));
}

}  // namespace citylod::detail
