#pragma once
//! \file json_file.h
//! Reading JSON documents with errors that name the file and the position.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "citylod/core/status.h"

namespace citylod::config
{

//! \return the parsed document, or io_error / parse_error with "<file>: line L, column C:
//! <problem>".
[[nodiscard]] Result<nlohmann::json> read_json_file(const std::filesystem::path& path);

}  // namespace citylod::config
