#include "citylod/core/simplify.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>

namespace citylod
{
namespace
{

double seconds_since(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool parse_lod_targets(std::string_view text, std::vector<LodTarget>& targets, std::string& error)
{
    targets.clear();
    std::size_t start = 0;
    while (start <= text.size())
    {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string_view item = text.substr(start, comma - start);
        if (item == "auto")
        {
            targets.push_back({LodTarget::Kind::automatic, 0.0});
        }
        else
        {
            double value = 0.0;
            const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
            if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() ||
                !std::isfinite(value) || value <= 0.0)
            {
                error = "LOD '" + std::string(item) +
                        "' is neither a ratio in (0,1), a vertex count nor 'auto'";
                return false;
            }
            if (value < 1.0)
            {
                targets.push_back({LodTarget::Kind::ratio, value});
            }
            else if (value == std::floor(value))
            {
                targets.push_back({LodTarget::Kind::vertices, value});
            }
            else
            {
                error = "LOD '" + std::string(item) + "': a vertex count must be a whole number";
                return false;
            }
        }
        start = comma + 1;
    }
    if (targets.empty())
    {
        error = "no LOD given";
        return false;
    }
    return true;
}

Status validate(const SimplifyParams& params)
{
    if (params.run_filter)
    {
        if (Status status = validate(params.filter); !status)
        {
            return status;
        }
    }
    if (Status status = validate(params.segment); !status)
    {
        return status;
    }
    return validate(params.collapse);
}

SegmentParams segment_params_after_filter(SegmentParams params, const FilterReport& filtered)
{
    if (params.position_noise_m == 0.0)
    {
        params.position_noise_m = filtered.rms_total_displacement_m;
    }
    return params;
}

Result<SimplifyReport> simplify(Mesh& mesh, const SimplifyParams& params,
                                std::span<const LodTarget> lods,
                                std::span<const std::uint8_t> locked_vertices,
                                const Progress* progress)
{
    const auto tell = [&](std::string_view stage, double fraction)
    { return progress == nullptr || progress->notify(stage, fraction); };
    const Status cancelled = Status::error(Errc::cancelled, "simplify: cancelled");
    if (Status status = validate(params); !status)
    {
        return status;
    }
    SimplifyReport report;
    report.vertices_in = mesh.n_vertices();
    report.faces_in = mesh.n_faces();

    std::vector<Vec3d> normals;
    if (params.run_filter)
    {
        if (!tell("filter", 0.0))
        {
            return cancelled;
        }
        const auto start = std::chrono::steady_clock::now();
        auto filtered = filter(mesh, params.filter);
        if (!filtered)
        {
            return filtered.status;
        }
        report.filter = std::move(*filtered);
        normals = std::move(report.filter.face_normals);
        report.filter.face_normals.clear();
        report.filter_seconds = seconds_since(start);
    }
    else
    {
        mesh.update_face_normals();
    }

    if (!tell("segment", 0.0))
    {
        return cancelled;
    }
    const auto segment_start = std::chrono::steady_clock::now();
    const SegmentParams segment_params =
        params.run_filter ? segment_params_after_filter(params.segment, report.filter)
                          : params.segment;
    auto structure = segment(mesh, normals, segment_params, locked_vertices);
    if (!structure)
    {
        return structure.status;
    }
    report.segment_seconds = seconds_since(segment_start);
    report.planes = structure->regions.size();
    report.segment = structure->stats;

    std::vector<std::size_t> snapshot_vertices;
    const std::size_t auto_vertices =
        std::max(2 * report.planes, params.collapse.min_auto_vertices);
    for (const LodTarget& lod : lods)
    {
        switch (lod.kind)
        {
            case LodTarget::Kind::ratio:
                snapshot_vertices.push_back(static_cast<std::size_t>(
                    std::max(1.0, std::ceil(lod.value * static_cast<double>(report.vertices_in)))));
                break;
            case LodTarget::Kind::vertices:
                snapshot_vertices.push_back(static_cast<std::size_t>(lod.value));
                break;
            case LodTarget::Kind::automatic:
                snapshot_vertices.push_back(auto_vertices);
                break;
        }
    }
    CollapseParams collapse_params = params.collapse;
    if (!snapshot_vertices.empty())
    {
        // The pass must run down to the coarsest LOD; explicit targets stay in force if coarser.
        const std::size_t coarsest =
            *std::min_element(snapshot_vertices.begin(), snapshot_vertices.end());
        if (collapse_params.target_vertices == 0 || collapse_params.target_vertices > coarsest)
        {
            collapse_params.target_vertices = coarsest;
        }
    }

    const auto collapse_start = std::chrono::steady_clock::now();
    auto collapsed =
        collapse(mesh, *structure, collapse_params, locked_vertices, snapshot_vertices);
    if (!collapsed)
    {
        return collapsed.status;
    }
    report.collapse = std::move(*collapsed);
    report.collapse_seconds = seconds_since(collapse_start);
    (void)tell("collapse", 1.0);
    return report;
}

}  // namespace citylod
