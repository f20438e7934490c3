#include "detail/codec.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace citylod::config::detail
{
namespace
{

std::size_t edit_distance(std::string_view a, std::string_view b)
{
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
    {
        row[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i)
    {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
        {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

// JSON integers arrive as signed, unsigned or (for 1e3-style input) floating-point numbers.
bool integral_value(const Json& value, double& out)
{
    if (!value.is_number())
    {
        return false;
    }
    out = value.get<double>();
    return std::isfinite(out) && out == std::floor(out);
}

}  // namespace

void fail(const std::string& path, std::string message)
{
    throw ConfigError{path, std::move(message)};
}

std::string child_path(const std::string& path, std::string_view key)
{
    std::string escaped;
    for (char c : key)
    {
        if (c == '~')
        {
            escaped += "~0";
        }
        else if (c == '/')
        {
            escaped += "~1";
        }
        else
        {
            escaped += c;
        }
    }
    return path + "/" + escaped;
}

std::string child_path(const std::string& path, std::size_t index)
{
    return path + "/" + std::to_string(index);
}

std::string type_name(const Json& value)
{
    switch (value.type())
    {
        case Json::value_t::null:
            return "null";
        case Json::value_t::boolean:
            return "a boolean";
        case Json::value_t::number_integer:
        case Json::value_t::number_unsigned:
        case Json::value_t::number_float:
            return "a number";
        case Json::value_t::string:
            return "a string";
        case Json::value_t::array:
            return "an array";
        case Json::value_t::object:
            return "an object";
        default:
            return "an unsupported value";
    }
}

bool is_comment_key(std::string_view key)
{
    return key.substr(0, 2) == "//";
}

std::string suggestion(std::string_view key, const std::vector<std::string>& candidates)
{
    // Typos of long keys are often three edits away ("vertex" for "vertices").
    std::size_t best = key.size() >= 6 ? 4 : 3;
    std::string name;
    for (const std::string& candidate : candidates)
    {
        const std::size_t distance = edit_distance(key, candidate);
        if (distance < best)
        {
            best = distance;
            name = candidate;
        }
    }
    return name.empty() ? std::string() : "; did you mean '" + name + "'?";
}

Codec<bool> boolean()
{
    return {[](const Json& value, const std::string& path)
            {
                if (!value.is_boolean())
                {
                    fail(path, "expected true or false, got " + type_name(value));
                }
                return value.get<bool>();
            },
            [](const bool& value, bool) { return OrderedJson(value); }};
}

Codec<int> integer(Check<int> check)
{
    return {[check](const Json& value, const std::string& path)
            {
                double number = 0.0;
                if (!integral_value(value, number))
                {
                    fail(path, "expected an integer, got " +
                                   (value.is_number() ? "a fractional number" : type_name(value)));
                }
                if (number < std::numeric_limits<int>::min() ||
                    number > std::numeric_limits<int>::max())
                {
                    fail(path, "integer out of range");
                }
                const int result = static_cast<int>(number);
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [](const int& value, bool) { return OrderedJson(value); }};
}

Codec<std::size_t> count(Check<std::size_t> check)
{
    return {[check](const Json& value, const std::string& path)
            {
                double number = 0.0;
                if (!integral_value(value, number))
                {
                    fail(path, "expected an integer, got " +
                                   (value.is_number() ? "a fractional number" : type_name(value)));
                }
                // 2^53: beyond it doubles skip integers; no count in a mesh gets near it.
                if (number < 0.0 || number > 9007199254740992.0)
                {
                    fail(path, "must be an integer >= 0");
                }
                const auto result = static_cast<std::size_t>(number);
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [](const std::size_t& value, bool) { return OrderedJson(value); }};
}

Codec<double> number(Check<double> check)
{
    return {[check](const Json& value, const std::string& path)
            {
                if (!value.is_number())
                {
                    fail(path, "expected a number, got " + type_name(value));
                }
                const double result = value.get<double>();
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [](const double& value, bool) { return OrderedJson(value); }};
}

Codec<std::string> text(Check<std::string> check)
{
    return {[check](const Json& value, const std::string& path)
            {
                if (!value.is_string())
                {
                    fail(path, "expected a string, got " + type_name(value));
                }
                std::string result = value.get<std::string>();
                if (check)
                {
                    if (std::string problem = check(result); !problem.empty())
                    {
                        fail(path, problem);
                    }
                }
                return result;
            },
            [](const std::string& value, bool) { return OrderedJson(value); }};
}

}  // namespace citylod::config::detail
