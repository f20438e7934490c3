#pragma once
// Deterministic parallel loops of the filter: the index range is cut into fixed blocks whose
// boundaries do not depend on the number of threads, so per-block partial sums, reduced serially in
// block order, give the same bits on 1 or N threads.

#include <algorithm>
#include <cstddef>
#include <span>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace citylod::detail
{

inline constexpr std::size_t kFilterBlock = 2048;

[[nodiscard]] inline std::size_t block_count(std::size_t n)
{
    return (n + kFilterBlock - 1) / kFilterBlock;
}

// Calls fn(begin, end, block) for every fixed block of [0, n), in parallel.
template <class Fn>
void for_each_block(std::size_t n, const Fn& fn)
{
    const std::size_t blocks = block_count(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t b = r.begin(); b != r.end(); ++b)
                          {
                              fn(b * kFilterBlock, std::min(n, (b + 1) * kFilterBlock), b);
                          }
                      });
}

[[nodiscard]] inline double ordered_sum(std::span<const double> values)
{
    double sum = 0.0;
    for (const double v : values)
    {
        sum += v;
    }
    return sum;
}

}  // namespace citylod::detail
