#include <chrono>

#include "citylod/core/simplify.h"

#include "peer.h"

namespace citylod::peers
{

PeerResult run_citylod(const Mesh& input, std::size_t target_vertices, Method variant)
{
    PeerResult result;
    result.mesh = input;
    SimplifyParams params;
    params.run_filter = variant != Method::citylod_no_filter;
    params.collapse.target_vertices = target_vertices;
    if (variant == Method::citylod_gh)
    {
        params.collapse.metric = QuadricMetric::garland_heckbert;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto report = simplify(result.mesh, params);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.ok = report.ok();
    if (!report.ok())
    {
        result.error = report.status.detail;
    }
    return result;
}

}  // namespace citylod::peers
