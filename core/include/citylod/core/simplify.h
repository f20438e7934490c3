#pragma once
//! \file simplify.h
//! The three stages chained: filter -> segment -> collapse (Li & Nan 2021, Fig. 1), with an LOD
//! chain taken in the same collapse pass, so n LODs cost about one simplification.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/collapse.h"
#include "citylod/core/filter.h"
#include "citylod/core/segment.h"

namespace citylod
{

struct SimplifyParams
{
    bool run_filter =
        true;  //!< the paper's pipeline filters first; false is the `--no-filter` ablation
    FilterParams filter;
    SegmentParams segment;
    CollapseParams collapse;
};

//! One LOD of a chain: a fraction of the input vertices, a vertex count, or the paper's automatic
//! target (2 x planes).
struct LodTarget
{
    enum class Kind
    {
        ratio,
        vertices,
        automatic,
    };
    Kind kind = Kind::automatic;
    double value = 0.0;
};

//! Parses "0.5,0.1,auto" (ratios in (0,1), counts >= 1, or auto). \return false with \p error set.
[[nodiscard]] bool parse_lod_targets(std::string_view text, std::vector<LodTarget>& targets,
                                     std::string& error);

struct SimplifyReport
{
    std::size_t vertices_in = 0;
    std::size_t faces_in = 0;
    FilterReport filter;  //!< face_normals cleared to save memory
    std::size_t planes = 0;
    SegmentStats segment;
    CollapseReport collapse;
    double filter_seconds = 0.0;
    double segment_seconds = 0.0;
    double collapse_seconds = 0.0;
};

[[nodiscard]] Status validate(const SimplifyParams& params);

//! The segmentation parameters to use on a mesh that \p filtered smoothed: \p params with
//! position_noise_m set to FilterReport::rms_total_displacement_m when \p params leaves it at 0.
//! The filtered surface no longer shows the noise its planes were estimated from; what the filter
//! moved does, and a caller's own value wins. simplify() and every filter-then-segment caller use
//! it, so they regularize the same planes.
[[nodiscard]] SegmentParams segment_params_after_filter(SegmentParams params,
                                                        const FilterReport& filtered);

//! Filters, segments and simplifies \p mesh in place. With \p lods, collapse.lods holds one
//! snapshot per target (finest first) and the mesh ends at the coarsest of them (or at the collapse
//! target if coarser).
[[nodiscard]] Result<SimplifyReport> simplify(Mesh& mesh, const SimplifyParams& params = {},
                                              std::span<const LodTarget> lods = {},
                                              std::span<const std::uint8_t> locked_vertices = {},
                                              const Progress* progress = nullptr);

}  // namespace citylod
