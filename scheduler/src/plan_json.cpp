// plan.json: writing and strict reading. A shard trusts nothing else, so every key is checked and
// an error names the JSON path.

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/scheduler/plan.h"

namespace citylod::scheduler
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

Status bad(const std::string& source, const std::string& pointer, const std::string& problem)
{
    return Status::error(Errc::parse_error, source + ": " + pointer + ": " + problem);
}

bool is_sha256(const OrderedJson& value)
{
    if (!value.is_string() || value.get<std::string>().size() != 64)
    {
        return false;
    }
    const std::string text = value.get<std::string>();
    return text.find_first_not_of("0123456789abcdef") == std::string::npos;
}

}  // namespace

std::string plan_to_json(const Plan& plan)
{
    OrderedJson document = OrderedJson::object();
    document["format"] = kPlanFormat;
    document["format_version"] = kPlanVersion;
    document["tool_version"] = plan.tool_version;
    document["hash"] = plan.hash;
    document["run_id"] = plan.run_id;
    document["shards"] = plan.shards;
    document["cost"] = "input faces";
    const std::vector<std::uint64_t> costs = plan.shard_costs();
    document["shard_costs"] = costs;
    OrderedJson buildings = OrderedJson::array();
    for (const PlanBuilding& building : plan.buildings)
    {
        buildings.push_back({{"id", building.id},
                             {"owner_tile", building.owner_tile},
                             {"cost", building.cost},
                             {"shard", building.shard}});
    }
    document["buildings"] = std::move(buildings);
    return document.dump(2) + "\n";
}

Result<Plan> parse_plan(std::string_view text, const std::string& source)
{
    const OrderedJson document = OrderedJson::parse(text, nullptr, false);
    if (document.is_discarded() || !document.is_object())
    {
        return Status::error(Errc::parse_error, source + ": not a JSON object");
    }
    if (document.value("format", "") != std::string(kPlanFormat))
    {
        return bad(source, "/format", std::string("must be \"") + kPlanFormat + "\"");
    }
    if (!document.contains("format_version") || document["format_version"] != kPlanVersion)
    {
        return bad(source, "/format_version", "must be " + std::to_string(kPlanVersion));
    }
    Plan plan;
    for (const char* key : {"tool_version", "hash", "run_id"})
    {
        if (!document.contains(key) || !document[key].is_string())
        {
            return bad(source, std::string("/") + key, "must be a string");
        }
    }
    if (!is_sha256(document["hash"]))
    {
        return bad(source, "/hash", "must be a SHA-256 in lower-case hex");
    }
    plan.tool_version = document["tool_version"].get<std::string>();
    plan.hash = document["hash"].get<std::string>();
    plan.run_id = document["run_id"].get<std::string>();
    if (!document.contains("shards") || !document["shards"].is_number_integer() ||
        document["shards"].get<long long>() < 1 || document["shards"].get<long long>() > kMaxShards)
    {
        return bad(source, "/shards",
                   "must be an integer in [1, " + std::to_string(kMaxShards) + "]");
    }
    plan.shards = document["shards"].get<int>();
    if (!document.contains("buildings") || !document["buildings"].is_array())
    {
        return bad(source, "/buildings", "must be an array");
    }
    const auto& buildings = document["buildings"];
    for (std::size_t i = 0; i < buildings.size(); ++i)
    {
        const std::string at = "/buildings/" + std::to_string(i);
        const auto& item = buildings[i];
        if (!item.is_object() || !item.contains("id") || !item["id"].is_string() ||
            !item.contains("owner_tile") || !item["owner_tile"].is_string())
        {
            return bad(source, at, "must have string \"id\" and \"owner_tile\"");
        }
        if (!item.contains("cost") || !item["cost"].is_number_unsigned())
        {
            return bad(source, at + "/cost", "must be a non-negative integer");
        }
        if (!item.contains("shard") || !item["shard"].is_number_integer() ||
            item["shard"].get<long long>() < 0 || item["shard"].get<long long>() >= plan.shards)
        {
            return bad(source, at + "/shard",
                       "must be an integer in [0, " + std::to_string(plan.shards) + ")");
        }
        PlanBuilding building;
        building.id = item["id"].get<std::string>();
        building.owner_tile = item["owner_tile"].get<std::string>();
        building.cost = item["cost"].get<std::uint64_t>();
        building.shard = item["shard"].get<int>();
        if (i > 0 && !(plan.buildings.back().id < building.id))
        {
            return bad(source, at + "/id", "buildings must be unique and sorted by id");
        }
        plan.buildings.push_back(std::move(building));
    }
    return plan;
}

Result<Plan> read_plan(const std::filesystem::path& file)
{
    std::error_code error;
    if (!std::filesystem::is_regular_file(file, error))
    {
        return Status::error(Errc::io_error,
                             file.string() + ": no plan (run `citylod plan` with the same config)");
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof())
    {
        return Status::error(Errc::io_error, file.string() + ": cannot read the plan");
    }
    return parse_plan(text.str(), file.string());
}

Status write_plan(const Plan& plan, const std::filesystem::path& file)
{
    std::error_code error;
    std::filesystem::create_directories(file.parent_path(), error);
    if (error)
    {
        return Status::error(
            Errc::io_error,
            file.parent_path().string() + ": cannot create the output folder: " + error.message());
    }
    return write_file_atomic(file, plan_to_json(plan));
}

}  // namespace citylod::scheduler
