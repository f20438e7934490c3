#include "detail/output_names.h"

#include "detail/hash.h"

namespace citylod::scheduler::detail
{
namespace
{

bool safe_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
}

}  // namespace

std::string output_name(std::string_view id)
{
    // No leading dot (hidden files, "..") and no ".." anywhere, so that no name reads as a way out.
    bool safe = !id.empty() && id.size() <= 100 && id.front() != '.' &&
                id.find("..") == std::string_view::npos;
    for (char c : id)
    {
        safe = safe && safe_char(c);
    }
    if (safe)
    {
        return std::string(id);
    }
    std::string name;
    for (char c : id.substr(0, 80))
    {
        name += safe_char(c) && c != '.' ? c : '_';
    }
    return name + "-" + sha256_hex(id).substr(0, 12);
}

}  // namespace citylod::scheduler::detail
