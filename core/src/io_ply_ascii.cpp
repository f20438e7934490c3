// The ASCII PLY body: whitespace-separated tokens (records may span lines), with the line of each
// token kept for the messages.

#include <algorithm>
#include <array>

#include "detail/io_ply_body.h"
#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

class AsciiBodyParser : public PlySink
{
public:
    using PlySink::PlySink;

    Status parse(std::string_view data)
    {
        TokenCursor tokens(data, false);
        line_offset_ = header_.data_line - 1;
        for (std::size_t e = 0; e < header_.elements.size(); ++e)
        {
            const PlyElement& element = header_.elements[e];
            Status status = Status::success();
            if (static_cast<int>(e) == layout_.vertex_element)
            {
                status = ascii_vertices(element, tokens, data.size());
            }
            else if (static_cast<int>(e) == layout_.face_element)
            {
                status = ascii_faces(element, tokens, data.size());
            }
            else
            {
                status = ascii_skip(element, tokens);
            }
            if (!status)
            {
                return status;
            }
        }
        return check_late_indices();
    }

private:
    Status ascii_vertices(const PlyElement& element, TokenCursor& tokens, std::size_t data_size)
    {
        // Each value takes at least two bytes ("0 "), which bounds what a lying count can reserve.
        soup_.points.reserve(std::min(
            element.count, data_size / (2 * std::max<std::size_t>(element.properties.size(), 1))));
        for (std::size_t v = 0; v < element.count; ++v)
        {
            std::array<double, 3> xyz = {0.0, 0.0, 0.0};
            for (std::size_t k = 0; k < element.properties.size(); ++k)
            {
                const PlyProperty& property = element.properties[k];
                if (property.is_list)
                {
                    Status status = ascii_skip_list(element, v, tokens);
                    if (!status)
                    {
                        return status;
                    }
                    continue;
                }
                const std::string_view token = tokens.next();
                if (token.empty())
                {
                    return ascii_truncated(element, v, tokens);
                }
                for (std::size_t a = 0; a < 3; ++a)
                {
                    if (static_cast<int>(k) == layout_.xyz[a] && !token_to_number(token, xyz[a]))
                    {
                        return Status::error(
                            Errc::parse_error,
                            at_line(name_, line(tokens),
                                    "bad value " + quoted(token) + " for property " +
                                        property.name + " of " + ordinal_of(element, v)));
                    }
                }
            }
            if (!all_finite(xyz[0], xyz[1], xyz[2]))
            {
                return Status::error(
                    Errc::invalid_geometry,
                    at_line(name_, line(tokens), "vertex coordinate is NaN or infinite"));
            }
            soup_.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        return Status::success();
    }

    Status ascii_faces(const PlyElement& element, TokenCursor& tokens, std::size_t data_size)
    {
        const std::size_t bound = std::min(element.count, data_size / 8);
        soup_.offsets.reserve(bound + 1);
        soup_.indices.reserve(bound * 3);
        for (std::size_t f = 0; f < element.count; ++f)
        {
            for (std::size_t k = 0; k < element.properties.size(); ++k)
            {
                const PlyProperty& property = element.properties[k];
                if (static_cast<int>(k) != layout_.indices)
                {
                    Status status = property.is_list ? ascii_skip_list(element, f, tokens)
                                                     : ascii_skip_value(element, f, tokens);
                    if (!status)
                    {
                        return status;
                    }
                    continue;
                }
                long long count = 0;
                Status status = ascii_integer(element, f, tokens, count);
                if (!status)
                {
                    return status;
                }
                if (count < 3)
                {
                    return face_error(
                        element, f, line(tokens),
                        "face with " + std::to_string(count) + " vertices (need at least 3)");
                }
                corners_.clear();
                for (long long i = 0; i < count; ++i)
                {
                    long long index = 0;
                    status = ascii_integer(element, f, tokens, index);
                    if (!status)
                    {
                        return status;
                    }
                    status = check_index(index, element, f, line(tokens));
                    if (!status)
                    {
                        return status;
                    }
                    corners_.push_back(static_cast<std::uint32_t>(index));
                }
                soup_.add_face(corners_);
            }
        }
        return Status::success();
    }

    Status ascii_skip(const PlyElement& element, TokenCursor& tokens)
    {
        report_.ignored_elements += element.count;
        if (element.properties.empty())
        {
            return Status::success();
        }
        for (std::size_t r = 0; r < element.count; ++r)
        {
            for (const PlyProperty& property : element.properties)
            {
                Status status = property.is_list ? ascii_skip_list(element, r, tokens)
                                                 : ascii_skip_value(element, r, tokens);
                if (!status)
                {
                    return status;
                }
            }
        }
        return Status::success();
    }

    Status ascii_skip_value(const PlyElement& element, std::size_t record, TokenCursor& tokens)
    {
        return tokens.next().empty() ? ascii_truncated(element, record, tokens) : Status::success();
    }

    Status ascii_skip_list(const PlyElement& element, std::size_t record, TokenCursor& tokens)
    {
        long long count = 0;
        Status status = ascii_integer(element, record, tokens, count);
        for (long long i = 0; status.ok() && i < count; ++i)
        {
            status = ascii_skip_value(element, record, tokens);
        }
        return status;
    }

    Status ascii_integer(const PlyElement& element, std::size_t record, TokenCursor& tokens,
                         long long& value)
    {
        const std::string_view token = tokens.next();
        if (token.empty())
        {
            return ascii_truncated(element, record, tokens);
        }
        if (!token_to_number(token, value))
        {
            return Status::error(
                Errc::parse_error,
                at_line(name_, line(tokens),
                        "bad integer " + quoted(token) + " in " + ordinal_of(element, record)));
        }
        return Status::success();
    }

    [[nodiscard]] std::size_t line(const TokenCursor& tokens) const
    {
        return line_offset_ + tokens.line();
    }

    Status ascii_truncated(const PlyElement& element, std::size_t record,
                           const TokenCursor& tokens) const
    {
        return Status::error(Errc::parse_error,
                             at_line(name_, line(tokens),
                                     "truncated: the data ends in " + ordinal_of(element, record)));
    }

    std::size_t line_offset_ = 0;
};

}  // namespace

Status parse_ply_ascii(const PlyHeader& header, const PlyLayout& layout, std::string_view name,
                       std::string_view data, PolygonSoup& soup, LoadReport& report)
{
    AsciiBodyParser parser(header, layout, name, soup, report);
    return parser.parse(data);
}

}  // namespace citylod::detail
