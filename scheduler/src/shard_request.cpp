// Which shard this process is: `--shard I/N`, or `--shard auto` with the index from the job
// array's variable; N always from the plan.

#include <charconv>
#include <cstring>

#include "citylod/scheduler/shard.h"

namespace citylod::scheduler
{
namespace
{

// A non-negative decimal integer and nothing else (no sign, no spaces).
std::optional<int> parse_index(std::string_view text)
{
    if (text.empty() || text.find_first_not_of("0123456789") != std::string_view::npos)
    {
        return std::nullopt;
    }
    int value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size())
    {
        return std::nullopt;
    }
    return value;
}

}  // namespace

Result<ShardRequest> parse_shard_request(std::string_view text)
{
    ShardRequest request;
    if (text == "auto")
    {
        request.automatic = true;
        return request;
    }
    const std::string quoted = "--shard '" + one_line(std::string(text)) + "'";
    const std::size_t slash = text.find('/');
    if (slash == std::string_view::npos)
    {
        return Status::error(Errc::bad_params, quoted + ": expected I/N (e.g. 3/16) or auto");
    }
    const auto index = parse_index(text.substr(0, slash));
    const auto count = parse_index(text.substr(slash + 1));
    if (!index || !count)
    {
        return Status::error(Errc::bad_params,
                             quoted + ": I and N must be non-negative integers (I/N or auto)");
    }
    if (*count < 1 || *count > kMaxShards)
    {
        return Status::error(Errc::bad_params,
                             quoted + ": N must be in [1, " + std::to_string(kMaxShards) + "]");
    }
    if (*index >= *count)
    {
        return Status::error(Errc::bad_params,
                             quoted + ": the index must be in [0, " + std::to_string(*count) + ")");
    }
    request.index = *index;
    request.count = *count;
    return request;
}

Result<int> shard_index_from_environment(const EnvLookup& lookup)
{
    for (const char* name : kShardIndexVariables)
    {
        const char* value = lookup(name);
        if (value == nullptr || *value == '\0')
        {
            continue;
        }
        const auto index = parse_index(value);
        if (!index)
        {
            return Status::error(Errc::bad_params, std::string("--shard auto: ") + name + "='" +
                                                       one_line(value) +
                                                       "' is not a non-negative integer");
        }
        return *index;
    }
    return Status::error(Errc::bad_params,
                         "--shard auto: none of SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, "
                         "AWS_BATCH_JOB_ARRAY_INDEX is set (outside a job array use --shard I/N)");
}

Result<int> resolve_shard(const ShardRequest& request, const Plan& plan,
                          const std::string& plan_source, const EnvLookup& lookup)
{
    const std::string n = std::to_string(plan.shards);
    if (!request.automatic)
    {
        if (request.count != plan.shards)
        {
            return Status::error(Errc::bad_params, "--shard " + std::to_string(request.index) +
                                                       "/" + std::to_string(request.count) +
                                                       ": the plan " + plan_source + " has " + n +
                                                       " shards (use --shard I/" + n + " or auto)");
        }
        return request.index;
    }
    auto index = shard_index_from_environment(lookup);
    if (!index)
    {
        return index.status;
    }
    if (*index >= plan.shards)
    {
        return Status::error(Errc::bad_params, "--shard auto: index " + std::to_string(*index) +
                                                   " is not a shard of " + plan_source + " (" + n +
                                                   " shards: --array=0-" +
                                                   std::to_string(plan.shards - 1) + ")");
    }
    return *index;
}

std::string shard_record_name(int index, int shards)
{
    return "shards/" + std::to_string(index) + "-of-" + std::to_string(shards) + ".json";
}

std::string shard_journal_name(int index, int shards)
{
    return "journal-" + std::to_string(index) + "-of-" + std::to_string(shards) + ".jsonl";
}

std::string array_syntax(std::span<const int> indices)
{
    std::string text;
    for (std::size_t i = 0; i < indices.size();)
    {
        std::size_t end = i;
        while (end + 1 < indices.size() && indices[end + 1] == indices[end] + 1)
        {
            ++end;
        }
        if (!text.empty())
        {
            text += ',';
        }
        text += std::to_string(indices[i]);
        if (end > i)
        {
            text += '-' + std::to_string(indices[end]);
        }
        i = end + 1;
    }
    return text;
}

}  // namespace citylod::scheduler
