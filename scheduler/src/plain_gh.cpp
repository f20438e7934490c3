#include "detail/plain_gh.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace citylod::scheduler::detail
{

Result<SimplifyReport> simplify_plain_gh(Mesh& mesh, const SimplifyParams& params,
                                         std::span<const LodTarget> lods,
                                         std::span<const std::uint8_t> locked,
                                         const Progress* progress)
{
    SimplifyReport report;
    report.vertices_in = mesh.n_vertices();
    report.faces_in = mesh.n_faces();
    if (progress != nullptr && !progress->notify("collapse", 0.0))
    {
        return Status::error(Errc::cancelled, "simplify: cancelled");
    }
    mesh.update_face_normals();

    Structure structure;
    structure.face_region.assign(mesh.n_faces(), -1);

    const double vertices = static_cast<double>(report.vertices_in);
    const auto at_ratio = [vertices](double ratio)
    { return static_cast<std::size_t>(std::max(1.0, std::ceil(ratio * vertices))); };
    std::vector<std::size_t> snapshots;
    for (const LodTarget& lod : lods)
    {
        switch (lod.kind)
        {
            case LodTarget::Kind::ratio:
                snapshots.push_back(at_ratio(lod.value));
                break;
            case LodTarget::Kind::vertices:
                snapshots.push_back(static_cast<std::size_t>(lod.value));
                break;
            case LodTarget::Kind::automatic:
                snapshots.push_back(
                    std::max(at_ratio(kPlainGhAutoRatio), params.collapse.min_auto_vertices));
                break;
        }
    }
    CollapseParams collapse_params = params.collapse;
    collapse_params.metric = QuadricMetric::garland_heckbert;
    collapse_params.snap_to_planes = false;
    if (!snapshots.empty())
    {
        const std::size_t coarsest = *std::min_element(snapshots.begin(), snapshots.end());
        if (collapse_params.target_vertices == 0 || collapse_params.target_vertices > coarsest)
        {
            collapse_params.target_vertices = coarsest;
        }
    }
    else if (collapse_params.target_vertices == 0 && collapse_params.target_faces == 0 &&
             collapse_params.target_ratio == 0.0)
    {
        collapse_params.target_vertices =
            std::max(at_ratio(kPlainGhAutoRatio), params.collapse.min_auto_vertices);
    }
    const auto start = std::chrono::steady_clock::now();
    auto collapsed = collapse(mesh, structure, collapse_params, locked, snapshots, progress);
    if (!collapsed)
    {
        return collapsed.status;
    }
    report.collapse = std::move(*collapsed);
    report.collapse_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
}

}  // namespace citylod::scheduler::detail
