#include "citylod/scheduler/threads.h"

#include <cstdlib>

#include <gtest/gtest.h>

namespace citylod::scheduler
{
namespace
{

// Sets or clears SLURM_CPUS_PER_TASK for one test and restores it afterwards.
class SlurmCpus
{
public:
    explicit SlurmCpus(const char* value)
    {
        if (const char* old = std::getenv("SLURM_CPUS_PER_TASK"))
        {
            saved_ = old;
            had_ = true;
        }
        if (value)
        {
            setenv("SLURM_CPUS_PER_TASK", value, 1);
        }
        else
        {
            unsetenv("SLURM_CPUS_PER_TASK");
        }
    }
    ~SlurmCpus()
    {
        if (had_)
        {
            setenv("SLURM_CPUS_PER_TASK", saved_.c_str(), 1);
        }
        else
        {
            unsetenv("SLURM_CPUS_PER_TASK");
        }
    }
    SlurmCpus(const SlurmCpus&) = delete;
    SlurmCpus& operator=(const SlurmCpus&) = delete;

private:
    std::string saved_;
    bool had_ = false;
};

TEST(Threads, ExplicitRequestWins)
{
    SlurmCpus env("3");
    EXPECT_EQ(resolve_thread_count(5), 5);
}

TEST(Threads, SlurmAllocationIsTheDefault)
{
    SlurmCpus env("3");
    EXPECT_EQ(resolve_thread_count(std::nullopt), 3);
}

TEST(Threads, WithoutSlurmAllCores)
{
    SlurmCpus env(nullptr);
    const auto count = resolve_thread_count(std::nullopt);
    ASSERT_TRUE(count.has_value());
    EXPECT_GE(*count, 1);
}

TEST(Threads, InvalidValuesAreRefusedWithAReason)
{
    std::string error;
    EXPECT_FALSE(resolve_thread_count(0, &error).has_value());
    EXPECT_NE(error.find("--threads"), std::string::npos);
    SlurmCpus env("two");
    EXPECT_FALSE(resolve_thread_count(std::nullopt, &error).has_value());
    EXPECT_NE(error.find("SLURM_CPUS_PER_TASK"), std::string::npos);
}

}  // namespace
}  // namespace citylod::scheduler
