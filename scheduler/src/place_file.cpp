#include "detail/place_file.h"

#include <atomic>
#include <cstdint>
#include <string>
#include <system_error>
#include <unistd.h>

namespace citylod::scheduler::detail
{
namespace
{

std::atomic<std::uint64_t> g_place_serial{0};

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
    // The process id and a counter keep concurrent merges and this one's files apart.
    const std::filesystem::path temp =
        to.parent_path() / ("." + to.filename().string() + ".place-" + std::to_string(::getpid()) +
                            "-" + std::to_string(g_place_serial.fetch_add(1)));
    std::filesystem::create_hard_link(from, temp, error);
    if (error)
    {
        // Another file system, or one without hard links.
        error.clear();
        std::filesystem::copy_file(from, temp, error);
    }
    std::error_code ignored;
    if (error)
    {
        std::filesystem::remove(temp, ignored);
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
