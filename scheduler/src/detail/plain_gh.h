#pragma once
// The fallback for a building whose feature-preserving simplification fails (most often its
// segmentation): plain Garland-Heckbert quadrics (paper eq. 8), no filtering, no planar regions.

#include <cstdint>
#include <span>

#include "citylod/core/simplify.h"

namespace citylod::scheduler::detail
{

//! Without planes there is no 2 x planes target: an "auto" LOD keeps this fraction of the input
//! vertices instead. Chosen by us: coarse enough to be an LOD, fine enough to keep the massing.
inline constexpr double kPlainGhAutoRatio = 0.1;

//! simplify() with params.collapse's validity checks and border handling, the GH metric and every
//! face ungrouped. The report has planes == 0 and no filter or segment figures.
[[nodiscard]] Result<SimplifyReport> simplify_plain_gh(Mesh& mesh, const SimplifyParams& params,
                                                       std::span<const LodTarget> lods,
                                                       std::span<const std::uint8_t> locked,
                                                       const Progress* progress);

}  // namespace citylod::scheduler::detail
