#include "detail/text_stream.h"

#include <cerrno>
#include <system_error>

#include "citylod/core/io.h"

namespace citylod::scheduler::detail
{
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
    file_ = create_temp_for(path_, "tmp", temp_);
    if (file_ == nullptr)
    {
        return fail(errno == EEXIST ? "no free temporary file name"
                                    : std::generic_category().message(errno));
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
