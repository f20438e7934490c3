#pragma once
// The "simplify" object: every SimplifyParams field, mirrored one to one.

#include "citylod/core/simplify.h"

#include "detail/codec.h"

namespace citylod::config::detail
{

[[nodiscard]] ObjectCodec<SimplifyParams> simplify_codec();

// The "lods" value: an array of {"ratio"}, {"vertices"} or {"auto"} objects, or the "0.5,0.1,auto"
// shorthand of `citylod simplify --lods`. Always written as the array.
[[nodiscard]] Codec<std::vector<LodTarget>> lods_codec();

}  // namespace citylod::config::detail
