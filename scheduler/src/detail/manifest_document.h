#pragma once
// Building the manifest document from the run's identity and the per-building entries.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "detail/identity.h"

namespace citylod::scheduler::detail
{

//! The whole manifest, buildings and tiles sorted by id / name (byte order).
[[nodiscard]] nlohmann::ordered_json manifest_document(
    const RunIdentity& identity, const std::string& tool_version,
    std::vector<nlohmann::ordered_json> buildings, std::vector<nlohmann::ordered_json> tiles,
    nlohmann::ordered_json timing);

//! The same document from its parts (used by the merge): header keys come from \p header.
[[nodiscard]] nlohmann::ordered_json assemble_manifest(
    const nlohmann::ordered_json& header, std::vector<nlohmann::ordered_json> buildings,
    std::vector<nlohmann::ordered_json> tiles, nlohmann::ordered_json timing);

//! How a manifest is written (2-space indent, trailing newline).
[[nodiscard]] std::string dump_manifest(const nlohmann::ordered_json& manifest);

}  // namespace citylod::scheduler::detail
