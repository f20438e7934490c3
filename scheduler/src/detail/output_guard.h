#pragma once
// Keeps a run's writes inside its output folder.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! An error naming the first symbolic link found under \p out_dir (the folder itself may be one):
//! a link such as OUT/buildings -> /elsewhere would make every write below it land outside the
//! output folder, and a resumed run would trust and delete files there. File names below the
//! folder come from output_name(), so with no link in the tree no write can leave it.
[[nodiscard]] Status check_output_folder(const std::filesystem::path& out_dir);

//! Whether \p file is a non-empty relative path without a root name or "..": a name read from a
//! manifest or journal that stays inside the folder it is relative to.
[[nodiscard]] bool stays_inside(const std::string& file);

//! Whether every file a journal entry names (entry_files()) is a relative path without "..":
//! a journal is read back from disk, and an edited or corrupted one must not make a resumed run
//! trust, list or read files outside the output folder.
[[nodiscard]] bool entry_files_inside(const nlohmann::ordered_json& entry);

}  // namespace citylod::scheduler::detail
