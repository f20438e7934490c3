#include "allocator.h"

#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace citylod::cli
{

void tune_allocator()
{
#if defined(__GLIBC__)
    constexpr int kMmapThreshold = 256 << 20;  // blocks below this come from the reused heap
    constexpr int kTrimThreshold = 1 << 30;    // free heap top kept for the next building
    constexpr int kTopPad = 64 << 20;          // heap grows in steps, not page by page
    if (std::getenv("MALLOC_MMAP_THRESHOLD_") == nullptr)
    {
        mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
    }
    if (std::getenv("MALLOC_TRIM_THRESHOLD_") == nullptr)
    {
        mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
    }
    if (std::getenv("MALLOC_TOP_PAD_") == nullptr)
    {
        mallopt(M_TOP_PAD, kTopPad);
    }
#endif
}

}  // namespace citylod::cli
