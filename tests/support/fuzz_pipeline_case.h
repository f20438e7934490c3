#pragma once
// How fuzz/fuzz_pipeline.cpp reads its input, shared with the unit test that replays the inputs it
// once failed on: byte 0 chooses the format and the options, byte 1 the vertex target, the rest is
// the mesh file.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"

namespace citylod::testing
{

struct PipelineCase
{
    MeshFormat format = MeshFormat::obj;
    ReadOptions read;
    SimplifyParams simplify;
    std::string_view file;
};

//! Faces above which the fuzzer skips an input, so that each run stays in the millisecond range.
inline constexpr std::size_t kPipelineMaxFaces = 400;

//! False when \p bytes is too short to hold the two option bytes.
inline bool decode_pipeline_case(std::string_view bytes, PipelineCase& out)
{
    if (bytes.size() < 2)
    {
        return false;
    }
    const auto choice = static_cast<std::uint8_t>(bytes[0]);
    const auto target = static_cast<std::uint8_t>(bytes[1]);
    constexpr MeshFormat kFormats[] = {MeshFormat::obj, MeshFormat::ply, MeshFormat::off,
                                       MeshFormat::stl};
    out.format = kFormats[choice & 3U];
    out.read.weld_tolerance_m = (choice & 4U) != 0 ? 0.01 : 0.0;
    out.simplify = SimplifyParams{};
    out.simplify.run_filter = (choice & 8U) == 0;
    out.simplify.filter.iterations = 3;
    out.simplify.collapse.metric =
        (choice & 16U) != 0 ? QuadricMetric::garland_heckbert : QuadricMetric::hierarchical;
    out.simplify.collapse.lock_boundary = (choice & 32U) != 0;
    out.simplify.collapse.target_vertices = 4U + (target & 63U);
    out.file = bytes.substr(2);
    return true;
}

}  // namespace citylod::testing
