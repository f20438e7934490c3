#pragma once
// The format parsers: bytes in, polygon soup out (world coordinates, indices checked against the
// vertex count), plus what they saw in the report. build_mesh does the rest.

#include <string_view>

#include "citylod/core/io.h"
#include "citylod/core/status.h"

namespace citylod::detail
{

[[nodiscard]] Status parse_obj(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                               LoadReport& report);
[[nodiscard]] Status parse_ply(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                               LoadReport& report);
[[nodiscard]] Status parse_off(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                               LoadReport& report);
[[nodiscard]] Status parse_stl(std::string_view bytes, std::string_view name, PolygonSoup& soup,
                               LoadReport& report);

//! Largest vertex count a soup can index (indices are 32-bit).
inline constexpr std::size_t kMaxSoupVertices = 0xFFFFFFFEU;

}  // namespace citylod::detail
