#pragma once
// Scanning helpers shared by the text readers (OBJ, ASCII PLY, OFF, ASCII STL). They work on raw
// pointers into the whole file held in memory: no iostreams, no per-token allocation.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

namespace citylod::detail
{

inline bool is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

inline const char* skip_blanks(const char* p, const char* end)
{
    while (p != end && is_blank(*p))
    {
        ++p;
    }
    return p;
}

inline const char* skip_token(const char* p, const char* end)
{
    while (p != end && !is_blank(*p) && *p != '\n')
    {
        ++p;
    }
    return p;
}

//! Parses a double at \p p (after blanks); nullptr when there is none. Accepts a leading '+', which
//! std::from_chars does not, and nan/inf (rejected later with a clearer message than "bad number").
inline const char* parse_double(const char* p, const char* end, double& value)
{
    p = skip_blanks(p, end);
    if (p != end && *p == '+')
    {
        ++p;
    }
    const auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || (next != end && !is_blank(*next) && *next != '\n'))
    {
        // Out-of-range values (1e400) are as unusable as garbage: report them as bad numbers.
        return nullptr;
    }
    return next;
}

//! Parses a decimal integer at \p p (after blanks); nullptr when there is none. The token may go on
//! with '/' (OBJ v/vt/vn) but not with other characters.
inline const char* parse_int(const char* p, const char* end, long long& value)
{
    p = skip_blanks(p, end);
    if (p != end && *p == '+')
    {
        ++p;
    }
    const auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || (next != end && !is_blank(*next) && *next != '\n' && *next != '/'))
    {
        return nullptr;
    }
    return next;
}

inline bool all_finite(double x, double y, double z)
{
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

//! A byte that no text mesh format contains: control characters other than whitespace. Used to
//! report binary garbage as such instead of as an odd statement.
inline bool is_binary_byte(char c)
{
    const auto u = static_cast<unsigned char>(c);
    return (u < 0x20 && c != '\t' && c != '\r' && c != '\n' && c != '\v' && c != '\f') || u == 0x7F;
}

inline bool has_binary_byte(std::string_view text)
{
    for (char c : text)
    {
        if (is_binary_byte(c))
        {
            return true;
        }
    }
    return false;
}

//! "<name>:<line>: <problem>", the one-line error format of the readers.
inline std::string at_line(std::string_view name, std::size_t line, std::string_view problem)
{
    std::string out(name);
    out += ':';
    out += std::to_string(line);
    out += ": ";
    out += problem;
    return out;
}

//! "<name>: <problem>", for problems without a line (binary files, whole-file checks).
inline std::string in_file(std::string_view name, std::string_view problem)
{
    std::string out(name);
    out += ": ";
    out += problem;
    return out;
}

//! Shows a token in a message, shortened and with non-printable bytes escaped.
inline std::string quoted(std::string_view token)
{
    constexpr std::size_t kMaxShown = 24;
    std::string out = "'";
    for (std::size_t i = 0; i < token.size() && i < kMaxShown; ++i)
    {
        const auto u = static_cast<unsigned char>(token[i]);
        if (u < 0x20 || u >= 0x7F)
        {
            constexpr const char* kHex = "0123456789abcdef";
            out += "\\x";
            out += kHex[u >> 4U];
            out += kHex[u & 0xFU];
        }
        else
        {
            out += token[i];
        }
    }
    if (token.size() > kMaxShown)
    {
        out += "...";
    }
    out += "'";
    return out;
}

//! Walks a text buffer line by line, counting lines from 1 for the messages.
class LineCursor
{
public:
    explicit LineCursor(std::string_view text) : pos_(text.data()), end_(text.data() + text.size())
    {
    }

    //! The next line without its terminator; false at the end of the text.
    bool next(const char*& begin, const char*& end)
    {
        if (pos_ == end_)
        {
            return false;
        }
        begin = pos_;
        while (pos_ != end_ && *pos_ != '\n')
        {
            ++pos_;
        }
        end = pos_;
        if (pos_ != end_)
        {
            ++pos_;
        }
        ++line_;
        return true;
    }

    [[nodiscard]] std::size_t line() const { return line_; }
    [[nodiscard]] const char* position() const { return pos_; }

private:
    const char* pos_;
    const char* end_;
    std::size_t line_ = 0;
};

//! Walks a text buffer token by token (whitespace separated, '#' comments optional), keeping the
//! line number of the last token for the messages. For formats whose records may span lines.
class TokenCursor
{
public:
    TokenCursor(std::string_view text, bool hash_comments)
        : pos_(text.data()), end_(text.data() + text.size()), hash_comments_(hash_comments)
    {
    }

    //! The next token; empty at the end of the text.
    std::string_view next()
    {
        skip_space_and_comments();
        const char* begin = pos_;
        while (pos_ != end_ && !is_blank(*pos_) && *pos_ != '\n')
        {
            ++pos_;
        }
        if (pos_ != begin)
        {
            token_line_ = line_;
        }
        return {begin, static_cast<std::size_t>(pos_ - begin)};
    }

    //! Line of the last token returned: at the end of the text, the last line with a token.
    [[nodiscard]] std::size_t line() const { return token_line_; }

private:
    void skip_space_and_comments()
    {
        while (pos_ != end_)
        {
            if (*pos_ == '\n')
            {
                ++line_;
                ++pos_;
            }
            else if (is_blank(*pos_))
            {
                ++pos_;
            }
            else if (hash_comments_ && *pos_ == '#')
            {
                while (pos_ != end_ && *pos_ != '\n')
                {
                    ++pos_;
                }
            }
            else
            {
                break;
            }
        }
    }

    const char* pos_;
    const char* end_;
    bool hash_comments_;
    std::size_t line_ = 1;
    std::size_t token_line_ = 1;
};

//! Parses a whole token as a number; false when the token is not one.
template <class T>
bool token_to_number(std::string_view token, T& value)
{
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (begin != end && *begin == '+')
    {
        ++begin;
    }
    const auto [next, ec] = std::from_chars(begin, end, value);
    return ec == std::errc() && next == end && begin != end;
}

}  // namespace citylod::detail
