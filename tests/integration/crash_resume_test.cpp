// `citylod run` killed with SIGKILL at the fault-injection points (CITYLOD_FAULT_KILL, see
// docs/reliability.md) while reading, simplifying and writing a building, then resumed: the final
// outputs and manifest must be those of an uninterrupted run, with nothing left behind.

#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_cities.h"
#include "cli_runner.h"
#include "output_tree.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::output_files;
using testing::quoted;
using testing::run_command;
using testing::TempDir;

std::size_t journal_lines(const std::filesystem::path& out)
{
    std::ifstream in(out / "journal.jsonl");
    std::size_t lines = 0;
    for (std::string line; std::getline(in, line);)
    {
        lines += line.empty() ? 0U : 1U;
    }
    return lines;
}

// The files the journal says are finished buildings' outputs.
std::set<std::string> journaled_files(const std::filesystem::path& out)
{
    std::set<std::string> files;
    std::ifstream in(out / "journal.jsonl");
    for (std::string line; std::getline(in, line);)
    {
        const json record = json::parse(line, nullptr, false);
        const json& entry = record.contains("entry") ? record["entry"] : record;
        for (const auto& lod : entry.value("lods", json::array()))
        {
            for (const auto& file : lod.value("files", json::array()))
            {
                files.insert(file.get<std::string>());
            }
        }
    }
    return files;
}

struct KillCase
{
    const char* point;
    int occurrence;
};

class CrashResume : public ::testing::TestWithParam<KillCase>
{
};

TEST_P(CrashResume, KilledRunResumesToTheBytesOfAnUninterruptedRun)
{
    const KillCase param = GetParam();
    TempDir dir;
    testing::write_mixed_houses(dir / "city.obj", 4, /*first_seed=*/11);
    const std::string common = " --threads 1" + std::string(testing::kQuickRunFlags) + " --input " +
                               quoted(dir / "city.obj");
    const auto clean = run_command("run --out " + quoted(dir / "clean") + common, dir);
    ASSERT_EQ(clean.exit_code, 0) << clean.err;

    // exec: the shell's status is then the one of citylod itself, so a signal death shows.
    const auto out = dir / "killed";
    const std::string fault = std::string(param.point) + ":" + std::to_string(param.occurrence);
    const std::string command = "exec env CITYLOD_FAULT_KILL=" + fault + " " + CITYLOD_EXE +
                                " run --out " + quoted(out) + common + " >/dev/null 2>&1";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFSIGNALED(status)) << fault << ": status " << status;
    EXPECT_EQ(WTERMSIG(status), SIGKILL) << fault;
    EXPECT_FALSE(std::filesystem::exists(out / "manifest.json")) << fault;

    // With one thread the buildings go one after the other: the kill lands in building n for
    // read and simplify, and after the n-th LOD file for write, before its journal entry.
    const std::size_t done = journal_lines(out);
    const std::set<std::string> owned = journaled_files(out);
    std::size_t unowned = 0;
    for (const auto& [name, text] : output_files(out))
    {
        unowned += name.starts_with("buildings/") && name.find("/lod") != std::string::npos &&
                           owned.count(name) == 0
                       ? 1U
                       : 0U;
    }
    if (std::string(param.point) != "write")
    {
        EXPECT_EQ(done, static_cast<std::size_t>(param.occurrence - 1)) << fault;
        EXPECT_EQ(unowned, 0U) << fault;
    }
    else
    {
        // The n-th LOD file is in place, and so are the earlier ones of its building, which no
        // journal entry owns yet.
        const json manifest = json::parse(testing::read_text(dir / "clean/manifest.json"));
        std::size_t per_building = 0;
        for (const auto& lod : manifest["buildings"][0]["lods"])
        {
            per_building += lod["files"].size();
        }
        ASSERT_GT(per_building, 1U);
        const auto before = static_cast<std::size_t>(param.occurrence - 1);
        EXPECT_EQ(done, before / per_building) << fault;
        EXPECT_EQ(unowned, before % per_building + 1) << fault;
    }

    const auto resumed = run_command("run --out " + quoted(out) + common, dir);
    ASSERT_EQ(resumed.exit_code, 0) << fault << ": " << resumed.err;
    if (done > 0)
    {
        EXPECT_NE(resumed.err.find("resuming: " + std::to_string(done) + " of 4"),
                  std::string::npos)
            << resumed.err;
    }
    const auto expected = output_files(dir / "clean");
    ASSERT_GT(expected.size(), 4U);
    EXPECT_EQ(testing::differing_files(expected, output_files(out)), "") << fault;
}

INSTANTIATE_TEST_SUITE_P(KillPoints, CrashResume,
                         ::testing::Values(KillCase{"read", 1}, KillCase{"read", 3},
                                           KillCase{"simplify", 1}, KillCase{"simplify", 4},
                                           KillCase{"write", 1}, KillCase{"write", 4}),
                         [](const ::testing::TestParamInfo<KillCase>& item) {
                             return std::string(item.param.point) + "_" +
                                    std::to_string(item.param.occurrence);
                         });

// A malformed value is named on stderr and the run is not killed, so a typo cannot pass for a
// reproduced crash that did not happen.
TEST(CrashResumeHook, MalformedValueIsReportedAndIgnored)
{
    TempDir dir;
    testing::write_mixed_houses(dir / "city.obj", 4, /*first_seed=*/11);
    const std::string command = "exec env CITYLOD_FAULT_KILL=render:0 " + std::string(CITYLOD_EXE) +
                                " run --out " + quoted(dir / "typo") + " --threads 1" +
                                testing::kQuickRunFlags + " --input " + quoted(dir / "city.obj") +
                                " >/dev/null 2>" + quoted(dir / "err.txt");
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << status;
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_NE(testing::read_text(dir / "err.txt").find("CITYLOD_FAULT_KILL ignored: 'render:0'"),
              std::string::npos)
        << testing::read_text(dir / "err.txt");
    EXPECT_TRUE(std::filesystem::exists(dir / "typo/manifest.json"));
}

}  // namespace
}  // namespace citylod
