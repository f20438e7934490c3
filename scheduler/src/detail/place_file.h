#pragma once
// Putting a finished file of one output folder into another, as the merge of per-tile jobs does
// with the buildings' files.

#include <filesystem>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! \p to gets the bytes of \p from through a temporary name in its folder (created as needed) and
//! a rename, so it holds its old content or all of the new. The temporary is a hard link when the
//! file system allows, else a copy: citylod replaces files by renaming and never writes into one,
//! so a later run into \p from's folder cannot change \p to through the shared bytes.
//! \return io_error naming \p to, with the temporary removed.
[[nodiscard]] Status place_file(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace citylod::scheduler::detail
