#include "merge_jobs.h"

#include <filesystem>

#include <spdlog/spdlog.h>

#include "citylod/scheduler/job_merge.h"

#include "cli.h"
#include "cluster.h"

namespace citylod::cli
{
namespace
{

std::string joined(const std::vector<std::string>& names)
{
    std::string text;
    for (const std::string& name : names)
    {
        text += (text.empty() ? "" : ",") + name;
    }
    return text;
}

}  // namespace

int run_job_merge(const RunFlags& flags, const std::vector<std::string>& jobs)
{
    int exit_code = kExitOk;
    const auto inputs = open_cluster_inputs(flags, {.city = true}, &exit_code);
    if (!inputs)
    {
        return exit_code;
    }
    const std::vector<std::filesystem::path> folders(jobs.begin(), jobs.end());
    auto merged = scheduler::merge_jobs(inputs->config, *inputs->city, folders, tool_version());
    if (!merged)
    {
        return report_failure(merged.status);
    }
    if (merged->uncovered > 0)
    {
        spdlog::error("the jobs leave out {} buildings of tiles {} (first '{}'); nothing written",
                      merged->uncovered, joined(merged->uncovered_tiles), merged->first_uncovered);
        return kExitIncomplete;
    }
    const scheduler::MergeSummary& summary = merged->merged;
    spdlog::info("{} jobs merged: {} buildings, {} ok, {} failed, {} tiles reassembled",
                 jobs.size(), summary.buildings, summary.ok, summary.failed, summary.tiles);
    spdlog::info("manifest: {}", summary.manifest.string());
    return summary.failed == 0 ? kExitOk : kExitFailure;
}

}  // namespace citylod::cli
