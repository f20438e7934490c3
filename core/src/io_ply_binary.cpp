// The binary PLY body, little or big endian: record by record, every read bounds-checked, so a
// truncated file ends with the element and record where the data runs out.

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "detail/io_ply_body.h"
#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod::detail
{
namespace
{

template <class T>
T load(const unsigned char* p, bool swap)
{
    std::array<unsigned char, sizeof(T)> bytes;
    std::memcpy(bytes.data(), p, sizeof(T));
    if (swap)
    {
        std::reverse(bytes.begin(), bytes.end());
    }
    return std::bit_cast<T>(bytes);
}

// Binary records, with the byte order of the file.
class BinaryCursor
{
public:
    BinaryCursor(std::string_view data, bool swap)
        : p_(reinterpret_cast<const unsigned char*>(data.data())),
          end_(p_ + data.size()),
          swap_(swap)
    {
    }

    [[nodiscard]] bool has(std::size_t n) const { return static_cast<std::size_t>(end_ - p_) >= n; }
    [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
    void skip(std::size_t n) { p_ += n; }

    double read_double(PlyType type)
    {
        const unsigned char* p = p_;
        p_ += ply_type_size(type);
        switch (type)
        {
            case PlyType::int8:
                return static_cast<double>(load<std::int8_t>(p, false));
            case PlyType::uint8:
                return static_cast<double>(load<std::uint8_t>(p, false));
            case PlyType::int16:
                return static_cast<double>(load<std::int16_t>(p, swap_));
            case PlyType::uint16:
                return static_cast<double>(load<std::uint16_t>(p, swap_));
            case PlyType::int32:
                return static_cast<double>(load<std::int32_t>(p, swap_));
            case PlyType::uint32:
                return static_cast<double>(load<std::uint32_t>(p, swap_));
            case PlyType::float32:
                return static_cast<double>(load<float>(p, swap_));
            case PlyType::float64:
                return load<double>(p, swap_);
        }
        return 0.0;
    }

    //! \pre ply_type_is_integer(type)
    long long read_integer(PlyType type)
    {
        const unsigned char* p = p_;
        p_ += ply_type_size(type);
        switch (type)
        {
            case PlyType::int8:
                return load<std::int8_t>(p, false);
            case PlyType::uint8:
                return load<std::uint8_t>(p, false);
            case PlyType::int16:
                return load<std::int16_t>(p, swap_);
            case PlyType::uint16:
                return load<std::uint16_t>(p, swap_);
            case PlyType::int32:
                return load<std::int32_t>(p, swap_);
            case PlyType::uint32:
                return load<std::uint32_t>(p, swap_);
            case PlyType::float32:
            case PlyType::float64:
                break;
        }
        return 0;
    }

private:
    const unsigned char* p_;
    const unsigned char* end_;
    bool swap_;
};

class BinaryBodyParser : public PlySink
{
public:
    using PlySink::PlySink;

    Status parse(std::string_view data)
    {
        const bool file_big_endian = header_.encoding == PlyEncoding::binary_big_endian;
        BinaryCursor cursor(data, file_big_endian != (std::endian::native == std::endian::big));
        for (std::size_t e = 0; e < header_.elements.size(); ++e)
        {
            const PlyElement& element = header_.elements[e];
            // Records of a fixed size tell at once where a truncated file ends; records with lists
            // are checked as they are read.
            const std::size_t fixed = element.fixed_record_size();
            if (fixed > 0 && element.count > cursor.remaining() / fixed)
            {
                return truncated(element, cursor.remaining() / fixed);
            }
            Status status = Status::success();
            if (static_cast<int>(e) == layout_.vertex_element)
            {
                status = binary_vertices(element, cursor);
            }
            else if (static_cast<int>(e) == layout_.face_element)
            {
                status = binary_faces(element, cursor);
            }
            else
            {
                status = binary_skip(element, cursor);
            }
            if (!status)
            {
                return status;
            }
        }
        return check_late_indices();
    }

private:
    // A garbage count must not reserve gigabytes: every record takes at least min_record_size
    // bytes.
    static std::size_t reserve_bound(const PlyElement& element, const BinaryCursor& cursor)
    {
        const std::size_t min_size = std::max<std::size_t>(element.min_record_size(), 1);
        return std::min(element.count, cursor.remaining() / min_size);
    }

    Status binary_vertices(const PlyElement& element, BinaryCursor& cursor)
    {
        soup_.points.reserve(reserve_bound(element, cursor));
        for (std::size_t v = 0; v < element.count; ++v)
        {
            std::array<double, 3> xyz = {0.0, 0.0, 0.0};
            for (std::size_t k = 0; k < element.properties.size(); ++k)
            {
                const PlyProperty& property = element.properties[k];
                if (!skip_or_read(property, cursor, static_cast<int>(k), xyz))
                {
                    return truncated(element, v);
                }
            }
            if (!all_finite(xyz[0], xyz[1], xyz[2]))
            {
                return Status::error(
                    Errc::invalid_geometry,
                    in_file(name_, ordinal_of(element, v) + ": coordinate is NaN or infinite"));
            }
            soup_.points.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        return Status::success();
    }

    bool skip_or_read(const PlyProperty& property, BinaryCursor& cursor, int k,
                      std::array<double, 3>& xyz)
    {
        if (property.is_list)
        {
            if (!cursor.has(ply_type_size(property.count_type)))
            {
                return false;
            }
            const long long count = cursor.read_integer(property.count_type);
            const std::size_t bytes =
                static_cast<std::size_t>(std::max(count, 0LL)) * ply_type_size(property.type);
            if (!cursor.has(bytes))
            {
                return false;
            }
            cursor.skip(bytes);
            return true;
        }
        if (!cursor.has(ply_type_size(property.type)))
        {
            return false;
        }
        for (std::size_t a = 0; a < 3; ++a)
        {
            if (k == layout_.xyz[a])
            {
                xyz[a] = cursor.read_double(property.type);
                return true;
            }
        }
        cursor.skip(ply_type_size(property.type));
        return true;
    }

    Status binary_faces(const PlyElement& element, BinaryCursor& cursor)
    {
        const std::size_t bound = reserve_bound(element, cursor);
        soup_.offsets.reserve(bound + 1);
        soup_.indices.reserve(bound * 3);
        std::array<double, 3> unused = {0.0, 0.0, 0.0};
        for (std::size_t f = 0; f < element.count; ++f)
        {
            for (std::size_t k = 0; k < element.properties.size(); ++k)
            {
                const PlyProperty& property = element.properties[k];
                if (static_cast<int>(k) != layout_.indices)
                {
                    if (!skip_or_read(property, cursor, -1, unused))
                    {
                        return truncated(element, f);
                    }
                    continue;
                }
                if (!cursor.has(ply_type_size(property.count_type)))
                {
                    return truncated(element, f);
                }
                const long long count = cursor.read_integer(property.count_type);
                if (count < 3)
                {
                    return face_error(
                        element, f, 0,
                        "face with " + std::to_string(count) + " vertices (need at least 3)");
                }
                const auto n = static_cast<std::size_t>(count);
                if (!cursor.has(n * ply_type_size(property.type)))
                {
                    return truncated(element, f);
                }
                corners_.clear();
                for (std::size_t i = 0; i < n; ++i)
                {
                    const long long index = cursor.read_integer(property.type);
                    Status status = check_index(index, element, f, 0);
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

    Status binary_skip(const PlyElement& element, BinaryCursor& cursor)
    {
        report_.ignored_elements += element.count;
        if (element.properties.empty())
        {
            return Status::success();
        }
        const std::size_t fixed = element.fixed_record_size();
        if (fixed > 0)
        {
            cursor.skip(fixed * element.count);  // size checked by the caller
            return Status::success();
        }
        std::array<double, 3> unused = {0.0, 0.0, 0.0};
        for (std::size_t r = 0; r < element.count; ++r)
        {
            for (const PlyProperty& property : element.properties)
            {
                if (!skip_or_read(property, cursor, -1, unused))
                {
                    return truncated(element, r);
                }
            }
        }
        return Status::success();
    }
};

}  // namespace

Status parse_ply_binary(const PlyHeader& header, const PlyLayout& layout, std::string_view name,
                        std::string_view data, PolygonSoup& soup, LoadReport& report)
{
    BinaryBodyParser parser(header, layout, name, soup, report);
    return parser.parse(data);
}

}  // namespace citylod::detail
