#include "huge_pages.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace
{

// Read here rather than taken from huge_pages_wanted(), so that a restart that wrongly never
// happens fails the tests instead of skipping them.
bool kernel_in_madvise_mode()
{
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(mode, line);
    return line.find("[madvise]") != std::string::npos;
}

// What the probe reports when started with \p environment (shell assignments) before its name.
std::string probe(const std::string& environment)
{
    const std::string command =
        "env -u GLIBC_TUNABLES -u CITYLOD_HUGE_PAGES " + environment + " " + CITYLOD_PROBE;
    std::FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr)
    {
        return "cannot start " + command;
    }
    std::string output;
    std::array<char, 256> buffer{};
    while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr)
    {
        output += buffer.data();
    }
    pclose(pipe);
    return output;
}

class HugePages : public ::testing::Test
{
protected:
    void SetUp() override
    {
        if (citylod::cli::kSanitizedBuild)
        {
            GTEST_SKIP() << "sanitizer builds have their own allocator: no restart";
        }
        if (!kernel_in_madvise_mode())
        {
            GTEST_SKIP() << "transparent huge pages are not in madvise mode here";
        }
    }
};

TEST_F(HugePages, TheRestartedProgramGetsAdvisedHeapBlocks)
{
    EXPECT_EQ(probe(""), "tunables=glibc.malloc.hugetlb=1\nadvised=1\n");
}

TEST_F(HugePages, TheUsersOtherTunablesAreKept)
{
    EXPECT_EQ(probe("GLIBC_TUNABLES=glibc.malloc.arena_max=2"),
              "tunables=glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1\nadvised=1\n");
}

TEST_F(HugePages, TheUserCanTurnThemOff)
{
    EXPECT_EQ(probe("CITYLOD_HUGE_PAGES=0"), "tunables=\nadvised=0\n");
    // glibc's own switch set by the user is the user's choice, whatever its value.
    EXPECT_EQ(probe("GLIBC_TUNABLES=glibc.malloc.hugetlb=0"),
              "tunables=glibc.malloc.hugetlb=0\nadvised=0\n");
}

}  // namespace
