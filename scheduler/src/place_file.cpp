#include "detail/place_file.h"

#include <string>
#include <system_error>

#include "citylod/core/io.h"

namespace citylod::scheduler::detail
{
namespace
{

Status place_error(const std::filesystem::path& to, const std::string& what,
                   const std::error_code& error)
{
    return Status::error(Errc::io_error, to.string() + ": " + what + ": " + error.message());
}

}  // namespace

Status place_file(const std::filesystem::path& from, const std::filesystem::path& to)
{
    std::error_code error;
    std::filesystem::create_directories(to.parent_path(), error);
    if (error)
    {
        return place_error(to, "cannot create its folder", error);
    }
    // Both the hard link and the copy refuse an existing name, so a name another merge is using
    // is never taken over: the next name is tried instead.
    std::filesystem::path temp;
    for (int attempt = 0; attempt < kTempPathAttempts; ++attempt)
    {
        temp = temp_path_for(to, "place", attempt);
        error.clear();
        std::filesystem::create_hard_link(from, temp, error);
        if (error && error != std::errc::file_exists)
        {
            // Another file system, or one without hard links.
            error.clear();
            std::filesystem::copy_file(from, temp, error);
        }
        if (error != std::errc::file_exists)
        {
            break;
        }
    }
    std::error_code ignored;
    if (error)
    {
        if (error != std::errc::file_exists)
        {
            std::filesystem::remove(temp, ignored);
        }
        return place_error(to, "cannot copy " + from.string(), error);
    }
    std::filesystem::rename(temp, to, error);
    // rename() does nothing when both names are links to one file (a repeated merge): the
    // temporary is then still there.
    std::filesystem::remove(temp, ignored);
    if (error)
    {
        return place_error(to, "cannot rename into place", error);
    }
    return {};
}

}  // namespace citylod::scheduler::detail
