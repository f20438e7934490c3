#include "detail/output_guard.h"

#include <algorithm>
#include <string>
#include <vector>

#include "detail/building_job.h"

namespace citylod::scheduler::detail
{

Status check_output_folder(const std::filesystem::path& out_dir)
{
    std::error_code error;
    // The default options do not follow links into other folders, so the walk stays inside.
    std::filesystem::recursive_directory_iterator walk(out_dir, error);
    for (const std::filesystem::recursive_directory_iterator end; !error && walk != end;
         walk.increment(error))
    {
        std::error_code ignored;
        if (walk->is_symlink(ignored))
        {
            const auto target = std::filesystem::read_symlink(walk->path(), ignored);
            return Status::error(Errc::bad_params,
                                 walk->path().string() + ": a symbolic link (to " +
                                     target.string() +
                                     ") inside the output folder; citylod writes only to real "
                                     "folders there, remove the link");
        }
    }
    if (error)
    {
        return Status::error(
            Errc::io_error,
            out_dir.string() + ": cannot list the output folder: " + error.message());
    }
    return {};
}

bool stays_inside(const std::string& file)
{
    const std::filesystem::path path(file);
    return !file.empty() && path.is_relative() && !path.has_root_name() &&
           std::none_of(path.begin(), path.end(), [](const auto& part) { return part == ".."; });
}

bool entry_files_inside(const nlohmann::ordered_json& entry)
{
    const std::vector<std::string> files = entry_files(entry);
    return std::all_of(files.begin(), files.end(), stays_inside);
}

}  // namespace citylod::scheduler::detail
