#pragma once
// The files of a run's output folder, for byte-for-byte comparisons between runs.

#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace citylod::testing
{

inline nlohmann::json without_timing(nlohmann::json value)
{
    if (value.is_object())
    {
        value.erase("timing");
    }
    if (value.is_structured())
    {
        for (auto& child : value)
        {
            child = without_timing(child);
        }
    }
    return value;
}

//! Every regular file under \p folder by relative path, with its bytes. The journal (its order
//! and timings follow the run's history) and the run timings are no outputs and are left out;
//! the manifest is given without its "timing" members.
inline std::map<std::string, std::string> output_files(const std::filesystem::path& folder)
{
    std::map<std::string, std::string> files;
    for (const auto& item : std::filesystem::recursive_directory_iterator(folder))
    {
        const std::string name = std::filesystem::relative(item.path(), folder).string();
        if (!item.is_regular_file() || name.starts_with("journal") ||
            name == "report_files/timing.js")
        {
            continue;
        }
        std::string text = read_text(item.path());
        if (name == "manifest.json")
        {
            text = without_timing(nlohmann::json::parse(text)).dump(1);
        }
        files[name] = std::move(text);
    }
    return files;
}

//! The names of the files that differ or exist in one tree only, for a readable failure.
inline std::string differing_files(const std::map<std::string, std::string>& a,
                                   const std::map<std::string, std::string>& b)
{
    std::string names;
    for (const auto& [name, text] : a)
    {
        const auto found = b.find(name);
        if (found == b.end() || found->second != text)
        {
            names += " " + name;
        }
    }
    for (const auto& [name, text] : b)
    {
        names += a.count(name) == 0 ? " +" + name : std::string();
    }
    return names;
}

}  // namespace citylod::testing
