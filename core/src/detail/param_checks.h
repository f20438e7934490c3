#pragma once

#include <cmath>

namespace citylod::detail
{

//! A tolerance or size a caller may set to zero but never to a negative or non-finite value.
[[nodiscard]] inline bool finite_non_negative(double value)
{
    return std::isfinite(value) && value >= 0.0;
}

}  // namespace citylod::detail
