#pragma once
// A text file written piece by piece with write_file_atomic's promise: the pieces go to a temporary
// file next to the target, renamed over it by commit(), so the path holds its old content or all of
// the new one. The city files use it to stay out of memory as a whole.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

class StreamedTextFile
{
public:
    explicit StreamedTextFile(std::filesystem::path path) : path_(std::move(path)) {}
    StreamedTextFile(const StreamedTextFile&) = delete;
    StreamedTextFile& operator=(const StreamedTextFile&) = delete;
    //! Removes the temporary file when commit() was not reached.
    ~StreamedTextFile();

    //! Creates the temporary file. \return io_error naming the path.
    [[nodiscard]] Status open();
    //! \return io_error naming the path; the temporary file is then removed and later calls fail.
    [[nodiscard]] Status append(std::string_view text);
    //! Flushes, closes and renames into place. \return io_error naming the path.
    [[nodiscard]] Status commit();

private:
    [[nodiscard]] Status fail(const std::string& reason);
    void discard() noexcept;

    std::filesystem::path path_;
    std::filesystem::path temp_;
    std::FILE* file_ = nullptr;
};

}  // namespace citylod::scheduler::detail
