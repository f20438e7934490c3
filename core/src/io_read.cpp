// read_mesh / read_soup / read_mesh_from_memory: the whole file is read into memory once, handed to
// the format's parser (bytes -> polygon soup) and then to build_mesh's clean-up.

#include <cerrno>
#include <cstdio>
#include <memory>
#include <system_error>
#include <utility>

#include "detail/io_build.h"
#include "detail/io_guard.h"
#include "detail/io_readers.h"
#include "detail/io_text.h"

namespace citylod
{
namespace
{

struct FileCloser
{
    void operator()(std::FILE* file) const { std::fclose(file); }
};

struct FileBytes
{
    std::unique_ptr<char[]> data;
    std::size_t size = 0;
};

Status check_exists(const std::filesystem::path& path, const std::string& name)
{
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
    {
        return Status::error(Errc::io_error, detail::in_file(name, "cannot open: no such file"));
    }
    if (std::filesystem::is_directory(status))
    {
        return Status::error(Errc::io_error,
                             detail::in_file(name, "is a directory, not a mesh file"));
    }
    return Status::success();
}

Status read_file(const std::filesystem::path& path, const std::string& name, FileBytes& bytes)
{
    std::error_code ec;
    const std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
    if (!file)
    {
        return Status::error(
            Errc::io_error,
            detail::in_file(name, "cannot open: " + std::generic_category().message(errno)));
    }
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec)
    {
        return Status::error(Errc::io_error,
                             detail::in_file(name, "cannot read its size: " + ec.message()));
    }
    bytes.size = static_cast<std::size_t>(size);
    bytes.data = std::make_unique_for_overwrite<char[]>(bytes.size + 1);
    if (std::fread(bytes.data.get(), 1, bytes.size, file.get()) != bytes.size)
    {
        return Status::error(Errc::io_error,
                             detail::in_file(name, "read error (file shorter than its size?)"));
    }
    return Status::success();
}

bool only_whitespace(std::string_view bytes)
{
    for (char c : bytes)
    {
        if (!detail::is_blank(c) && c != '\n')
        {
            return false;
        }
    }
    return true;
}

Status parse(std::string_view bytes, MeshFormat format, std::string_view name, PolygonSoup& soup,
             LoadReport& report)
{
    if (only_whitespace(bytes))
    {
        return Status::error(Errc::empty_mesh, detail::in_file(name, "file is empty"));
    }
    Status status = Status::success();
    report.format = format;
    switch (format)
    {
        case MeshFormat::obj:
            status = detail::parse_obj(bytes, name, soup, report);
            break;
        case MeshFormat::ply:
            status = detail::parse_ply(bytes, name, soup, report);
            break;
        case MeshFormat::off:
            status = detail::parse_off(bytes, name, soup, report);
            break;
        case MeshFormat::stl:
            status = detail::parse_stl(bytes, name, soup, report);
            break;
        case MeshFormat::unknown:
            return Status::error(
                Errc::unknown_format,
                detail::in_file(name, "unknown mesh format (use .obj, .ply, .off or .stl)"));
    }
    return status;
}

// \p build turns the parsed soup into the result (a mesh or a triangle list).
template <class Build>
Status parse_and_build(std::string_view bytes, MeshFormat format, std::string_view name,
                       const ReadOptions& options, LoadReport& report, Build&& build)
{
    Status status = validate(options);
    if (!status)
    {
        return status;
    }
    PolygonSoup soup;
    status = parse(bytes, format, name, soup, report);
    return status ? build(soup) : status;
}

template <class Build>
Status read_and_build(const std::filesystem::path& path, const std::string& name,
                      const ReadOptions& options, LoadReport& report, Build&& build)
{
    Status status = validate(options);
    if (!status)
    {
        return status;
    }
    status = check_exists(path, name);
    if (!status)
    {
        return status;
    }
    const MeshFormat format = format_from_path(path);
    if (format == MeshFormat::unknown)
    {
        return Status::error(
            Errc::unknown_format,
            detail::in_file(name, "unknown mesh format '" + path.extension().string() +
                                      "' (use .obj, .ply, .off or .stl)"));
    }
    PolygonSoup soup;
    {
        FileBytes bytes;
        status = read_file(path, name, bytes);
        if (!status)
        {
            return status;
        }
        status = parse({bytes.data.get(), bytes.size}, format, name, soup, report);
        if (!status)
        {
            return status;
        }
    }  // the file's bytes are released before the mesh is built
    return build(soup);
}

}  // namespace

Result<LoadedMesh> read_mesh(const std::filesystem::path& path, const ReadOptions& options)
{
    const std::string name = path.string();
    return detail::fill_in_place(
        [&](LoadedMesh& out)
        {
            return detail::guarded(name,
                                   [&]
                                   {
                                       return read_and_build(path, name, options, out.report,
                                                             [&](const PolygonSoup& soup) {
                                                                 return detail::build_cleaned_mesh(
                                                                     soup, name, options, out);
                                                             });
                                   });
        });
}

Result<LoadedSoup> read_soup(const std::filesystem::path& path, const ReadOptions& options)
{
    const std::string name = path.string();
    LoadedSoup out;
    const Status status = detail::guarded(
        name,
        [&]
        {
            return read_and_build(path, name, options, out.report,
                                  [&](const PolygonSoup& soup)
                                  { return detail::build_cleaned_soup(soup, name, options, out); });
        });
    if (!status)
    {
        return status;
    }
    return Result<LoadedSoup>(std::move(out));
}

Result<LoadedMesh> read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                         std::string_view name, const ReadOptions& options)
{
    return detail::fill_in_place(
        [&](LoadedMesh& out)
        {
            return detail::guarded(
                name,
                [&]
                {
                    return parse_and_build(
                        bytes, format, name, options, out.report,
                        [&](const PolygonSoup& soup)
                        { return detail::build_cleaned_mesh(soup, name, options, out); });
                });
        });
}

}  // namespace citylod
