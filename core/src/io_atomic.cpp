// write_file_atomic and StagedFiles: the bytes go to a temporary file next to the target, which is
// renamed over it once complete (for a batch: once every file of the batch is complete). A rename
// within one folder is atomic on POSIX file systems, so readers see the old file or the new one,
// never a partial one, and a failed write leaves nothing behind.

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstddef>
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

Status write_error(const std::filesystem::path& path, const std::string& reason)
{
    return Status::error(Errc::io_error, detail::in_file(path.string(), "cannot write: " + reason));
}

// Writes all of bytes to a new temporary file next to path (its name in temp); on failure the
// temporary file is already removed.
Status write_temp_for(const std::filesystem::path& path, std::string_view bytes,
                      std::filesystem::path& temp)
{
    if (path.filename().empty())
    {
        return write_error(path, "not a file path");
    }
    std::FILE* file = create_temp_for(path, "tmp", temp);
    if (file == nullptr)
    {
        return write_error(path, errno == EEXIST ? std::string("no free temporary file name")
                                                 : std::generic_category().message(errno));
    }
    errno = 0;
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    const bool flushed = std::fflush(file) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(file) == 0;
    if (!written || !flushed || !closed)
    {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        return write_error(path,
                           std::generic_category().message(write_errno != 0 ? write_errno : EIO));
    }
    return Status::success();
}

// Two paths naming the same file without touching the file system (the file need not exist).
bool same_destination(const std::filesystem::path& a, const std::filesystem::path& b)
{
    return std::filesystem::absolute(a).lexically_normal() ==
           std::filesystem::absolute(b).lexically_normal();
}

// What a destination held before its batch was put in place.
struct PreviousFile
{
    bool existed = false;
    std::filesystem::path kept;  // a second name (hard link) of it; empty when none could be made
};

// Keeps the file at \p target under a second name, so it survives being replaced. A file system
// that cannot link leaves \p kept empty: that file cannot be put back.
PreviousFile keep_previous(const std::filesystem::path& target)
{
    PreviousFile previous;
    std::error_code ec;
    previous.existed = std::filesystem::exists(target, ec);
    if (!previous.existed || !std::filesystem::is_regular_file(target, ec))
    {
        return previous;
    }
    for (int attempt = 0; attempt < kTempPathAttempts; ++attempt)
    {
        std::filesystem::path kept = temp_path_for(target, "old", attempt);
        std::filesystem::create_hard_link(target, kept, ec);
        if (!ec)
        {
            previous.kept = std::move(kept);
            break;
        }
        if (ec != std::errc::file_exists)
        {
            break;
        }
    }
    return previous;
}

// Undoes one rename of a batch: the previous file goes back (by a rename, so readers never see the
// destination missing), or the new file goes when there was none before.
void restore_previous(const std::filesystem::path& target, PreviousFile& previous) noexcept
{
    std::error_code ec;
    if (!previous.existed)
    {
        std::filesystem::remove(target, ec);
    }
    else if (!previous.kept.empty())
    {
        std::filesystem::rename(previous.kept, target, ec);
        if (!ec)
        {
            previous.kept.clear();
        }
    }
}

}  // namespace

std::filesystem::path temp_path_for(const std::filesystem::path& path, std::string_view kind,
                                    int attempt)
{
    // Unique within the process by the counter, across processes (very likely) by the clock; a
    // collision makes the caller's exclusive create fail and it retries with the next attempt.
    const auto ticks =
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    const std::uint64_t serial = g_temp_counter.fetch_add(1);
    std::string name = "." + path.filename().string() + "." + std::string(kind) + "-" +
                       std::to_string(ticks % 1000000007ULL) + "-" + std::to_string(serial) + "-" +
                       std::to_string(attempt);
    return path.parent_path() / name;
}

std::FILE* create_temp_for(const std::filesystem::path& path, std::string_view kind,
                           std::filesystem::path& temp)
{
    for (int attempt = 0; attempt < kTempPathAttempts; ++attempt)
    {
        std::filesystem::path name = temp_path_for(path, kind, attempt);
        // Exclusive: never clobbers another writer's file.
        std::FILE* file = std::fopen(name.c_str(), "wbx");
        if (file != nullptr)
        {
            temp = std::move(name);
            return file;
        }
        if (errno != EEXIST)
        {
            return nullptr;
        }
    }
    return nullptr;
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes)
{
    StagedFiles batch;
    Status status = batch.write(path, bytes);
    return status ? batch.commit() : status;
}

StagedFiles::~StagedFiles()
{
    discard();
}

Status StagedFiles::write(const std::filesystem::path& path, std::string_view bytes)
{
    Status status =
        detail::guarded(path.string(),
                        [&]() -> Status
                        {
                            for (const Staged& staged : staged_)
                            {
                                if (same_destination(staged.target, path))
                                {
                                    return write_error(path, "written twice by one command");
                                }
                            }
                            std::filesystem::path temp;
                            Status written = write_temp_for(path, bytes, temp);
                            if (written)
                            {
                                staged_.push_back({std::move(temp), path});
                            }
                            return written;
                        });
    if (!status)
    {
        discard();
    }
    return status;
}

Status StagedFiles::create_folders(const std::filesystem::path& folder)
{
    std::vector<std::filesystem::path> missing;
    std::error_code ec;
    for (std::filesystem::path at = folder; !at.empty() && !std::filesystem::exists(at, ec);
         at = at.parent_path())
    {
        missing.push_back(at);
        if (at == at.parent_path())
        {
            break;
        }
    }
    std::filesystem::create_directories(folder, ec);
    // Parents made before a deeper one failed are the batch's too.
    for (auto at = missing.rbegin(); at != missing.rend(); ++at)
    {
        std::error_code ignored;
        if (std::filesystem::is_directory(*at, ignored))
        {
            created_folders_.push_back(*at);
        }
    }
    if (ec || !std::filesystem::is_directory(folder))
    {
        return Status::error(
            Errc::io_error, detail::in_file(folder.string(),
                                            "cannot create folder: " +
                                                (ec ? ec.message() : std::string("not a folder"))));
    }
    return Status::success();
}

Status StagedFiles::commit()
{
    Status status = detail::guarded(
        staged_.empty() ? std::string() : staged_.front().target.string(),
        [&]() -> Status
        {
            // A folder in the way would fail its rename after earlier files were replaced; refuse
            // before touching any destination.
            for (const Staged& staged : staged_)
            {
                std::error_code ec;
                if (std::filesystem::is_directory(staged.target, ec))
                {
                    return write_error(staged.target, std::generic_category().message(EISDIR));
                }
            }
            // Each destination there already is kept under a second name (a hard link) until
            // the batch is in place, so a rename failing half-way can put back the files renamed
            // before it.
            std::vector<PreviousFile> previous(staged_.size());
            for (std::size_t k = 0; k < staged_.size(); ++k)
            {
                previous[k] = keep_previous(staged_[k].target);
            }
            const auto drop_previous = [&previous]()
            {
                for (const PreviousFile& file : previous)
                {
                    std::error_code ignored;
                    if (!file.kept.empty())
                    {
                        std::filesystem::remove(file.kept, ignored);
                    }
                }
            };
            for (std::size_t k = 0; k < staged_.size(); ++k)
            {
                std::error_code ec;
                std::filesystem::rename(staged_[k].temp, staged_[k].target, ec);
                if (ec)
                {
                    const Status failed = write_error(staged_[k].target, ec.message());
                    for (std::size_t j = 0; j < k; ++j)
                    {
                        restore_previous(staged_[j].target, previous[j]);
                    }
                    drop_previous();
                    return failed;
                }
            }
            drop_previous();
            staged_.clear();
            created_folders_.clear();  // they hold the committed files now
            return Status::success();
        });
    discard();
    return status;
}

void StagedFiles::discard() noexcept
{
    for (const Staged& staged : staged_)
    {
        std::error_code ignored;
        std::filesystem::remove(staged.temp, ignored);
    }
    staged_.clear();
    // Children first; remove() leaves a folder that is not empty (another writer's files, or
    // files renamed into place before a commit failed).
    for (auto folder = created_folders_.rbegin(); folder != created_folders_.rend(); ++folder)
    {
        std::error_code ignored;
        if (std::filesystem::is_empty(*folder, ignored))
        {
            std::filesystem::remove(*folder, ignored);
        }
    }
    created_folders_.clear();
}

}  // namespace citylod
