#include "detail/plan_check.h"

namespace citylod::scheduler::detail
{
namespace
{

const char* const kReplan = " (run `citylod plan` again, then every shard)";

}  // namespace

Status check_plan_city(const Plan& plan, const std::string& plan_source, const tiler::City& city,
                       const std::string& tool_version)
{
    if (plan.tool_version != tool_version)
    {
        return Status::error(Errc::bad_params, plan_source + ": made by citylod " +
                                                   plan.tool_version + ", this is " + tool_version +
                                                   kReplan);
    }
    const auto& buildings = city.buildings();
    if (buildings.size() != plan.buildings.size())
    {
        return Status::error(Errc::bad_params, plan_source + ": lists " +
                                                   std::to_string(plan.buildings.size()) +
                                                   " buildings, the city has " +
                                                   std::to_string(buildings.size()) + kReplan);
    }
    for (std::size_t i = 0; i < buildings.size(); ++i)
    {
        if (buildings[i].id != plan.buildings[i].id)
        {
            return Status::error(Errc::bad_params, plan_source + ": /buildings/" +
                                                       std::to_string(i) + "/id: '" +
                                                       plan.buildings[i].id + "', the city has '" +
                                                       buildings[i].id + "'" + kReplan);
        }
    }
    return Status::success();
}

Status check_plan_hash(const Plan& plan, const std::string& plan_source, const std::string& run_id,
                       const config::RunConfig& config)
{
    const std::string hash = plan_hash(run_id, config);
    if (hash != plan.hash)
    {
        return Status::error(Errc::bad_params, plan_source + ": plan hash " +
                                                   plan.hash.substr(0, 12) +
                                                   " does not match this config and its inputs (" +
                                                   hash.substr(0, 12) + ")" + kReplan);
    }
    return Status::success();
}

}  // namespace citylod::scheduler::detail
