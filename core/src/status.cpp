#include "citylod/core/status.h"

#include <algorithm>

namespace citylod
{

const char* to_string(Errc code)
{
    switch (code)
    {
        case Errc::ok:
            return "ok";
        case Errc::io_error:
            return "io_error";
        case Errc::unknown_format:
            return "unknown_format";
        case Errc::parse_error:
            return "parse_error";
        case Errc::empty_mesh:
            return "empty_mesh";
        case Errc::invalid_geometry:
            return "invalid_geometry";
        case Errc::not_triangle_mesh:
            return "not_triangle_mesh";
        case Errc::non_manifold:
            return "non_manifold";
        case Errc::bad_params:
            return "bad_params";
        case Errc::cancelled:
            return "cancelled";
    }
    return "unknown";
}

}  // namespace citylod

namespace citylod
{

std::string one_line(std::string text)
{
    const auto is_control = [](char c)
    { return static_cast<unsigned char>(c) < 0x20 || c == '\x7f'; };
    if (std::none_of(text.begin(), text.end(), is_control))
    {
        return text;
    }
    std::string out;
    out.reserve(text.size() + 8);
    for (char c : text)
    {
        if (!is_control(c))
        {
            out += c;
        }
        else if (c == '\n')
        {
            out += "\\n";
        }
        else if (c == '\r')
        {
            out += "\\r";
        }
        else if (c == '\t')
        {
            out += "\\t";
        }
        else
        {
            constexpr const char* kHex = "0123456789abcdef";
            const auto u = static_cast<unsigned char>(c);
            out += "\\x";
            out += kHex[u >> 4U];
            out += kHex[u & 0xFU];
        }
    }
    return out;
}

}  // namespace citylod
