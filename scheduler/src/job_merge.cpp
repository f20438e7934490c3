// `citylod merge --jobs`: per-tile and bbox jobs, each run into its own folder, merged into one
// folder. Everything is read and checked first (the jobs are of this run, disjoint, complete, with
// their files), so a refused merge writes nothing; the buildings' files are then placed and the
// rest is the shard merge's own end (write_merged_outputs), which makes a local run's bytes.

#include "citylod/scheduler/job_merge.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include "citylod/scheduler/manifest.h"

#include "detail/building_job.h"
#include "detail/identity_arena.h"
#include "detail/merge_output.h"
#include "detail/output_guard.h"
#include "detail/place_file.h"

namespace citylod::scheduler
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

struct Job
{
    std::filesystem::path folder;
    std::string manifest_name;  //!< folder/manifest.json, for messages
    std::string text;
    OrderedJson document;
};

// A manifest member as text; empty when missing or not a string (a hand-edited or foreign file
// must give a named refusal, not a JSON type error).
std::string string_member(const OrderedJson& document, const char* key)
{
    const auto found = document.find(key);
    return found != document.end() && found->is_string() ? found->get<std::string>()
                                                         : std::string();
}

// Whether \p a and \p b are one folder or one lies inside the other (a merge must not write into
// a job it reads, nor read a job from inside its own output). Compared as normalised absolute
// paths, so it also holds for folders not created yet.
bool nested(const std::filesystem::path& a, const std::filesystem::path& b)
{
    std::error_code error;
    const std::filesystem::path x = std::filesystem::weakly_canonical(a, error);
    const std::filesystem::path y = std::filesystem::weakly_canonical(b, error);
    const auto prefix = [](const std::filesystem::path& outer, const std::filesystem::path& inner)
    {
        auto o = outer.begin();
        auto i = inner.begin();
        for (; o != outer.end() && i != inner.end(); ++o, ++i)
        {
            if (*o != *i && !o->empty())
            {
                return false;
            }
        }
        return o == outer.end() || (std::next(o) == outer.end() && o->empty());
    };
    return prefix(x, y) || prefix(y, x);
}

Status job_error(const std::string& where, const std::string& what)
{
    return Status::error(Errc::bad_params, where + ": " + what);
}

Result<Job> read_job(const std::filesystem::path& folder)
{
    Job job;
    job.folder = folder;
    job.manifest_name = (folder / "manifest.json").string();
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error))
    {
        return job_error(folder.string(), "no such job folder");
    }
    if (!std::filesystem::is_regular_file(folder / "manifest.json", error))
    {
        return job_error(job.manifest_name, "missing (not a finished `citylod run`)");
    }
    std::ifstream in(folder / "manifest.json", std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (!in.good() && !in.eof())
    {
        return Status::error(Errc::io_error, job.manifest_name + ": cannot read");
    }
    job.text = bytes.str();
    job.document = OrderedJson::parse(job.text, nullptr, false);
    if (job.document.is_discarded() || !job.document.is_object() ||
        string_member(job.document, "format") != kManifestFormat ||
        !job.document.contains("buildings") || !job.document["buildings"].is_array())
    {
        return job_error(job.manifest_name, "not a citylod manifest");
    }
    return job;
}

// Why \p job is not a job of the run \p identity describes: the first JSON path where its run
// identity differs, or an empty string when it is one.
std::string identity_difference(const Job& job, const detail::RunIdentity& identity,
                                const std::string& tool_version)
{
    const OrderedJson& document = job.document;
    if (string_member(document, "tool_version") != tool_version)
    {
        return "made by citylod " + string_member(document, "tool_version") + ", this is " +
               tool_version + " (run the job again with this version)";
    }
    if (string_member(document, "run_id") == identity.run_id)
    {
        return {};
    }
    const std::pair<const char*, const OrderedJson*> parts[] = {
        {"parameters", &identity.parameters}, {"crs", &identity.crs}, {"inputs", &identity.inputs}};
    std::string where = "/run_id";
    for (const auto& [key, expected] : parts)
    {
        const OrderedJson found = document.contains(key) ? document[key] : OrderedJson();
        if (found != *expected)
        {
            const OrderedJson patch = OrderedJson::diff(*expected, found);
            where = "/" + std::string(key);
            for (const OrderedJson& operation : patch)
            {
                if (const auto path = operation.find("path");
                    path != operation.end() && path->is_string())
                {
                    where += path->get_ref<const std::string&>();
                }
                break;  // the first difference is the one named
            }
            break;
        }
    }
    return "not a job of this run: " + where +
           " differs from this config's (another config, other inputs or parameters)";
}

// Every file the entry names, relative to its job folder: the files a resumed run checks, and the
// kept input of a failed building.
std::vector<std::string> building_files(const OrderedJson& entry)
{
    std::vector<std::string> files = detail::entry_files(entry);
    if (entry.contains("failed_input") && entry["failed_input"].is_string())
    {
        files.push_back(entry["failed_input"].get<std::string>());
    }
    return files;
}

struct Placement
{
    std::filesystem::path from;
    std::string file;  //!< relative to both folders
};

}  // namespace

Result<JobMergeSummary> merge_jobs(const config::RunConfig& config, const tiler::City& city,
                                   std::span<const std::filesystem::path> job_dirs,
                                   const std::string& tool_version)
{
    const auto start = std::chrono::steady_clock::now();
    if (config.select.bbox || !config.select.tiles.empty())
    {
        return Status::error(Errc::bad_params,
                             "/select: the merge of jobs is the whole city; give it the jobs' "
                             "config without --tiles, --bbox or a select");
    }
    if (job_dirs.empty())
    {
        return Status::error(Errc::bad_params, "--jobs: no job folder given");
    }
    const std::filesystem::path out_dir = config.resolve(config.output.folder);
    std::vector<Job> jobs;
    for (const std::filesystem::path& folder : job_dirs)
    {
        if (nested(folder, out_dir))
        {
            return job_error(folder.string(),
                             "is, holds or lies inside the merge's output folder " +
                                 out_dir.string() + "; merge into another folder (--out)");
        }
        auto job = read_job(folder);
        if (!job)
        {
            return job.status;
        }
        jobs.push_back(std::move(*job));
    }

    tbb::task_arena arena;
    auto identity =
        detail::compute_identity_in_arena(arena, config, city, config.metrics, tool_version);
    if (!identity)
    {
        return identity.status;
    }
    std::set<std::string> city_ids;
    for (const tiler::BuildingRef& building : city.buildings())
    {
        city_ids.insert(building.id);
    }
    std::map<std::string, std::size_t> job_of;
    std::vector<Placement> placements;
    for (std::size_t j = 0; j < jobs.size(); ++j)
    {
        const Job& job = jobs[j];
        if (std::string why = identity_difference(job, *identity, tool_version); !why.empty())
        {
            return job_error(job.manifest_name, why);
        }
        const OrderedJson& entries = job.document["buildings"];
        for (std::size_t i = 0; i < entries.size(); ++i)
        {
            const OrderedJson& entry = entries[i];
            const std::string where = job.manifest_name + ": /buildings/" + std::to_string(i);
            if (!entry.is_object() || !entry.contains("id") || !entry["id"].is_string())
            {
                return job_error(where, "no building id");
            }
            const std::string id = entry["id"].get<std::string>();
            if (city_ids.count(id) == 0)
            {
                return job_error(where, "building '" + id + "' is not in this city");
            }
            const auto [other, added] = job_of.emplace(id, j);
            if (!added)
            {
                return Status::error(
                    Errc::bad_params,
                    "building '" + id + "' is in two jobs: " + jobs[other->second].folder.string() +
                        " and " + job.folder.string() + " (overlapping selections)");
            }
            for (const std::string& file : building_files(entry))
            {
                std::error_code error;
                if (!detail::stays_inside(file))
                {
                    return job_error(where, "names a file outside its folder: '" + file + "'");
                }
                if (!std::filesystem::is_regular_file(job.folder / file, error))
                {
                    return job_error(where, "building '" + id + "': " +
                                                (job.folder / file).string() + " is missing");
                }
                placements.push_back({job.folder / file, file});
            }
        }
    }

    JobMergeSummary summary;
    std::set<std::string> uncovered_tiles;
    for (const tiler::BuildingRef& building : city.buildings())
    {
        if (job_of.count(building.id) == 0)
        {
            summary.first_uncovered =
                summary.uncovered == 0 ? building.id : summary.first_uncovered;
            ++summary.uncovered;
            uncovered_tiles.insert(building.owner_tile);
        }
    }
    if (summary.uncovered > 0)
    {
        summary.uncovered_tiles.assign(uncovered_tiles.begin(), uncovered_tiles.end());
        return summary;
    }

    // The manifests are united before the first write: a refusal leaves no half-merged folder.
    std::vector<std::string> texts;
    std::vector<std::string> names;
    for (Job& job : jobs)
    {
        texts.push_back(std::move(job.text));
        names.push_back(job.manifest_name);
    }
    auto united = merge_manifests(texts, names);
    if (!united)
    {
        return united.status;
    }
    OrderedJson united_document = OrderedJson::parse(*united, nullptr, false);
    if (united_document.is_discarded())
    {
        return Status::error(Errc::parse_error, "--jobs: the united manifest does not parse");
    }

    std::error_code created;
    std::filesystem::create_directories(out_dir, created);
    std::error_code probed;
    if (created || !std::filesystem::is_directory(out_dir, probed))
    {
        return Status::error(Errc::io_error,
                             out_dir.string() + ": cannot create the output folder" +
                                 (created ? ": " + created.message() : std::string()));
    }
    if (Status guarded = detail::check_output_folder(out_dir); !guarded)
    {
        return guarded;
    }
    for (const Placement& placement : placements)
    {
        if (Status placed = detail::place_file(placement.from, out_dir / placement.file); !placed)
        {
            return placed;
        }
    }
    auto merged = detail::write_merged_outputs(config, city, arena, out_dir,
                                               std::move(united_document), start);
    if (!merged)
    {
        return merged.status;
    }
    summary.merged = std::move(*merged);
    return summary;
}

}  // namespace citylod::scheduler
