#pragma once
// The PLY header: encoding, elements and their properties, as declared before end_header.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/status.h"

namespace citylod::detail
{

enum class PlyType
{
    int8,
    uint8,
    int16,
    uint16,
    int32,
    uint32,
    float32,
    float64,
};

[[nodiscard]] std::size_t ply_type_size(PlyType type);
[[nodiscard]] bool ply_type_is_integer(PlyType type);

enum class PlyEncoding
{
    ascii,
    binary_little_endian,
    binary_big_endian,
};

struct PlyProperty
{
    std::string name;
    PlyType type = PlyType::float32;  //!< the value type (of the items, for a list)
    bool is_list = false;
    PlyType count_type = PlyType::uint8;  //!< lists only
};

struct PlyElement
{
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;

    //! Size of one record when it has no list property, else 0.
    [[nodiscard]] std::size_t fixed_record_size() const;
    //! Smallest possible size of one binary record (lists counted as empty).
    [[nodiscard]] std::size_t min_record_size() const;
    //! Index of the named property, or -1.
    [[nodiscard]] int find(std::string_view property) const;
};

struct PlyHeader
{
    PlyEncoding encoding = PlyEncoding::ascii;
    std::vector<PlyElement> elements;
    std::size_t data_offset = 0;  //!< first byte after the end_header line
    std::size_t data_line = 0;    //!< line number of the first data line (ASCII)
};

//! Parses the header at the start of \p bytes; parse_error "<name>:<line>: ..." when malformed.
[[nodiscard]] Status parse_ply_header(std::string_view bytes, std::string_view name,
                                      PlyHeader& header);

}  // namespace citylod::detail
