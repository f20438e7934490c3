#pragma once
// exp(x) for the filter weights, inline so that the neighbour loop keeps its sums in registers
// (a call to libm's exp forces every live register to the stack), in a scalar and a two-lane form
// (GCC/Clang vector extensions, SSE2 on x86-64) that compute the same bits per lane. Pure
// arithmetic, so the results do not depend on the thread that computes them.
//
// exp(x) = 2^k exp(r) with k = round(x / ln 2) and |r| <= ln 2 / 2; exp(r) by its Taylor series up
// to r^6 (relative error below 2e-7: a weight needs far less). Inputs are clamped to [-700, 700];
// exp(-700) ~ 1e-304 is zero for a weight.

#include <bit>
#include <cstdint>

namespace citylod::detail
{

using Double2 = double __attribute__((vector_size(16)));
using Int2 = std::int64_t __attribute__((vector_size(16)));

namespace exp_constants
{
inline constexpr double kLog2e = 1.4426950408889634;
inline constexpr double kLn2High = 0.693147180369123816490;  // ln 2 split so that k * high is exact
inline constexpr double kLn2Low = 1.90821492927058770002e-10;
inline constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
inline constexpr double kMin = -700.0;
inline constexpr double kMax = 700.0;
}  // namespace exp_constants

template <class T>
[[nodiscard]] inline T exp_polynomial(T r)
{
    T p = r * (1.0 / 720.0) + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    return p * r + 1.0;
}

[[nodiscard]] inline double kernel_exp(double x)
{
    using namespace exp_constants;
    x = x < kMin ? kMin : (x > kMax ? kMax : x);
    const double shifted = x * kLog2e + kRound;  // k in the low mantissa bits
    const double kd = shifted - kRound;
    const double r = (x - kd * kLn2High) - kd * kLn2Low;
    const std::int64_t k =
        std::bit_cast<std::int64_t>(shifted) - std::bit_cast<std::int64_t>(kRound);
    return exp_polynomial(r) * std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
}

[[nodiscard]] inline Double2 kernel_exp(Double2 x)
{
    using namespace exp_constants;
    const Double2 low = {kMin, kMin};
    const Double2 high = {kMax, kMax};
    x = x < low ? low : x;
    x = x > high ? high : x;
    const Double2 round = {kRound, kRound};
    const Double2 shifted = x * kLog2e + round;
    const Double2 kd = shifted - round;
    const Double2 r = (x - kd * kLn2High) - kd * kLn2Low;
    const Int2 k = std::bit_cast<Int2>(shifted) - std::bit_cast<Int2>(round);
    return exp_polynomial(r) * std::bit_cast<Double2>((k + 1023) << 52);
}

}  // namespace citylod::detail
