#include "cluster.h"

#include <utility>

#include <spdlog/spdlog.h>

#include "citylod/scheduler/run.h"

#include "cli.h"

namespace citylod::cli
{

Result<scheduler::Plan> load_plan(const config::RunConfig& config, std::string* source)
{
    const auto file = scheduler::plan_file(config);
    *source = file.string();
    return scheduler::read_plan(file);
}

std::optional<ClusterInputs> open_cluster_inputs(const RunFlags& flags, const ClusterNeeds& needs,
                                                 int* exit_code)
{
    *exit_code = kExitUsage;
    auto config = flags.load_or_log(/*for_run=*/needs.city);
    if (!config)
    {
        return std::nullopt;
    }
    *exit_code = kExitFailure;
    ClusterInputs inputs;
    inputs.config = std::move(*config);
    if (needs.plan)
    {
        auto plan = load_plan(inputs.config, &inputs.plan_source);
        if (!plan)
        {
            report_failure(plan.status);
            return std::nullopt;
        }
        inputs.plan = std::move(*plan);
    }
    if (needs.city)
    {
        auto city = scheduler::open_city(inputs.config);
        if (!city)
        {
            report_failure(city.status);
            return std::nullopt;
        }
        inputs.city = std::move(*city);
    }
    *exit_code = kExitOk;
    return inputs;
}

}  // namespace citylod::cli
