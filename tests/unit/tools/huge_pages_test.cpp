#include "huge_pages.h"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace
{

bool kernel_in_madvise_mode()
{
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(mode, line);
    return line.find("[madvise]") != std::string::npos;
}

bool sanitized_build()
{
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
    return true;
#else
    return false;
#endif
#else
    return false;
#endif
}

// The kernel's flags of the mapping that holds \p address ("hg": advised for huge pages).
std::string mapping_flags(const void* address)
{
    const auto target = reinterpret_cast<std::uintptr_t>(address);
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(smaps, line))
    {
        std::uintptr_t begin = 0;
        std::uintptr_t end = 0;
        char dash = 0;
        std::istringstream range(line);
        if (range >> std::hex >> begin >> dash >> end && dash == '-')
        {
            inside = begin <= target && target < end;
        }
        else if (inside && line.rfind("VmFlags:", 0) == 0)
        {
            return line;
        }
    }
    return {};
}

class HugePages : public ::testing::Test
{
protected:
    void SetUp() override
    {
        if (sanitized_build())
        {
            GTEST_SKIP() << "sanitizer builds keep the sanitizer's operator new";
        }
        unsetenv("CITYLOD_HUGE_PAGES");
        unsetenv("GLIBC_TUNABLES");
    }
};

TEST_F(HugePages, ALargeBlockIsAdvisedWhenTheKernelWaitsForAdvice)
{
    if (!kernel_in_madvise_mode())
    {
        GTEST_SKIP() << "transparent huge pages are not in madvise mode here";
    }
    ASSERT_TRUE(citylod::cli::advise_huge_pages());
    constexpr std::size_t kSize = std::size_t{64} << 20;
    const auto block = std::make_unique<char[]>(kSize);
    EXPECT_NE(mapping_flags(block.get() + kSize / 2).find(" hg"), std::string::npos)
        << mapping_flags(block.get() + kSize / 2);
}

TEST_F(HugePages, TheUserCanTurnTheAdviceOff)
{
    setenv("CITYLOD_HUGE_PAGES", "0", 1);
    EXPECT_FALSE(citylod::cli::advise_huge_pages());
    unsetenv("CITYLOD_HUGE_PAGES");
    // glibc's own switch, read at start-up, is the user's choice and takes over.
    setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1);
    EXPECT_FALSE(citylod::cli::advise_huge_pages());
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace
