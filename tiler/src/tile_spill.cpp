#include "detail/tile_spill.h"

#include <algorithm>
#include <cerrno>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/statvfs.h>
#include <system_error>
#include <type_traits>
#include <unistd.h>

namespace citylod::tiler::detail
{
namespace
{

int make_scratch_file()
{
    std::error_code ec;
    const std::filesystem::path folder = std::filesystem::temp_directory_path(ec);
    if (ec)
    {
        return -1;
    }
    std::string name = (folder / "citylod-tiles-XXXXXX").string();
    // Close-on-exec: a child process (the headless browser of `render`) must not hold the file.
    const int fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd >= 0)
    {
        ::unlink(name.c_str());
    }
    return fd;
}

// The scratch file is a speed-up only: it never takes the space the run's outputs need. It keeps
// off the last 1 GiB or 5% of its file system (a miss then reads the tile's mesh file again).
bool leaves_room(int fd, std::uint64_t bytes)
{
    struct statvfs fs
    {
    };
    if (::fstatvfs(fd, &fs) != 0)
    {
        return false;
    }
    const std::uint64_t block = fs.f_frsize != 0 ? fs.f_frsize : fs.f_bsize;
    const std::uint64_t available = static_cast<std::uint64_t>(fs.f_bavail) * block;
    const std::uint64_t reserve = std::max<std::uint64_t>(
        std::uint64_t{1} << 30, static_cast<std::uint64_t>(fs.f_blocks) * block / 20);
    return available > reserve && available - reserve > bytes;
}

// pwrite or pread until \p size bytes are through (they may stop short), retrying on EINTR.
template <class Byte, class Transfer>
bool transfer_all(Transfer transfer, int fd, Byte* bytes, std::size_t size, std::uint64_t offset)
{
    while (size > 0)
    {
        const ssize_t done = transfer(fd, bytes, size, static_cast<off_t>(offset));
        if (done < 0 && errno == EINTR)
        {
            continue;
        }
        if (done <= 0)
        {
            return false;
        }
        bytes += done;
        size -= static_cast<std::size_t>(done);
        offset += static_cast<std::uint64_t>(done);
    }
    return true;
}

bool write_all(int fd, const void* data, std::size_t size, std::uint64_t offset)
{
    return transfer_all(::pwrite, fd, static_cast<const char*>(data), size, offset);
}

bool read_all(int fd, void* data, std::size_t size, std::uint64_t offset)
{
    return transfer_all(::pread, fd, static_cast<char*>(data), size, offset);
}

template <class T>
std::uint64_t bytes_of(const std::vector<T>& values)
{
    return values.size() * sizeof(T);
}

static_assert(std::is_trivially_copyable_v<SeamVertex> && sizeof(SeamVertex) == 32,
              "seam vertices go to the scratch file as bytes");

}  // namespace

TileSpill::TileSpill(std::size_t tile_count) : fd_(make_scratch_file()), records_(tile_count) {}

TileSpill::~TileSpill()
{
    if (fd_ >= 0)
    {
        ::close(fd_);
    }
}

bool TileSpill::put(std::size_t tile, const TileSoup& soup)
{
    std::lock_guard lock(mutex_);
    if (tile >= records_.size())
    {
        return false;
    }
    const auto at = append({{soup.points.data(), bytes_of(soup.points)},
                            {soup.triangles.data(), bytes_of(soup.triangles)},
                            {soup.boundary_vertices.data(), bytes_of(soup.boundary_vertices)}});
    if (!at)
    {
        return false;
    }
    Record record;
    record.offset = *at;
    record.points = soup.points.size();
    record.triangles = soup.triangles.size();
    record.boundary = soup.boundary_vertices.size();
    record.bbox = soup.bbox;
    record.present = true;
    records_[tile] = record;
    return true;
}

bool TileSpill::has(std::size_t tile) const
{
    std::lock_guard lock(mutex_);
    return tile < records_.size() && records_[tile].present;
}

std::optional<TileSoup> TileSpill::get(std::size_t tile) const
{
    const auto record = record_with(tile, &Record::present);
    if (!record)
    {
        return std::nullopt;
    }
    TileSoup soup;
    soup.points.resize(record->points);
    soup.triangles.resize(record->triangles);
    soup.boundary_vertices.resize(record->boundary);
    soup.bbox = record->bbox;
    if (!read_parts(record->offset,
                    {{soup.points.data(), bytes_of(soup.points)},
                     {soup.triangles.data(), bytes_of(soup.triangles)},
                     {soup.boundary_vertices.data(), bytes_of(soup.boundary_vertices)}}))
    {
        return std::nullopt;
    }
    return soup;
}

bool TileSpill::put_grid(std::size_t tile, const TriangleGrid& grid)
{
    std::lock_guard lock(mutex_);
    if (tile >= records_.size() || !records_[tile].present || records_[tile].has_grid)
    {
        return false;
    }
    const auto at = append({{grid.offsets_.data(), bytes_of(grid.offsets_)},
                            {grid.items_.data(), bytes_of(grid.items_)}});
    if (!at)
    {
        return false;
    }
    Record& record = records_[tile];
    record.grid_offset = *at;
    record.grid_offsets = grid.offsets_.size();
    record.grid_items = grid.items_.size();
    record.grid_x0 = grid.x0_;
    record.grid_y0 = grid.y0_;
    record.grid_cell = grid.cell_;
    record.grid_nx = grid.nx_;
    record.grid_ny = grid.ny_;
    record.has_grid = true;
    return true;
}

std::optional<TriangleGrid> TileSpill::get_grid(std::size_t tile) const
{
    const auto record = record_with(tile, &Record::has_grid);
    if (!record)
    {
        return std::nullopt;
    }
    TriangleGrid grid;
    grid.x0_ = record->grid_x0;
    grid.y0_ = record->grid_y0;
    grid.cell_ = record->grid_cell;
    grid.nx_ = record->grid_nx;
    grid.ny_ = record->grid_ny;
    grid.offsets_.resize(record->grid_offsets);
    grid.items_.resize(record->grid_items);
    if (!read_parts(record->grid_offset, {{grid.offsets_.data(), bytes_of(grid.offsets_)},
                                          {grid.items_.data(), bytes_of(grid.items_)}}))
    {
        return std::nullopt;
    }
    return grid;
}

std::optional<std::uint64_t> TileSpill::append(
    std::initializer_list<std::pair<const void*, std::size_t>> parts)
{
    std::uint64_t total = 0;
    for (const auto& part : parts)
    {
        total += part.second;
    }
    if (fd_ < 0 || !leaves_room(fd_, total))
    {
        return std::nullopt;
    }
    const std::uint64_t start = end_;
    std::uint64_t at = start;
    for (const auto& [data, size] : parts)
    {
        if (!write_all(fd_, data, size, at))
        {
            return std::nullopt;
        }
        at += size;
    }
    end_ = at;
    return start;
}

std::optional<TileSpill::Record> TileSpill::record_with(std::size_t tile, bool Record::*flag) const
{
    std::lock_guard lock(mutex_);
    if (fd_ < 0 || tile >= records_.size() || !(records_[tile].*flag))
    {
        return std::nullopt;
    }
    return records_[tile];
}

bool TileSpill::read_parts(std::uint64_t offset,
                           std::initializer_list<std::pair<void*, std::size_t>> parts) const
{
    for (const auto& [data, size] : parts)
    {
        if (!read_all(fd_, data, size, offset))
        {
            return false;
        }
        offset += size;
    }
    return true;
}

bool TileSpill::put_border(std::size_t tile, const TileBorder& border)
{
    std::lock_guard lock(mutex_);
    if (tile >= records_.size() || border.vertices.size() != border.positions.size())
    {
        return false;
    }
    const auto at = append({{border.vertices.data(), bytes_of(border.vertices)},
                            {border.positions.data(), bytes_of(border.positions)}});
    if (!at)
    {
        return false;
    }
    Record& record = records_[tile];
    record.has_border = true;
    record.border_offset = *at;
    record.border_vertices = border.vertices.size();
    return true;
}

std::optional<TileBorder> TileSpill::get_border(std::size_t tile) const
{
    const auto record = record_with(tile, &Record::has_border);
    if (!record)
    {
        return std::nullopt;
    }
    TileBorder border;
    border.vertices.resize(record->border_vertices);
    border.positions.resize(record->border_vertices);
    if (!read_parts(record->border_offset, {{border.vertices.data(), bytes_of(border.vertices)},
                                            {border.positions.data(), bytes_of(border.positions)}}))
    {
        return std::nullopt;
    }
    return border;
}

bool TileSpill::put_seam(std::size_t tile, const std::vector<SeamVertex>& seam)
{
    std::lock_guard lock(mutex_);
    if (tile >= records_.size())
    {
        return false;
    }
    const auto at = append({{seam.data(), bytes_of(seam)}});
    if (!at)
    {
        return false;
    }
    Record& record = records_[tile];
    record.has_seam = true;
    record.seam_offset = *at;
    record.seam_vertices = seam.size();
    return true;
}

std::optional<std::vector<SeamVertex>> TileSpill::get_seam(std::size_t tile) const
{
    const auto record = record_with(tile, &Record::has_seam);
    if (!record)
    {
        return std::nullopt;
    }
    std::vector<SeamVertex> seam(record->seam_vertices);
    if (!read_parts(record->seam_offset, {{seam.data(), bytes_of(seam)}}))
    {
        return std::nullopt;
    }
    return seam;
}

}  // namespace citylod::tiler::detail
