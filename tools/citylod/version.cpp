#include "citylod_git_version.h"
#include "cluster.h"

namespace citylod::cli
{

// Alone in its file: the commit hash changes with every commit and edit, and only this file is
// compiled with it (cmake/GitVersion.cmake).
std::string tool_version()
{
    return std::string(CITYLOD_VERSION) + " (" + CITYLOD_GIT_HASH + ")";
}

}  // namespace citylod::cli
