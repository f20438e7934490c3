// PLY header parsing (Turk's format as written by Stanford tools, CGAL, MeshLab, ContextCapture).

#include "detail/io_ply_header.h"

#include <array>
#include <utility>

#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

struct TypeName
{
    std::string_view name;
    PlyType type;
};

constexpr std::array<TypeName, 16> kTypeNames = {{
    {"char", PlyType::int8},
    {"int8", PlyType::int8},
    {"uchar", PlyType::uint8},
    {"uint8", PlyType::uint8},
    {"short", PlyType::int16},
    {"int16", PlyType::int16},
    {"ushort", PlyType::uint16},
    {"uint16", PlyType::uint16},
    {"int", PlyType::int32},
    {"int32", PlyType::int32},
    {"uint", PlyType::uint32},
    {"uint32", PlyType::uint32},
    {"float", PlyType::float32},
    {"float32", PlyType::float32},
    {"double", PlyType::float64},
    {"float64", PlyType::float64},
}};

bool type_from_name(std::string_view name, PlyType& type)
{
    for (const TypeName& entry : kTypeNames)
    {
        if (entry.name == name)
        {
            type = entry.type;
            return true;
        }
    }
    return false;
}

// Splits a header line into whitespace-separated words.
std::vector<std::string_view> words(const char* begin, const char* end)
{
    std::vector<std::string_view> out;
    const char* p = skip_blanks(begin, end);
    while (p != end)
    {
        const char* q = skip_token(p, end);
        out.emplace_back(p, static_cast<std::size_t>(q - p));
        p = skip_blanks(q, end);
    }
    return out;
}

class HeaderParser
{
public:
    HeaderParser(std::string_view bytes, std::string_view name, PlyHeader& header)
        : bytes_(bytes), name_(name), header_(header), lines_(bytes)
    {
    }

    Status parse()
    {
        const char* begin = nullptr;
        const char* end = nullptr;
        if (!lines_.next(begin, end) || words(begin, end) != std::vector<std::string_view>{"ply"})
        {
            return error(1, "not a PLY file (the first line is not 'ply')");
        }
        bool have_format = false;
        while (lines_.next(begin, end))
        {
            const std::size_t line = lines_.line();
            const std::vector<std::string_view> w = words(begin, end);
            if (w.empty())
            {
                continue;
            }
            if (w[0] == "comment" || w[0] == "obj_info")
            {
                continue;
            }
            if (w[0] == "end_header")
            {
                if (!have_format)
                {
                    return error(line, "header has no format line");
                }
                header_.data_offset = static_cast<std::size_t>(lines_.position() - bytes_.data());
                header_.data_line = line + 1;
                return Status::success();
            }
            Status status = Status::success();
            if (w[0] == "format")
            {
                status = format(w, line);
                have_format = status.ok();
            }
            else if (w[0] == "element")
            {
                status = element(w, line);
            }
            else if (w[0] == "property")
            {
                status = property(w, line);
            }
            else if (has_binary_byte({begin, static_cast<std::size_t>(end - begin)}))
            {
                status = error(line, "binary data inside the PLY header");
            }
            else
            {
                status = error(line, "unknown header line " + quoted(w[0]));
            }
            if (!status)
            {
                return status;
            }
        }
        return error(lines_.line(), "the header has no end_header line");
    }

private:
    Status format(const std::vector<std::string_view>& w, std::size_t line)
    {
        if (w.size() < 2)
        {
            return error(line, "format line without an encoding");
        }
        if (w[1] == "ascii")
        {
            header_.encoding = PlyEncoding::ascii;
        }
        else if (w[1] == "binary_little_endian")
        {
            header_.encoding = PlyEncoding::binary_little_endian;
        }
        else if (w[1] == "binary_big_endian")
        {
            header_.encoding = PlyEncoding::binary_big_endian;
        }
        else
        {
            return error(line, "unknown PLY encoding " + quoted(w[1]));
        }
        return Status::success();
    }

    Status element(const std::vector<std::string_view>& w, std::size_t line)
    {
        std::size_t count = 0;
        if (w.size() != 3 || !token_to_number(w[2], count))
        {
            return error(line, "expected 'element <name> <count>'");
        }
        for (const PlyElement& existing : header_.elements)
        {
            if (existing.name == w[1])
            {
                return error(line, "element " + quoted(w[1]) + " declared twice");
            }
        }
        header_.elements.push_back(PlyElement{std::string(w[1]), count, {}});
        return Status::success();
    }

    Status property(const std::vector<std::string_view>& w, std::size_t line)
    {
        if (header_.elements.empty())
        {
            return error(line, "property before any element");
        }
        PlyProperty property;
        if (w.size() == 5 && w[1] == "list")
        {
            property.is_list = true;
            if (!type_from_name(w[2], property.count_type) || !type_from_name(w[3], property.type))
            {
                return error(line, "unknown type in list property " + quoted(w[4]));
            }
            if (!ply_type_is_integer(property.count_type))
            {
                return error(line,
                             "list property " + quoted(w[4]) + " has a non-integer count type");
            }
            property.name = std::string(w[4]);
        }
        else if (w.size() == 3 && w[1] != "list")
        {
            if (!type_from_name(w[1], property.type))
            {
                return error(line, "unknown type " + quoted(w[1]) + " of property " + quoted(w[2]));
            }
            property.name = std::string(w[2]);
        }
        else
        {
            return error(
                line, "expected 'property <type> <name>' or 'property list <type> <type> <name>'");
        }
        header_.elements.back().properties.push_back(std::move(property));
        return Status::success();
    }

    [[nodiscard]] Status error(std::size_t line, const std::string& problem) const
    {
        return Status::error(Errc::parse_error, at_line(name_, line, problem));
    }

    std::string_view bytes_;
    std::string_view name_;
    PlyHeader& header_;
    LineCursor lines_;
};

}  // namespace

std::size_t ply_type_size(PlyType type)
{
    switch (type)
    {
        case PlyType::int8:
        case PlyType::uint8:
            return 1;
        case PlyType::int16:
        case PlyType::uint16:
            return 2;
        case PlyType::int32:
        case PlyType::uint32:
        case PlyType::float32:
            return 4;
        case PlyType::float64:
            return 8;
    }
    return 0;
}

bool ply_type_is_integer(PlyType type)
{
    return type != PlyType::float32 && type != PlyType::float64;
}

std::size_t PlyElement::fixed_record_size() const
{
    std::size_t size = 0;
    for (const PlyProperty& property : properties)
    {
        if (property.is_list)
        {
            return 0;
        }
        size += ply_type_size(property.type);
    }
    return size;
}

std::size_t PlyElement::min_record_size() const
{
    std::size_t size = 0;
    for (const PlyProperty& property : properties)
    {
        size += ply_type_size(property.is_list ? property.count_type : property.type);
    }
    return size;
}

int PlyElement::find(std::string_view property) const
{
    for (std::size_t i = 0; i < properties.size(); ++i)
    {
        if (properties[i].name == property)
        {
            return static_cast<int>(i);
        }
    }
    return -1;
}

Status parse_ply_header(std::string_view bytes, std::string_view name, PlyHeader& header)
{
    HeaderParser parser(bytes, name, header);
    return parser.parse();
}

}  // namespace citylod::detail
