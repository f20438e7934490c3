// Transparent huge pages for the heap, through glibc's own switch.
//
// Debian's kernel gives huge pages only to memory that asks for them (madvise mode), and glibc's
// allocator asks only when the process starts with GLIBC_TUNABLES=glibc.malloc.hugetlb=1: it then
// advises every heap extension, thread arena and mapped block. A mesh of a million faces lives in a
// few dozen arrays of tens of MB, touched once and then walked incoherently; with 4 KB pages every
// first touch is a page fault (dear in a virtual machine) and most walks miss the TLB. On the
// 1.37 M-face block, `simplify` on 2 threads took 5-20% less time with the switch, depending on
// the host's load (docs/decisions/0004-huge-pages-restart.md).
//
// The switch is read once, at start-up, so the process starts itself again with it set. Advising
// the large blocks from a replaced operator new was tried first: it reached only part of the
// memory (not the thread arenas' heaps, where the parallel stages allocate, nor the heap's reuse)
// and gave about half the gain.

#include "huge_pages.h"

#include <cstdlib>
#include <fstream>
#include <string>

#if defined(__linux__)
#include <unistd.h>
#endif

namespace citylod::cli
{
namespace
{

constexpr const char* kTunable = "glibc.malloc.hugetlb";

}  // namespace

bool huge_pages_wanted()
{
#if defined(__linux__) && defined(__GLIBC__)
    if (kSanitizedBuild)
    {
        return false;
    }
    if (const char* choice = std::getenv("CITYLOD_HUGE_PAGES");
        choice != nullptr && std::string(choice) == "0")
    {
        return false;
    }
    // Set by the user (whatever the value), or by the start that led here.
    if (const char* tunables = std::getenv("GLIBC_TUNABLES");
        tunables != nullptr && std::string(tunables).find(kTunable) != std::string::npos)
    {
        return false;
    }
    // "always [madvise] never": with "always" every process has them already, with "never" none.
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(mode, line);
    return line.find("[madvise]") != std::string::npos;
#else
    return false;
#endif
}

void restart_with_huge_pages(char** argv)
{
#if defined(__linux__)
    if (!huge_pages_wanted())
    {
        return;
    }
    const char* previous = std::getenv("GLIBC_TUNABLES");
    const std::string saved = previous != nullptr ? previous : "";
    const std::string tunables =
        (saved.empty() ? std::string() : saved + ":") + std::string(kTunable) + "=1";
    if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0)
    {
        return;
    }
    execv("/proc/self/exe", argv);
    // Only reached when the start failed (no /proc, say): go on as started, without huge pages.
    if (previous != nullptr)
    {
        setenv("GLIBC_TUNABLES", saved.c_str(), 1);
    }
    else
    {
        unsetenv("GLIBC_TUNABLES");
    }
#else
    (void)argv;
#endif
}

}  // namespace citylod::cli
