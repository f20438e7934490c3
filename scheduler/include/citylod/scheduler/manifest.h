#pragma once
//! \file manifest.h
//! The run manifest (docs/manifest.md, schema docs/manifest.schema.json): what scripts read after
//! a run, and what the jobs of one city (per-tile jobs, cluster shards) merge into.

#include <span>
#include <string>
#include <string_view>

#include "citylod/core/status.h"

namespace citylod::scheduler
{

//! "citylod-manifest": the manifest's "format" key.
inline constexpr const char* kManifestFormat = "citylod-manifest";
inline constexpr int kManifestVersion = 1;

//! \p manifest_json with every "timing" key removed at every level, dumped the same way as the
//! manifest: two runs of the same inputs and parameters give equal strings.
//! \return parse_error when the text is not JSON.
[[nodiscard]] Result<std::string> without_timing(std::string_view manifest_json);

//! Merges the manifests of jobs over one city (same run id): buildings and tiles are united and
//! sorted, the summary recomputed, job timings summed. A building or tile in several jobs must be
//! identical there apart from its timing. The result is byte-identical to the manifest of one job
//! over the union (apart from top-level timing).
//! \p names (one per manifest, e.g. its file) name them in the messages; else "manifest k".
//! \return parse_error (not a manifest), bad_params (different run ids, conflicting entries).
[[nodiscard]] Result<std::string> merge_manifests(std::span<const std::string> manifests,
                                                  std::span<const std::string> names = {});

}  // namespace citylod::scheduler
