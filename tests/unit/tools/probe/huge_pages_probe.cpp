// Runs as a program would: restart_with_huge_pages first, then reports what the process got: its
// GLIBC_TUNABLES and whether a fresh 64 MB malloc block is advised for huge pages ("hg" in the
// kernel's flags of its mapping). huge_pages_test.cpp starts it with different environments.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "huge_pages.h"

namespace
{

bool advised(const void* address)
{
    const auto target = reinterpret_cast<std::uintptr_t>(address);
    std::FILE* smaps = std::fopen("/proc/self/smaps", "r");
    if (smaps == nullptr)
    {
        return false;
    }
    char line[512];
    bool inside = false;
    bool found = false;
    while (std::fgets(line, sizeof line, smaps) != nullptr)
    {
        unsigned long begin = 0;
        unsigned long end = 0;
        const char* dash = std::strchr(line, '-');
        const char* space = std::strchr(line, ' ');
        if (dash != nullptr && space != nullptr && dash < space &&
            std::sscanf(line, "%lx-%lx", &begin, &end) == 2)
        {
            inside = begin <= target && target < end;
        }
        else if (inside && std::strncmp(line, "VmFlags:", 8) == 0)
        {
            found = std::strstr(line, " hg") != nullptr;
            break;
        }
    }
    std::fclose(smaps);
    return found;
}

}  // namespace

int main(int /*argc*/, char** argv)
{
    citylod::cli::restart_with_huge_pages(argv);
    constexpr std::size_t kSize = std::size_t{64} << 20;
    auto* block = static_cast<char*>(std::malloc(kSize));
    if (block == nullptr)
    {
        return 1;
    }
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    std::printf("tunables=%s\nadvised=%d\n", tunables != nullptr ? tunables : "",
                advised(block + kSize / 2) ? 1 : 0);
    std::free(block);
    return 0;
}
