// OFF reader (Geomview): "OFF", then "nv nf ne", nv vertex lines and nf face lines "n i1 .. in".
// '#' starts a comment anywhere. The variants with per-vertex normals, colours or texture
// coordinates (NOFF, COFF, STOFF, CNOFF ...) are read best effort: a vertex line's first three
// numbers are its position, anything after a face's indices (a colour) is ignored. 4OFF/nOFF
// (other dimensions) and binary OFF are refused.

#include <algorithm>
#include <string>
#include <vector>

#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

class OffParser
{
public:
    OffParser(std::string_view bytes, std::string_view name, PolygonSoup& soup)
        : bytes_(bytes), name_(name), soup_(soup), lines_(bytes)
    {
    }

    Status parse()
    {
        if (!next_line())
        {
            return Status::error(Errc::parse_error, in_file(name_, "no OFF header"));
        }
        Status status = header();
        if (!status)
        {
            return status;
        }
        soup_.points.reserve(std::min(vertex_count_, bytes_.size() / 6));
        for (std::size_t v = 0; v < vertex_count_; ++v)
        {
            if (!next_line())
            {
                return truncated("vertices", v, vertex_count_);
            }
            status = vertex();
            if (!status)
            {
                return status;
            }
        }
        const std::size_t bound = std::min(face_count_, bytes_.size() / 8);
        soup_.offsets.reserve(bound + 1);
        soup_.indices.reserve(3 * bound);
        for (std::size_t f = 0; f < face_count_; ++f)
        {
            if (!next_line())
            {
                return truncated("faces", f, face_count_);
            }
            status = face();
            if (!status)
            {
                return status;
            }
        }
        return Status::success();
    }

private:
    // Moves to the next line with content, the comment cut off; false at the end of the file.
    bool next_line()
    {
        const char* begin = nullptr;
        const char* end = nullptr;
        while (lines_.next(begin, end))
        {
            const char* hash = std::find(begin, end, '#');
            begin_ = skip_blanks(begin, hash);
            end_ = hash;
            if (begin_ != end_)
            {
                return true;
            }
        }
        return false;
    }

    Status header()
    {
        const char* keyword_end = skip_token(begin_, end_);
        const std::string_view keyword(begin_, static_cast<std::size_t>(keyword_end - begin_));
        if (keyword.ends_with("OFF"))
        {
            const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
            if (prefix.find_first_of("4n") != std::string_view::npos)
            {
                return error(std::string(keyword) + " (not 3D) is not supported");
            }
            if (prefix.find_first_not_of("STCN") != std::string_view::npos)
            {
                return error("unknown OFF variant " + quoted(keyword));
            }
            const char* rest = skip_blanks(keyword_end, end_);
            if (std::string_view(rest, static_cast<std::size_t>(end_ - rest)).starts_with("BINARY"))
            {
                return error("binary OFF is not supported");
            }
            // The counts may follow the keyword on the same line.
            begin_ = rest;
            if (begin_ == end_ && !next_line())
            {
                return error("the file ends before the vertex and face counts");
            }
        }
        else if (has_binary_byte({begin_, static_cast<std::size_t>(end_ - begin_)}))
        {
            return error("not an OFF file (binary data)");
        }
        else
        {
            return error("not an OFF file (expected 'OFF', found " + quoted(keyword) + ")");
        }
        long long counts[2] = {0, 0};
        const char* p = begin_;
        for (long long& count : counts)
        {
            p = parse_int(p, end_, count);
            if (p == nullptr || count < 0)
            {
                return error("expected '<vertex count> <face count> [<edge count>]'");
            }
        }
        if (static_cast<unsigned long long>(counts[0]) > kMaxSoupVertices)
        {
            return error("more vertices than 32-bit indices can address");
        }
        vertex_count_ = static_cast<std::size_t>(counts[0]);
        face_count_ = static_cast<std::size_t>(counts[1]);
        return Status::success();
    }

    Status vertex()
    {
        double xyz[3] = {0.0, 0.0, 0.0};
        const char* p = begin_;
        for (double& value : xyz)
        {
            const char* next = parse_double(p, end_, value);
            if (next == nullptr)
            {
                const char* token = skip_blanks(p, end_);
                return token == end_ ? error("vertex with fewer than 3 coordinates")
                                     : error("bad vertex coordinate " +
                                             quoted({token, static_cast<std::size_t>(
                                                                skip_token(token, end_) - token)}));
            }
            p = next;
        }
        if (!all_finite(xyz[0], xyz[1], xyz[2]))
        {
            return Status::error(
                Errc::invalid_geometry,
                at_line(name_, lines_.line(), "vertex coordinate is NaN or infinite"));
        }
        soup_.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        return Status::success();
    }

    Status face()
    {
        long long count = 0;
        const char* p = parse_int(begin_, end_, count);
        if (p == nullptr)
        {
            return error("bad face line (expected the corner count first)");
        }
        if (count < 3)
        {
            return error("face with " + std::to_string(count) + " vertices (need at least 3)");
        }
        corners_.clear();
        for (long long i = 0; i < count; ++i)
        {
            long long index = 0;
            const char* next = parse_int(p, end_, index);
            if (next == nullptr)
            {
                const char* token = skip_blanks(p, end_);
                return token == end_ ? error("face with fewer indices than its count " +
                                             std::to_string(count))
                                     : error("bad face index " +
                                             quoted({token, static_cast<std::size_t>(
                                                                skip_token(token, end_) - token)}));
            }
            if (index < 0 || static_cast<unsigned long long>(index) >= soup_.points.size())
            {
                return error("face index " + std::to_string(index) + " out of range (" +
                             std::to_string(soup_.points.size()) + " vertices)");
            }
            corners_.push_back(static_cast<std::uint32_t>(index));
            p = next;
        }
        soup_.add_face(corners_);
        return Status::success();
    }

    Status truncated(const char* what, std::size_t read, std::size_t declared) const
    {
        return Status::error(
            Errc::parse_error,
            at_line(name_, lines_.line(),
                    std::string("truncated: the file ends after ") + std::to_string(read) + " of " +
                        std::to_string(declared) + " " + what));
    }

    [[nodiscard]] Status error(const std::string& problem) const
    {
        return Status::error(Errc::parse_error, at_line(name_, lines_.line(), problem));
    }

    std::string_view bytes_;
    std::string_view name_;
    PolygonSoup& soup_;
    LineCursor lines_;
    const char* begin_ = nullptr;
    const char* end_ = nullptr;
    std::size_t vertex_count_ = 0;
    std::size_t face_count_ = 0;
    std::vector<std::uint32_t> corners_;
};

}  // namespace

Status parse_off(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                 LoadReport& /*report*/)
{
    OffParser parser(bytes, name, soup);
    return parser.parse();
}

}  // namespace citylod::detail
