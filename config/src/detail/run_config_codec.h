#pragma once
// The whole run configuration document.

#include "citylod/config/run_config.h"

#include "detail/codec.h"

namespace citylod::config::detail
{

[[nodiscard]] const ObjectCodec<RunConfig>& run_config_codec();

}  // namespace citylod::config::detail
