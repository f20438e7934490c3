#include "detail/text_stream.h"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <system_error>
#include <unistd.h>

namespace citylod::scheduler::detail
{
namespace
{

std::atomic<std::uint64_t> g_text_stream_serial{0};

}  // namespace

StreamedTextFile::~StreamedTextFile()
{
    discard();
}

void StreamedTextFile::discard() noexcept
{
    if (file_ != nullptr)
    {
        std::fclose(file_);
        file_ = nullptr;
    }
    if (!temp_.empty())
    {
        std::error_code ignored;
        std::filesystem::remove(temp_, ignored);
        temp_.clear();
    }
}

Status StreamedTextFile::fail(const std::string& reason)
{
    discard();
    return Status::error(Errc::io_error, path_.string() + ": cannot write: " + reason);
}

Status StreamedTextFile::open()
{
    if (path_.filename().empty())
    {
        return fail("not a file path");
    }
    // The process id and a counter make the name unique; the exclusive open never takes over
    // another writer's file.
    temp_ = path_.parent_path() /
            ("." + path_.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
             std::to_string(g_text_stream_serial.fetch_add(1)));
    file_ = std::fopen(temp_.c_str(), "wbx");
    if (file_ == nullptr)
    {
        const int error = errno;
        temp_.clear();  // not ours: another writer's, or none was made
        return fail(std::generic_category().message(error));
    }
    return Status::success();
}

Status StreamedTextFile::append(std::string_view text)
{
    if (file_ == nullptr)
    {
        return fail("not open");
    }
    errno = 0;
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
    {
        return fail(std::generic_category().message(errno != 0 ? errno : EIO));
    }
    return Status::success();
}

Status StreamedTextFile::commit()
{
    if (file_ == nullptr)
    {
        return fail("not open");
    }
    errno = 0;
    const bool flushed = std::fflush(file_) == 0;
    const int flush_errno = errno;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!flushed || !closed)
    {
        return fail(std::generic_category().message(flush_errno != 0 ? flush_errno : EIO));
    }
    std::error_code error;
    std::filesystem::rename(temp_, path_, error);
    if (error)
    {
        return fail(error.message());
    }
    temp_.clear();
    return Status::success();
}

}  // namespace citylod::scheduler::detail
