#pragma once
// The per-building files the city outputs are rebuilt from (surfaces.json, input_view.json): one
// JSON object each, tagged with its format, read back with errors naming the file and JSON path.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "citylod/core/status.h"

namespace citylod::scheduler::detail
{

//! "<file>: <JSON pointer>: <what>", a parse error.
[[nodiscard]] inline Status format_error(const std::filesystem::path& path,
                                         const std::string& where, const std::string& what)
{
    return Status::error(Errc::parse_error, path.string() + ": " + where + ": " + what);
}

//! The JSON object in \p path whose "format" member is \p format.
template <class JsonT>
[[nodiscard]] Result<JsonT> read_format_file(const std::filesystem::path& path, const char* format)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, path.string() + ": cannot open");
    }
    std::stringstream text;
    text << in.rdbuf();
    JsonT document = JsonT::parse(text.str(), nullptr, false);
    if (document.is_discarded() || !document.is_object())
    {
        return format_error(path, "/", "not a JSON object");
    }
    const auto tag = document.find("format");
    if (tag == document.end() || !tag->is_string() || *tag != format)
    {
        return format_error(path, "/format", std::string("not \"") + format + "\"");
    }
    return document;
}

}  // namespace citylod::scheduler::detail
