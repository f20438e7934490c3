#include "detail/output_guard.h"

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

bool entry_files_inside(const nlohmann::ordered_json& entry)
{
    for (const std::string& file : entry_files(entry))
    {
        const std::filesystem::path path(file);
        if (file.empty() || !path.is_relative() || path.has_root_name())
        {
            return false;
        }
        for (const auto& part : path)
        {
            if (part == "..")
            {
                return false;
            }
        }
    }
    return true;
}

}  // namespace citylod::scheduler::detail
