// Wavefront OBJ reader: v and f (polygons, v/vt/vn corner forms, negative relative indices); vt and
// vn are noted but not kept (outputs carry no texture, normals are recomputed); usemtl, o and g are
// counted, other statements ignored and counted. One pass over the bytes in memory, numbers through
// std::from_chars, so a 1.5M-triangle file reads in a fraction of a second.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

bool is_keyword_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool is_keyword(std::string_view token)
{
    for (char c : token)
    {
        if (!is_keyword_char(c))
        {
            return false;
        }
    }
    return !token.empty();
}

struct ForwardReference
{
    std::size_t line = 0;
    long long index = 0;
};

class ObjParser
{
public:
    ObjParser(std::string_view name, PolygonSoup& soup, LoadReport& report)
        : name_(name), soup_(soup), report_(report)
    {
    }

    Status parse(std::string_view bytes)
    {
        constexpr std::string_view kBom = "\xEF\xBB\xBF";
        if (bytes.starts_with(kBom))
        {
            bytes.remove_prefix(kBom.size());
        }
        reserve(bytes);
        LineCursor lines(bytes);
        const char* begin = nullptr;
        const char* end = nullptr;
        while (lines.next(begin, end))
        {
            line_ = lines.line();
            const char* p = skip_blanks(begin, end);
            if (p == end || *p == '#')
            {
                continue;
            }
            const char* keyword_end = skip_token(p, end);
            const std::string_view keyword(p, static_cast<std::size_t>(keyword_end - p));
            Status status = statement(keyword, keyword_end, end);
            if (!status)
            {
                return status;
            }
        }
        return check_forward_references();
    }

private:
    // Counts the "v " and "f " lines, so that the soup is allocated once instead of grown (which
    // copies it and touches twice the memory).
    void reserve(std::string_view bytes)
    {
        std::size_t vertices = 0;
        std::size_t faces = 0;
        // A plain loop: per-line memchr calls cost more than this on short lines.
        char previous = '\n';
        for (std::size_t i = 0; i + 1 < bytes.size(); ++i)
        {
            if (previous == '\n' && is_blank(bytes[i + 1]))
            {
                vertices += bytes[i] == 'v' ? 1U : 0U;
                faces += bytes[i] == 'f' ? 1U : 0U;
            }
            previous = bytes[i];
        }
        soup_.points.reserve(vertices);
        soup_.offsets.reserve(faces + 1);
        soup_.indices.reserve(3 * faces);
    }

    Status statement(std::string_view keyword, const char* p, const char* end)
    {
        if (keyword == "v")
        {
            return vertex(p, end);
        }
        if (keyword == "f")
        {
            return face(p, end);
        }
        if (keyword == "vt")
        {
            report_.had_texcoords = true;
        }
        else if (keyword == "vn")
        {
            report_.had_normals = true;
        }
        else if (keyword == "usemtl")
        {
            const char* name_begin = skip_blanks(p, end);
            const char* name_end = end;
            while (name_end != name_begin && is_blank(*(name_end - 1)))
            {
                --name_end;
            }
            materials_.emplace(name_begin, name_end);
            report_.materials = materials_.size();
        }
        else if (keyword == "o" || keyword == "g")
        {
            ++report_.groups;
        }
        else if (is_keyword(keyword))
        {
            // mtllib, s, l, p, vp, curves and surfaces: nothing citylod can use.
            ++report_.ignored_statements;
        }
        else if (has_binary_byte(std::string_view(keyword.data(),
                                                  static_cast<std::size_t>(end - keyword.data()))))
        {
            return error("binary data in a text OBJ file");
        }
        else
        {
            return error("unexpected " + quoted(keyword) + " (not an OBJ statement)");
        }
        return Status::success();
    }

    Status vertex(const char* p, const char* end)
    {
        double xyz[3] = {0.0, 0.0, 0.0};
        for (double& value : xyz)
        {
            const char* next = parse_double(p, end, value);
            if (next == nullptr)
            {
                const char* token = skip_blanks(p, end);
                return token == end ? error("vertex with fewer than 3 coordinates")
                                    : error("bad vertex coordinate " +
                                            quoted({token, static_cast<std::size_t>(
                                                               skip_token(token, end) - token)}));
            }
            p = next;
        }
        if (!all_finite(xyz[0], xyz[1], xyz[2]))
        {
            return Status::error(Errc::invalid_geometry,
                                 at_line(name_, line_, "vertex coordinate is NaN or infinite"));
        }
        if (soup_.points.size() >= kMaxSoupVertices)
        {
            return error("more vertices than 32-bit indices can address");
        }
        // Extra values (w, or r g b of the vertex-colour extension) are ignored.
        soup_.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        return Status::success();
    }

    Status face(const char* p, const char* end)
    {
        corners_.clear();
        while (true)
        {
            p = skip_blanks(p, end);
            if (p == end || *p == '#')
            {
                break;
            }
            long long index = 0;
            const char* next = parse_int(p, end, index);
            if (next == nullptr)
            {
                return error("bad face index " +
                             quoted({p, static_cast<std::size_t>(skip_token(p, end) - p)}));
            }
            std::uint32_t resolved = 0;
            Status status = resolve(index, resolved);
            if (!status)
            {
                return status;
            }
            corners_.push_back(resolved);
            // The texture and normal indices of v/vt/vn, v//vn and v/vt are not used.
            p = skip_token(next, end);
        }
        if (corners_.size() < 3)
        {
            return error("face with " + std::to_string(corners_.size()) +
                         " vertices (need at least 3)");
        }
        soup_.add_face(corners_);
        return Status::success();
    }

    Status resolve(long long index, std::uint32_t& resolved)
    {
        const auto count = static_cast<long long>(soup_.points.size());
        if (index == 0)
        {
            return error("face index 0 (OBJ indices start at 1)");
        }
        if (index < 0)
        {
            if (count + index < 0)
            {
                return error("face index " + std::to_string(index) +
                             " reaches before the first vertex (" + std::to_string(count) +
                             " vertices so far)");
            }
            resolved = static_cast<std::uint32_t>(count + index);
            return Status::success();
        }
        if (index > static_cast<long long>(kMaxSoupVertices))
        {
            return error("face index " + std::to_string(index) + " out of range");
        }
        if (index > count)
        {
            // Valid only if the vertex comes later in the file; checked at the end.
            forward_.push_back({line_, index});
        }
        resolved = static_cast<std::uint32_t>(index - 1);
        return Status::success();
    }

    Status check_forward_references() const
    {
        const auto count = static_cast<long long>(soup_.points.size());
        for (const ForwardReference& ref : forward_)
        {
            if (ref.index > count)
            {
                return Status::error(
                    Errc::parse_error,
                    at_line(name_, ref.line,
                            "face index " + std::to_string(ref.index) + " out of range (" +
                                std::to_string(count) + " vertices)"));
            }
        }
        return Status::success();
    }

    [[nodiscard]] Status error(const std::string& problem) const
    {
        return Status::error(Errc::parse_error, at_line(name_, line_, problem));
    }

    std::string_view name_;
    PolygonSoup& soup_;
    LoadReport& report_;
    std::size_t line_ = 0;
    std::vector<std::uint32_t> corners_;
    std::vector<ForwardReference> forward_;
    std::set<std::string, std::less<>> materials_;
};

}  // namespace

Status parse_obj(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                 LoadReport& report)
{
    ObjParser parser(name, soup, report);
    return parser.parse(bytes);
}

}  // namespace citylod::detail
