#include "detail/discover.h"

#include <algorithm>
#include <cctype>
#include <map>

#include "citylod/core/io.h"

namespace citylod::tiler::detail
{
namespace
{

namespace fs = std::filesystem;

struct Candidate
{
    fs::path path;
    bool has_level = false;
    int level = 0;
};

bool is_mesh_file(const fs::directory_entry& entry)
{
    std::error_code ec;
    return entry.is_regular_file(ec) && format_from_path(entry.path()) != MeshFormat::unknown &&
           entry.path().filename().string().front() != '.';
}

std::vector<fs::directory_entry> sorted_entries(const fs::path& folder)
{
    std::vector<fs::directory_entry> entries;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    {
        entries.push_back(*it);
    }
    std::sort(entries.begin(), entries.end(),
              [](const auto& a, const auto& b) { return a.path() < b.path(); });
    return entries;
}

// Finest first: the file without a level suffix, then by decreasing level; the name breaks ties.
bool finer(const Candidate& a, const Candidate& b)
{
    if (a.has_level != b.has_level)
    {
        return !a.has_level;
    }
    if (a.level != b.level)
    {
        return a.level > b.level;
    }
    return a.path < b.path;
}

void add_parents(const fs::path& folder, std::vector<fs::path>& folders)
{
    fs::path current = folder;
    for (int depth = 0; depth < 3 && !current.empty(); ++depth)
    {
        folders.push_back(current);
        const fs::path parent = current.parent_path();
        if (parent == current)
        {
            break;
        }
        current = parent;
    }
}

}  // namespace

bool split_level_suffix(const std::string& stem, std::string& name, int& level)
{
    name = stem;
    const std::size_t mark = stem.rfind("_L");
    if (mark == std::string::npos || mark + 2 >= stem.size() || mark == 0)
    {
        return false;
    }
    int value = 0;
    for (std::size_t i = mark + 2; i < stem.size(); ++i)
    {
        if (std::isdigit(static_cast<unsigned char>(stem[i])) == 0 || value > 100000)
        {
            return false;
        }
        value = value * 10 + (stem[i] - '0');
    }
    name = stem.substr(0, mark);
    level = value;
    return true;
}

Result<DiscoveredInput> discover_input(const fs::path& input)
{
    DiscoveredInput found;
    std::error_code ec;
    const fs::path absolute = fs::absolute(input, ec).lexically_normal();
    if (!fs::exists(absolute, ec))
    {
        return Status::error(Errc::io_error, input.string() + ": no such file or folder");
    }
    if (fs::is_regular_file(absolute, ec))
    {
        if (format_from_path(absolute) == MeshFormat::unknown)
        {
            return Status::error(Errc::unknown_format,
                                 input.string() +
                                     ": not a mesh file (expected .obj, .ply, .off or .stl) nor a "
                                     "folder of tiles");
        }
        found.single_file = true;
        found.tiles.push_back(
            DiscoveredTile{absolute.stem().string(), absolute, std::vector<fs::path>{absolute}});
        add_parents(absolute.parent_path(), found.sidecar_folders);
        return found;
    }
    if (!fs::is_directory(absolute, ec))
    {
        return Status::error(Errc::io_error, input.string() + ": neither a file nor a folder");
    }
    const fs::path data = absolute / "Data";
    const fs::path tile_root = fs::is_directory(data, ec) ? data : absolute;

    std::map<std::string, std::vector<Candidate>> groups;
    for (const fs::directory_entry& entry : sorted_entries(tile_root))
    {
        if (is_mesh_file(entry))
        {
            Candidate candidate{entry.path(), false, 0};
            std::string name;
            candidate.has_level =
                split_level_suffix(entry.path().stem().string(), name, candidate.level);
            groups[name].push_back(candidate);
            continue;
        }
        if (!entry.is_directory(ec) || entry.path().filename().string().front() == '.')
        {
            continue;
        }
        const std::string folder_name = entry.path().filename().string();
        for (const fs::directory_entry& file : sorted_entries(entry.path()))
        {
            if (!is_mesh_file(file))
            {
                continue;
            }
            const std::string stem = file.path().stem().string();
            Candidate candidate{file.path(), false, 0};
            std::string name;
            candidate.has_level = split_level_suffix(stem, name, candidate.level);
            if (name == folder_name)
            {
                groups[folder_name].push_back(candidate);
            }
        }
    }
    if (groups.empty())
    {
        return Status::error(Errc::io_error,
                             input.string() +
                                 ": no mesh tiles found (looked for *.obj, *.ply, *.off, *.stl in "
                                 "the folder, its Data/ folder and their tile subfolders)");
    }
    for (auto& [name, candidates] : groups)
    {
        std::sort(candidates.begin(), candidates.end(), finer);
        DiscoveredTile tile;
        tile.name = name;
        tile.mesh_path = candidates.front().path;
        for (const Candidate& candidate : candidates)
        {
            tile.levels.push_back(candidate.path);
        }
        found.tiles.push_back(std::move(tile));
    }
    // A folder input looks in itself (and its Data/ folder); only a Data/ folder given directly
    // looks one level up, where ContextCapture keeps metadata.xml. Parents beyond the export are
    // never searched: an unrelated sidecar there must not georeference this city.
    if (tile_root != absolute)
    {
        found.sidecar_folders.push_back(tile_root);
    }
    found.sidecar_folders.push_back(absolute);
    if (absolute.filename() == "Data" && absolute.has_parent_path())
    {
        found.sidecar_folders.push_back(absolute.parent_path());
    }
    return found;
}

}  // namespace citylod::tiler::detail
