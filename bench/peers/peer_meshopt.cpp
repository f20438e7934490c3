// meshoptimizer takes an index budget, not a vertex budget: the budget is searched (bisection on
// the index count) for the largest result that uses at most the requested vertices. Only the last
// call is timed, as a user who knew the right index count would run it.
#include <algorithm>
#include <chrono>
#include <limits>
#include <meshoptimizer.h>

#include "peer.h"

namespace citylod::peers
{
namespace
{

// meshoptimizer's input made once from a mesh, and simplify calls on it.
class MeshoptRun
{
public:
    explicit MeshoptRun(const Mesh& input)
        : soup_(to_soup(input)),
          origin_(mesh_origin(input)),
          positions_(soup_.positions.begin(), soup_.positions.end()),
          destination_(soup_.indices.size())
    {
    }

    [[nodiscard]] std::size_t index_count() const { return soup_.indices.size(); }

    //! The number of indices written for an index budget.
    std::size_t simplify(std::size_t target_indices)
    {
        float error = 0.0F;
        return meshopt_simplify(destination_.data(), soup_.indices.data(), soup_.indices.size(),
                                positions_.data(), vertex_count(), 3 * sizeof(float),
                                target_indices, std::numeric_limits<float>::max(), 0, &error);
    }

    //! The vertices the first \p written indices of the last call use.
    [[nodiscard]] std::size_t used_vertices(std::size_t written) const
    {
        std::vector<char> used(vertex_count(), 0);
        std::size_t count = 0;
        for (std::size_t i = 0; i < written; ++i)
        {
            if (used[destination_[i]] == 0)
            {
                used[destination_[i]] = 1;
                ++count;
            }
        }
        return count;
    }

    //! One timed call, its output as a mesh.
    PeerResult timed(std::size_t target_indices)
    {
        PeerResult result;
        const auto start = std::chrono::steady_clock::now();
        const std::size_t written = simplify(target_indices);
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        TriangleSoup output{
            soup_.positions,
            {destination_.begin(), destination_.begin() + static_cast<std::ptrdiff_t>(written)}};
        result.mesh = from_soup(output, origin_);
        result.ok = true;
        return result;
    }

private:
    [[nodiscard]] std::size_t vertex_count() const { return soup_.positions.size() / 3; }

    TriangleSoup soup_;
    Vec3d origin_;
    std::vector<float> positions_;
    std::vector<unsigned> destination_;
};

}  // namespace

PeerResult run_meshopt(const Mesh& input, std::size_t target_vertices)
{
    MeshoptRun run(input);
    std::size_t low = 3;
    std::size_t high = run.index_count();
    std::size_t best = low;
    for (int step = 0; step < 24 && low <= high; ++step)
    {
        const std::size_t middle = (low + high) / 6 * 3;
        const std::size_t written = run.simplify(std::max<std::size_t>(middle, 3));
        if (run.used_vertices(written) <= target_vertices)
        {
            best = std::max<std::size_t>(middle, 3);
            low = middle + 3;
        }
        else
        {
            high = middle < 3 ? 0 : middle - 3;
        }
    }
    return run.timed(best);
}

PeerResult run_meshopt_once(const Mesh& input, std::size_t target_indices)
{
    return MeshoptRun(input).timed(target_indices);
}

}  // namespace citylod::peers
