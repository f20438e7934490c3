#pragma once

namespace citylod::cli
{

//! Built with a sanitizer: its allocator ignores glibc's tunables, so there is nothing to restart
//! for.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitizedBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif
#else
inline constexpr bool kSanitizedBuild = false;
#endif

//! True when a restart would give the heap transparent huge pages: Linux with glibc, no sanitizer,
//! the kernel in madvise mode, CITYLOD_HUGE_PAGES is not 0 and GLIBC_TUNABLES does not already name
//! glibc.malloc.hugetlb (the user's choice, or this process is the restart).
[[nodiscard]] bool huge_pages_wanted();

//! When huge_pages_wanted(), starts this program again with the same arguments and environment
//! plus glibc.malloc.hugetlb=1 in GLIBC_TUNABLES (huge_pages.cpp says why); returns only when it
//! does not. Call it first thing in main, before any thread or open file exists.
void restart_with_huge_pages(char** argv);

}  // namespace citylod::cli
