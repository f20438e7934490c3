#pragma once
// The npm packages some tests run under node (the Khronos glTF Validator, the reference meshopt
// decoder): kept outside the source tree and installed by the project's scripts when missing.

#include <cstdlib>
#include <filesystem>
#include <string>

namespace citylod::testing
{

//! The folder holding node_modules/\p package: $\p env_var, else
//! ${XDG_CACHE_HOME:-$HOME/.cache}/citylod/\p package, the folder rule of the install scripts.
//! When the package is missing there, runs scripts/\p script for that folder (its output is
//! dropped: the scripts say nothing a test could act on).
//! \return the folder, or empty when the package is still missing (no node or npm, no network).
inline std::filesystem::path npm_package_dir(const std::string& package, const char* env_var,
                                             const std::string& script)
{
    std::filesystem::path dir;
    if (const char* given = std::getenv(env_var))
    {
        dir = given;
    }
    else
    {
        const char* cache = std::getenv("XDG_CACHE_HOME");
        const char* home = std::getenv("HOME");
        dir =
            (cache != nullptr ? std::filesystem::path(cache)
                              : std::filesystem::path(home != nullptr ? home : "/tmp") / ".cache") /
            "citylod" / package;
    }
    const auto manifest = dir / "node_modules" / package / "package.json";
    if (!std::filesystem::exists(manifest))
    {
        const auto installer = std::filesystem::path(CITYLOD_SOURCE_DIR) / "scripts" / script;
        const std::string command = std::string(env_var) + "='" + dir.string() + "' '" +
                                    installer.string() + "' >/dev/null 2>&1";
        [[maybe_unused]] const int status = std::system(command.c_str());
    }
    return std::filesystem::exists(manifest) ? dir : std::filesystem::path();
}

}  // namespace citylod::testing
