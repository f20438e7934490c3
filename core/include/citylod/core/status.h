#pragma once
//! \file status.h
//! Errors of the core: data-dependent problems are returned, never thrown through the API.

#include <optional>
#include <string>
#include <utility>

namespace citylod
{

enum class Errc
{
    ok,
    io_error,           //!< a file cannot be opened, read or written
    unknown_format,     //!< the file extension or content names no supported format
    parse_error,        //!< the file is malformed (truncated, garbage, bad numbers or indices)
    empty_mesh,         //!< no usable vertex or face
    invalid_geometry,   //!< NaN/Inf coordinates or similar
    not_triangle_mesh,  //!< a stage that needs triangles got polygons
    non_manifold,       //!< topology a stage cannot work with
    bad_params,         //!< a parameter struct failed validation
    cancelled,          //!< the progress callback asked to stop
};

[[nodiscard]] const char* to_string(Errc code);

//! \p text with line breaks and other control characters written as escapes (\\n, \\xNN), so
//! that a message quoting user data (a JSON key, a CRS string) stays one line in a log.
[[nodiscard]] std::string one_line(std::string text);

struct Status
{
    Errc code = Errc::ok;
    std::string
        detail;  //!< one human-readable line, e.g. "mesh.obj:12: face index 40 out of range"

    [[nodiscard]] bool ok() const { return code == Errc::ok; }
    explicit operator bool() const { return ok(); }

    [[nodiscard]] static Status success() { return {}; }
    [[nodiscard]] static Status error(Errc code, std::string detail)
    {
        return Status{code, one_line(std::move(detail))};
    }
};

//! A value or the reason there is none (a small stand-in for std::expected, which GCC 12 lacks).
template <class T>
struct Result
{
    Status status;
    std::optional<T> value;

    Result(T v)
        : value(std::move(v))
    {}  // NOLINT(google-explicit-constructor): lets functions return values
    Result(Status s) : status(std::move(s)) {}  // NOLINT(google-explicit-constructor)

    [[nodiscard]] bool ok() const { return status.ok() && value.has_value(); }
    explicit operator bool() const { return ok(); }
    T& operator*() { return *value; }
    const T& operator*() const { return *value; }
    T* operator->() { return &*value; }
    const T* operator->() const { return &*value; }
};

}  // namespace citylod
