// The run-configuration parser (config/load.h) on arbitrary bytes. An input starting with '/' holds
// a `--set POINTER=VALUE` override on its first line and the JSON document after it; any other
// input is the document alone. On success the complete document (to_json) must parse back to
// itself.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "citylod/config/load.h"

#include "invariants.h"

namespace
{

constexpr std::string_view kSource = "fuzz-config.json";

void check_one_line(const citylod::Status& status)
{
    if (status.ok())
    {
        citylod::fuzz::violated("a failed result carries Errc::ok");
    }
    if (status.detail.find('\n') != std::string::npos)
    {
        citylod::fuzz::violated("error message spans several lines: " + status.detail);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace citylod;
    std::string_view bytes(reinterpret_cast<const char*>(data), size);
    std::vector<config::Override> overrides;
    if (bytes.starts_with('/'))
    {
        const std::size_t end = std::min(bytes.find('\n'), bytes.size());
        auto parsed = config::parse_set_option(bytes.substr(0, end));
        bytes.remove_prefix(std::min(end + 1, bytes.size()));
        if (!parsed.ok())
        {
            check_one_line(parsed.status);
            return 0;
        }
        overrides.push_back(std::move(*parsed));
    }
    nlohmann::json document = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
    if (document.is_discarded())
    {
        return 0;
    }
    if (Status applied = config::apply_overrides(document, overrides); !applied)
    {
        check_one_line(applied);
        return 0;
    }
    auto parsed = config::parse_run_config(document, kSource, "/fuzz-base", overrides);
    if (!parsed.ok())
    {
        check_one_line(parsed.status);
        const bool names_source = parsed.status.detail.rfind(std::string(kSource) + ": ", 0) == 0;
        const bool names_flag = parsed.status.detail.rfind("--set ", 0) == 0;
        if (!names_source && !names_flag)
        {
            fuzz::violated("error names neither the file nor the flag: " + parsed.status.detail);
        }
        return 0;
    }
    const nlohmann::ordered_json complete = config::to_json(*parsed);
    auto again =
        config::parse_run_config(nlohmann::json::parse(complete.dump()), kSource, "/fuzz-base");
    if (!again.ok())
    {
        fuzz::violated("the complete document of a valid config does not parse: " +
                       again.status.detail);
    }
    if (config::to_json(*again) != complete)
    {
        fuzz::violated("the complete document does not parse back to the same config");
    }
    return 0;
}
