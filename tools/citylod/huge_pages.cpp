// The program's operator new and delete, so that large blocks are backed by transparent huge pages.
//
// Debian's kernel gives huge pages only to memory that asked for them (madvise mode), and glibc
// asks only when started with GLIBC_TUNABLES=glibc.malloc.hugetlb=1, which a process cannot set for
// itself once running. A mesh of a million faces lives in a few dozen arrays of tens of MB
// (OpenMesh properties, the filter's and the collapse's per-face state), touched once in random
// order and then walked incoherently: with 4 KB pages every first touch is a page fault and most
// walks miss the TLB. Advising the blocks of 4 MB and more cut the 1.4 M-face simplify by about a
// tenth (docs/benchmarks.md, "Whole process"). Small blocks are not advised: they would round RSS
// up.
//
// Sanitizer builds keep the sanitizer's own operators, which check every new against its delete.

#include "huge_pages.h"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CITYLOD_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define CITYLOD_SANITIZED 1
#endif
#endif

namespace
{

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kAdviseFrom = 2 * kHugePage;  // a smaller block may hold no whole huge page

std::atomic<bool> g_advise{false};

#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(CITYLOD_SANITIZED)

void advise(void* block, std::size_t size)
{
    // Only the huge pages wholly inside the block: its neighbours' pages are not this block's to
    // change, and madvise needs page-aligned bounds anyway.
    const auto begin = reinterpret_cast<std::uintptr_t>(block);
    const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t last = (begin + size) & ~(kHugePage - 1);
    if (last > first)
    {
        // Advice, nothing more: a refusal (an old kernel, THP compiled out) changes no result.
        (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    }
}

void* allocate(std::size_t size)
{
    for (;;)
    {
        if (void* block = std::malloc(size == 0 ? 1 : size); block != nullptr)
        {
            if (size >= kAdviseFrom && g_advise.load(std::memory_order_relaxed))
            {
                advise(block, size);
            }
            return block;
        }
        // As the standard operator new: the installed handler may free memory and let us retry.
        const std::new_handler handler = std::get_new_handler();
        if (handler == nullptr)
        {
            throw std::bad_alloc();
        }
        handler();
    }
}

#define CITYLOD_REPLACE_OPERATORS 1

#endif

}  // namespace

namespace citylod::cli
{

bool advise_huge_pages()
{
#if defined(CITYLOD_REPLACE_OPERATORS)
    // A user who set glibc's own switch gets glibc's behaviour, which also covers malloc.
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables != nullptr &&
        std::string(tunables).find("glibc.malloc.hugetlb") != std::string::npos)
    {
        return false;
    }
    if (const char* choice = std::getenv("CITYLOD_HUGE_PAGES");
        choice != nullptr && std::string(choice) == "0")
    {
        return false;
    }
    // "always [madvise] never": advice matters only in madvise mode; "always" needs none.
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(mode, line);
    const bool wanted = line.find("[madvise]") != std::string::npos;
    g_advise.store(wanted, std::memory_order_relaxed);
    return wanted;
#else
    return false;
#endif
}

}  // namespace citylod::cli

#if defined(CITYLOD_REPLACE_OPERATORS)

void* operator new(std::size_t size)
{
    return allocate(size);
}

void* operator new[](std::size_t size)
{
    return allocate(size);
}

void* operator new(std::size_t size, const std::nothrow_t& /*tag*/) noexcept
{
    try
    {
        return allocate(size);
    }
    catch (const std::bad_alloc&)
    {
        return nullptr;
    }
}

void* operator new[](std::size_t size, const std::nothrow_t& /*tag*/) noexcept
{
    try
    {
        return allocate(size);
    }
    catch (const std::bad_alloc&)
    {
        return nullptr;
    }
}

void operator delete(void* block) noexcept
{
    std::free(block);
}

void operator delete[](void* block) noexcept
{
    std::free(block);
}

void operator delete(void* block, std::size_t /*size*/) noexcept
{
    std::free(block);
}

void operator delete[](void* block, std::size_t /*size*/) noexcept
{
    std::free(block);
}

void operator delete(void* block, const std::nothrow_t& /*tag*/) noexcept
{
    std::free(block);
}

void operator delete[](void* block, const std::nothrow_t& /*tag*/) noexcept
{
    std::free(block);
}

#endif
