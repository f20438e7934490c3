#include "detail/fault_injection.h"

#include <array>
#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdlib>
#include <string>

#include <spdlog/spdlog.h>

namespace citylod::scheduler::detail
{
namespace
{

constexpr std::array<std::string_view, 3> kPointNames{"read", "simplify", "write"};

// Read once: the variable is for a whole run, and getenv is not safe against concurrent setenv.
const std::optional<FaultKill>& configured()
{
    static const std::optional<FaultKill> fault = []() -> std::optional<FaultKill>
    {
        const char* value = std::getenv("CITYLOD_FAULT_KILL");
        if (value == nullptr || *value == '\0')
        {
            return std::nullopt;
        }
        std::string error;
        auto parsed = parse_fault_kill(value, &error);
        if (!parsed)
        {
            // A typo must not silently run to the end as if the crash had not been reproduced.
            spdlog::warn("CITYLOD_FAULT_KILL ignored: {}", error);
        }
        return parsed;
    }();
    return fault;
}

// The building CITYLOD_FAULT_FAIL names; empty when unset or malformed (warned once).
const std::string& segment_fault_id()
{
    static const std::string id = []() -> std::string
    {
        constexpr std::string_view kPrefix = "segment:";
        const char* value = std::getenv("CITYLOD_FAULT_FAIL");
        if (value == nullptr || *value == '\0')
        {
            return {};
        }
        const std::string_view text(value);
        if (text.substr(0, kPrefix.size()) != kPrefix || text.size() == kPrefix.size())
        {
            spdlog::warn("CITYLOD_FAULT_FAIL ignored: '{}' is not segment:<building id>", text);
            return {};
        }
        return std::string(text.substr(kPrefix.size()));
    }();
    return id;
}

}  // namespace

std::optional<FaultKill> parse_fault_kill(std::string_view text, std::string* error)
{
    const auto colon = text.find(':');
    const std::string_view name = text.substr(0, colon);
    FaultKill fault;
    bool known = false;
    for (std::size_t i = 0; i < kPointNames.size(); ++i)
    {
        if (name == kPointNames[i])
        {
            fault.point = static_cast<FaultPoint>(i);
            known = true;
        }
    }
    const std::string_view count =
        colon == std::string_view::npos ? std::string_view("1") : text.substr(colon + 1);
    const auto [end, parsed] =
        std::from_chars(count.data(), count.data() + count.size(), fault.occurrence);
    if (!known || parsed != std::errc() || end != count.data() + count.size() ||
        fault.occurrence < 1)
    {
        if (error != nullptr)
        {
            *error = "'" + std::string(text) + "' is not <read|simplify|write>[:<n >= 1>]";
        }
        return std::nullopt;
    }
    return fault;
}

void fault_point(FaultPoint point)
{
    static std::array<std::atomic<long>, kPointNames.size()> reached{};
    const auto& fault = configured();
    if (!fault || fault->point != point)
    {
        return;
    }
    if (reached[static_cast<std::size_t>(point)].fetch_add(1) + 1 == fault->occurrence)
    {
        std::raise(SIGKILL);
    }
}

bool segment_fault(std::string_view building_id)
{
    const std::string& id = segment_fault_id();
    return !id.empty() && id == building_id;
}

}  // namespace citylod::scheduler::detail
