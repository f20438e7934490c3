#pragma once
//! \file load.h
//! Reading, overriding, validating and printing run configurations.
//!
//! Errors name the JSON path of the offending value (RFC 6901 pointer) after the file or the
//! command-line flag it came from: `city.json: /lods/1/ratio: must be in (0,1]`. Keys starting with
//! "//" are comments and are ignored at every level (docs/config.md).

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "citylod/config/run_config.h"
#include "citylod/core/status.h"

namespace citylod::config
{

//! One command-line override: the value at a JSON pointer of the config document.
struct Override
{
    std::string pointer;  //!< e.g. "/simplify/filter/iterations"
    nlohmann::json value;
    std::string origin;  //!< the flag it came from, used in errors ("--threads")
};

//! Parses "POINTER=VALUE" (the `--set` flag): VALUE is JSON when it parses as JSON, else a string.
[[nodiscard]] Result<Override> parse_set_option(std::string_view text);

//! Writes the overrides into \p document, creating intermediate objects.
//! \return bad_params naming the override's origin when a pointer is malformed or leads through a
//! value that is not an object.
[[nodiscard]] Status apply_overrides(nlohmann::json& document, std::span<const Override> overrides);

//! Parses a config document. \p source names it in errors (the file name); \p base_dir is where
//! relative paths start. Values set by \p overrides (already applied to \p document) are blamed
//! on their flag instead.
//! \return bad_params "<source>: <pointer>: <problem>" for unknown keys, wrong types and
//! impossible values.
[[nodiscard]] Result<RunConfig> parse_run_config(const nlohmann::json& document,
                                                 std::string_view source,
                                                 const std::filesystem::path& base_dir,
                                                 std::span<const Override> overrides = {});

//! Reads \p file (io_error / parse_error naming it), applies \p overrides and parses the result.
[[nodiscard]] Result<RunConfig> load_run_config(const std::filesystem::path& file,
                                                std::span<const Override> overrides = {});

//! The defaults with \p overrides applied (runs from flags alone); base_dir is the current folder.
[[nodiscard]] Result<RunConfig> config_from_overrides(std::span<const Override> overrides);

//! What a run needs beyond a valid document: an input, an output folder, footprints for the
//! footprint split. \return bad_params naming the missing value and the flag that sets it.
[[nodiscard]] Status validate_for_run(const RunConfig& config);

//! The complete document of \p config (every field, defaults included), in declaration order.
[[nodiscard]] nlohmann::ordered_json to_json(const RunConfig& config);

//! The defaults as a complete example with a "//" comment before each field (`citylod config
//! --print-defaults`). It parses back to the defaults.
[[nodiscard]] std::string commented_defaults();

}  // namespace citylod::config
