// One shard of a cluster run: the plan checked, then the ordinary city run over the shard's
// buildings, with the shard's own journal and its record as the manifest written last.

#include <memory>
#include <vector>

#include "citylod/scheduler/shard.h"

#include "detail/plan_check.h"

namespace citylod::scheduler
{

Result<RunSummary> run_shard(const config::RunConfig& config, const tiler::City& city,
                             const Plan& plan, int index, const std::string& plan_source,
                             RunContext context)
{
    if (index < 0 || index >= plan.shards)
    {
        return Status::error(Errc::bad_params, plan_source + ": no shard " + std::to_string(index) +
                                                   " among " + std::to_string(plan.shards));
    }
    if (Status status = detail::check_plan_city(plan, plan_source, city, context.tool_version);
        !status)
    {
        return status;
    }
    auto mine = std::make_shared<std::vector<char>>(plan.buildings.size(), 0);
    for (std::size_t i = 0; i < plan.buildings.size(); ++i)
    {
        (*mine)[i] = plan.buildings[i].shard == index ? 1 : 0;
    }
    context.only = [mine](std::size_t building) { return (*mine)[building] != 0; };
    context.journal_name = shard_journal_name(index, plan.shards);
    context.manifest_name = shard_record_name(index, plan.shards);
    context.reassemble_tiles = false;
    context.check_run_id = [&](const std::string& run_id)
    {
        if (Status status = detail::check_plan_hash(plan, plan_source, run_id, config); !status)
        {
            return status;
        }
        // Only now, with the plan accepted: the record's folder.
        std::error_code error;
        const auto folder = config.resolve(config.output.folder) / "shards";
        std::filesystem::create_directories(folder, error);
        if (error)
        {
            return Status::error(Errc::io_error,
                                 folder.string() + ": cannot create: " + error.message());
        }
        return Status::success();
    };
    return run_city(config, city, context);
}

}  // namespace citylod::scheduler
