#pragma once
// File and folder names derived from building and tile ids.

#include <string>
#include <string_view>

namespace citylod::scheduler::detail
{

//! \p id itself when it is a safe file name ([A-Za-z0-9._-], not starting with '.', at most 100
//! characters); otherwise the id with every other character replaced by '_', cut to 80
//! characters, plus '-' and 12 hex digits of its SHA-256, so distinct ids never share a name.
[[nodiscard]] std::string output_name(std::string_view id);

}  // namespace citylod::scheduler::detail
