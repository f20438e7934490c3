#include "citylod/config/load.h"

#include <algorithm>
#include <optional>
#include <string>

#include "citylod/config/json_file.h"

#include "detail/run_config_codec.h"

namespace citylod::config
{
namespace
{

using detail::ConfigError;

// True when \p path is \p prefix or lies below it (whole pointer components).
bool pointer_within(std::string_view path, std::string_view prefix)
{
    return path.substr(0, prefix.size()) == prefix &&
           (path.size() == prefix.size() || path[prefix.size()] == '/');
}

}  // namespace

const char* to_string(SplitStrategy strategy)
{
    return strategy == SplitStrategy::footprints ? "footprints" : "components";
}

const char* to_string(OutputFormat format)
{
    switch (format)
    {
        case OutputFormat::obj:
            return "obj";
        case OutputFormat::ply:
            return "ply";
        case OutputFormat::glb:
            return "glb";
        case OutputFormat::cityjson:
            return "cityjson";
        case OutputFormat::cityjsonseq:
            return "cityjsonseq";
        case OutputFormat::tiles3d:
            return "3dtiles";
    }
    return "obj";
}

const char* extension(OutputFormat format)
{
    switch (format)
    {
        case OutputFormat::obj:
            return ".obj";
        case OutputFormat::ply:
            return ".ply";
        case OutputFormat::glb:
            return ".glb";
        default:
            return "";
    }
}

bool is_mesh_format(OutputFormat format)
{
    return format == OutputFormat::obj || format == OutputFormat::ply ||
           format == OutputFormat::glb;
}

std::filesystem::path RunConfig::resolve(const std::filesystem::path& path) const
{
    if (path.empty() || path.is_absolute() || base_dir.empty())
    {
        return path;
    }
    return (base_dir / path).lexically_normal();
}

Result<Override> parse_set_option(std::string_view text)
{
    const std::size_t equals = text.find('=');
    if (equals == std::string_view::npos || equals == 0 || text.front() != '/')
    {
        return Status::error(Errc::bad_params, "--set: expected /json/pointer=value, got '" +
                                                   std::string(text) + "'");
    }
    Override result;
    result.pointer = std::string(text.substr(0, equals));
    result.origin = "--set " + result.pointer;
    const std::string value(text.substr(equals + 1));
    // Plain words are strings, so `--set /split/strategy=footprints` needs no JSON quotes.
    result.value = nlohmann::json::parse(value, nullptr, false);
    if (result.value.is_discarded())
    {
        result.value = value;
    }
    return result;
}

namespace
{

// The first array index of \p pointer (RFC 6901) that lies past the end of its array in
// \p document, or nothing. nlohmann::json fills an array with nulls up to an index it is asked to
// set, and a number token under a missing or null value makes a new array: one
// `--set /lods/9999999999=1` would ask for gigabytes. Only an existing element or the one just
// after the last may be set.
std::optional<std::string> index_past_the_end(const nlohmann::json& document,
                                              const std::string& pointer)
{
    const nlohmann::json* node = &document;  // nullptr: not there yet, the set creates it
    for (std::size_t begin = 1; begin <= pointer.size();)
    {
        const std::size_t end = std::min(pointer.find('/', begin), pointer.size());
        const std::string token = pointer.substr(begin, end - begin);
        begin = end + 1;
        if (node != nullptr && node->is_object())
        {
            const auto found = node->find(token);
            node = found != node->end() ? &*found : nullptr;
            continue;
        }
        if (node != nullptr && !node->is_array() && !node->is_null())
        {
            return std::nullopt;  // nlohmann refuses to go through a number or a string
        }
        const bool number =
            !token.empty() &&
            std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (!number)
        {
            node = nullptr;  // under a null, a new object; in an array, refused by nlohmann
            continue;
        }
        const std::size_t size = node != nullptr && node->is_array() ? node->size() : 0;
        if (token.size() > 9 || std::stoul(token) > size)
        {
            return "index " + token + " is past the end of an array of " + std::to_string(size);
        }
        const std::size_t index = std::stoul(token);
        node = node != nullptr && index < size ? &(*node)[index] : nullptr;
    }
    return std::nullopt;
}

}  // namespace

Status apply_overrides(nlohmann::json& document, std::span<const Override> overrides)
{
    for (const Override& item : overrides)
    {
        if (const auto problem = index_past_the_end(document, item.pointer))
        {
            return Status::error(Errc::bad_params, item.origin + ": cannot set " + item.pointer +
                                                       " in the config: " + *problem);
        }
        try
        {
            const nlohmann::json::json_pointer pointer(item.pointer);
            document[pointer] = item.value;
        }
        catch (const nlohmann::json::exception& error)
        {
            return Status::error(Errc::bad_params,
                                 item.origin + ": cannot set " + item.pointer + " in the config");
        }
    }
    return Status::success();
}

Result<RunConfig> parse_run_config(const nlohmann::json& document, std::string_view source,
                                   const std::filesystem::path& base_dir,
                                   std::span<const Override> overrides)
{
    RunConfig config;
    try
    {
        nlohmann::json body = document;
        // Editors use "$schema" to find docs/config.schema.json; it is allowed at the root only.
        if (body.is_object() && body.contains("$schema"))
        {
            if (!body["$schema"].is_string())
            {
                throw ConfigError{"/$schema",
                                  "expected a string, got " + detail::type_name(body["$schema"])};
            }
            body.erase("$schema");
        }
        detail::run_config_codec().read(body, "", config);
    }
    catch (const ConfigError& error)
    {
        std::string blamed(source);
        // The last override wins in the document, so it is the one to blame.
        for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
        {
            if (pointer_within(error.path, it->pointer) || pointer_within(it->pointer, error.path))
            {
                blamed = it->origin;
                break;
            }
        }
        return Status::error(
            Errc::bad_params,
            blamed + ": " + (error.path.empty() ? "/" : error.path) + ": " + error.message);
    }
    config.base_dir = base_dir;
    return config;
}

Result<RunConfig> load_run_config(const std::filesystem::path& file,
                                  std::span<const Override> overrides)
{
    auto document = read_json_file(file);
    if (!document)
    {
        return document.status;
    }
    if (Status applied = apply_overrides(*document, overrides); !applied)
    {
        return applied;
    }
    std::filesystem::path base = file.parent_path();
    if (base.empty())
    {
        base = ".";
    }
    std::error_code ignored;
    const std::filesystem::path absolute = std::filesystem::absolute(base, ignored);
    return parse_run_config(*document, file.string(), absolute.empty() ? base : absolute,
                            overrides);
}

Result<RunConfig> config_from_overrides(std::span<const Override> overrides)
{
    nlohmann::json document = nlohmann::json::object();
    if (Status applied = apply_overrides(document, overrides); !applied)
    {
        return applied;
    }
    std::error_code ignored;
    return parse_run_config(document, "command line", std::filesystem::current_path(ignored),
                            overrides);
}

Status validate_for_run(const RunConfig& config)
{
    if (config.input.path.empty())
    {
        return Status::error(Errc::bad_params,
                             "/input/path: no input given (set it in the config or with --input)");
    }
    if (config.output.folder.empty())
    {
        return Status::error(
            Errc::bad_params,
            "/output/folder: no output folder (set it in the config or with --out)");
    }
    if (config.split.strategy == SplitStrategy::footprints && config.split.footprints.empty())
    {
        return Status::error(Errc::bad_params,
                             "/split/footprints: the footprints split needs a footprint file "
                             "(--footprints FILE)");
    }
    // The whole-run mesh is streamed from the tiles' meshes, read back from their obj or ply.
    if (config.output.city_mesh)
    {
        const auto& formats = config.output.formats;
        if (!config.output.tiles)
        {
            return Status::error(Errc::bad_params,
                                 "/output/city_mesh: needs the tile meshes (output.tiles true)");
        }
        if (std::find(formats.begin(), formats.end(), OutputFormat::obj) == formats.end() &&
            std::find(formats.begin(), formats.end(), OutputFormat::ply) == formats.end())
        {
            return Status::error(Errc::bad_params,
                                 "/output/city_mesh: needs obj or ply in output.formats");
        }
    }
    return Status::success();
}

nlohmann::ordered_json to_json(const RunConfig& config)
{
    return detail::run_config_codec().write(config, false);
}

std::string commented_defaults()
{
    nlohmann::ordered_json document = nlohmann::ordered_json::object();
    document["//"] =
        "citylod run configuration (docs/config.md). Keys starting with // are comments. Every "
        "value below is the default; delete what you do not change.";
    const nlohmann::ordered_json fields = detail::run_config_codec().write(RunConfig{}, true);
    for (const auto& [key, value] : fields.items())
    {
        document[key] = value;
    }
    return document.dump(2) + "\n";
}

}  // namespace citylod::config
