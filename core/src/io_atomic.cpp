// write_file_atomic: the bytes go to a temporary file next to the target, which is renamed over it
// once complete. A rename within one folder is atomic on POSIX file systems, so readers see the old
// file or the new one, never a partial one, and a failed write leaves nothing behind.

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <string>
#include <system_error>

#include "citylod/core/io.h"

#include "detail/io_guard.h"
#include "detail/io_text.h"

namespace citylod
{
namespace
{

std::atomic<std::uint64_t> g_temp_counter{0};

std::filesystem::path temp_path_for(const std::filesystem::path& path, int attempt)
{
    // Unique within the process by the counter, across processes (very likely) by the clock; a
    // collision makes the exclusive open fail and the caller retries with another name.
    const auto ticks =
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    const std::uint64_t serial = g_temp_counter.fetch_add(1);
    std::string name = "." + path.filename().string() + ".tmp-" +
                       std::to_string(ticks % 1000000007ULL) + "-" + std::to_string(serial) + "-" +
                       std::to_string(attempt);
    return path.parent_path() / name;
}

Status write_error(const std::filesystem::path& path, const std::string& reason)
{
    return Status::error(Errc::io_error, detail::in_file(path.string(), "cannot write: " + reason));
}

}  // namespace

Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes)
{
    return detail::guarded(
        path.string(),
        [&]() -> Status
        {
            if (path.filename().empty())
            {
                return write_error(path, "not a file path");
            }
            constexpr int kAttempts = 8;
            std::filesystem::path temp;
            std::FILE* file = nullptr;
            for (int attempt = 0; attempt < kAttempts && file == nullptr; ++attempt)
            {
                temp = temp_path_for(path, attempt);
                file = std::fopen(temp.c_str(),
                                  "wbx");  // exclusive: never clobbers another writer's file
                if (file == nullptr && errno != EEXIST)
                {
                    return write_error(path, std::generic_category().message(errno));
                }
            }
            if (file == nullptr)
            {
                return write_error(path, "no free temporary file name");
            }
            errno = 0;
            const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
            const bool flushed = std::fflush(file) == 0;
            const int write_errno = errno;
            const bool closed = std::fclose(file) == 0;
            std::error_code ec;
            if (!written || !flushed || !closed)
            {
                std::filesystem::remove(temp, ec);
                return write_error(
                    path, std::generic_category().message(write_errno != 0 ? write_errno : EIO));
            }
            std::filesystem::rename(temp, path, ec);
            if (ec)
            {
                std::error_code ignored;
                std::filesystem::remove(temp, ignored);
                return write_error(path, ec.message());
            }
            return Status::success();
        });
}

}  // namespace citylod
