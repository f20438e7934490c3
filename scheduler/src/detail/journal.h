#pragma once
// The resume journal: one JSON line per finished building ({"key", "entry"}), appended and fsync'd
// as each building finishes, so a run killed at any point (kill -9, power loss) loses at most the
// buildings in flight. A torn last line is ignored on reading and closed on the next append.

#include <filesystem>
#include <map>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

class Journal
{
public:
    //! Opens (creating) \p path for appending. \return io_error naming the file.
    [[nodiscard]] static Result<std::unique_ptr<Journal>> open(const std::filesystem::path& path);
    ~Journal();
    Journal(const Journal&) = delete;
    Journal& operator=(const Journal&) = delete;

    //! Appends one record and waits until it is on disk. Thread-safe.
    [[nodiscard]] Status append(const std::string& key, const nlohmann::ordered_json& entry);

private:
    Journal(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
    int fd_;
    std::filesystem::path path_;
    std::mutex mutex_;
};

//! Every record of the journals `journal*.jsonl` in \p folder (a local run's and the shards'),
//! by key; the last record of a key wins. Unreadable lines (a torn write) are skipped.
[[nodiscard]] std::map<std::string, nlohmann::ordered_json> read_journals(
    const std::filesystem::path& folder);

}  // namespace citylod::scheduler::detail
