#include "detail/journal.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <unistd.h>

#include "detail/output_guard.h"

namespace citylod::scheduler::detail
{
namespace
{

Status write_all(int fd, std::string_view bytes, const std::filesystem::path& path)
{
    while (!bytes.empty())
    {
        const ssize_t written = ::write(fd, bytes.data(), bytes.size());
        if (written < 0)
        {
            if (errno == EINTR)
            {
                continue;
            }
            return Status::error(Errc::io_error,
                                 path.string() + ": cannot write: " + std::strerror(errno));
        }
        bytes.remove_prefix(static_cast<std::size_t>(written));
    }
    return Status::success();
}

}  // namespace

Result<std::unique_ptr<Journal>> Journal::open(const std::filesystem::path& path)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0)
    {
        return Status::error(Errc::io_error,
                             path.string() + ": cannot open the journal: " + std::strerror(errno));
    }
    std::unique_ptr<Journal> journal(new Journal(fd, path));
    // A run killed mid-write leaves a line without its newline; close it so the next record
    // starts on a line of its own.
    const off_t size = ::lseek(fd, 0, SEEK_END);
    if (size > 0)
    {
        std::ifstream in(path, std::ios::binary);
        in.seekg(size - 1);
        char last = '\n';
        in.get(last);
        if (last != '\n')
        {
            if (Status status = write_all(fd, "\n", path); !status)
            {
                return status;
            }
        }
    }
    return journal;
}

Journal::~Journal()
{
    ::close(fd_);
}

Status Journal::append(const std::string& key, const nlohmann::ordered_json& entry)
{
    nlohmann::ordered_json record = nlohmann::ordered_json::object();
    record["key"] = key;
    record["entry"] = entry;
    const std::string line = record.dump() + "\n";
    const std::lock_guard lock(mutex_);
    if (Status status = write_all(fd_, line, path_); !status)
    {
        return status;
    }
    if (::fdatasync(fd_) != 0)
    {
        return Status::error(Errc::io_error,
                             path_.string() + ": cannot sync the journal: " + std::strerror(errno));
    }
    return Status::success();
}

std::map<std::string, nlohmann::ordered_json> read_journals(const std::filesystem::path& folder)
{
    std::map<std::string, nlohmann::ordered_json> records;
    std::error_code error;
    std::vector<std::filesystem::path> files;
    for (const auto& item : std::filesystem::directory_iterator(folder, error))
    {
        const std::string name = item.path().filename().string();
        if (name.rfind("journal", 0) == 0 && item.path().extension() == ".jsonl")
        {
            files.push_back(item.path());
        }
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files)
    {
        std::ifstream in(file, std::ios::binary);
        std::string line;
        while (std::getline(in, line))
        {
            auto record = nlohmann::ordered_json::parse(line, nullptr, false);
            if (record.is_discarded() || !record.is_object() || !record.contains("key") ||
                !record["key"].is_string() || !record.contains("entry") ||
                !record["entry"].is_object() || !entry_files_inside(record["entry"]))
            {
                continue;
            }
            records[record["key"].get<std::string>()] = std::move(record["entry"]);
        }
    }
    return records;
}

}  // namespace citylod::scheduler::detail
