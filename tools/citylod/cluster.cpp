#include "cluster.h"

#include <chrono>

#include <spdlog/spdlog.h>

#include "citylod/scheduler/run.h"

namespace citylod::cli
{

Result<std::shared_ptr<const tiler::City>> open_city(const config::RunConfig& config)
{
    const auto start = std::chrono::steady_clock::now();
    auto city = tiler::City::open(scheduler::city_input_spec(config));
    if (!city)
    {
        return city.status;
    }
    for (const std::string& warning : (*city)->warnings())
    {
        spdlog::warn("{}", warning);
    }
    spdlog::info("{}: {} tiles, {} buildings ({:.1f} s to index)",
                 config.resolve(config.input.path).string(), (*city)->tiles().size(),
                 (*city)->buildings().size(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return city;
}

Result<scheduler::Plan> load_plan(const config::RunConfig& config, std::string* source)
{
    const auto file = scheduler::plan_file(config);
    *source = file.string();
    return scheduler::read_plan(file);
}

}  // namespace citylod::cli
