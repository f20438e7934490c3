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

std::size_t used_vertices(const std::vector<unsigned>& indices, std::size_t index_count,
                          std::size_t vertex_count)
{
    std::vector<char> used(vertex_count, 0);
    std::size_t count = 0;
    for (std::size_t i = 0; i < index_count; ++i)
    {
        if (used[indices[i]] == 0)
        {
            used[indices[i]] = 1;
            ++count;
        }
    }
    return count;
}

}  // namespace

PeerResult run_meshopt(const Mesh& input, std::size_t target_vertices)
{
    PeerResult result;
    TriangleSoup soup = to_soup(input);
    const std::size_t vertex_count = soup.positions.size() / 3;
    std::vector<float> positions(soup.positions.begin(), soup.positions.end());
    std::vector<unsigned> destination(soup.indices.size());
    const auto simplify = [&](std::size_t target_indices)
    {
        float error = 0.0F;
        return meshopt_simplify(destination.data(), soup.indices.data(), soup.indices.size(),
                                positions.data(), vertex_count, 3 * sizeof(float), target_indices,
                                std::numeric_limits<float>::max(), 0, &error);
    };
    std::size_t low = 3;
    std::size_t high = soup.indices.size();
    std::size_t best = low;
    for (int step = 0; step < 24 && low <= high; ++step)
    {
        const std::size_t middle = (low + high) / 6 * 3;
        const std::size_t written = simplify(std::max<std::size_t>(middle, 3));
        if (used_vertices(destination, written, vertex_count) <= target_vertices)
        {
            best = std::max<std::size_t>(middle, 3);
            low = middle + 3;
        }
        else
        {
            high = middle < 3 ? 0 : middle - 3;
        }
    }
    const auto start = std::chrono::steady_clock::now();
    const std::size_t written = simplify(best);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    soup.indices.assign(destination.begin(),
                        destination.begin() + static_cast<std::ptrdiff_t>(written));
    result.mesh = from_soup(soup, mesh_origin(input));
    result.ok = true;
    return result;
}

PeerResult run_meshopt_once(const Mesh& input, std::size_t target_indices)
{
    PeerResult result;
    TriangleSoup soup = to_soup(input);
    const std::size_t vertex_count = soup.positions.size() / 3;
    const std::vector<float> positions(soup.positions.begin(), soup.positions.end());
    std::vector<unsigned> destination(soup.indices.size());
    const auto start = std::chrono::steady_clock::now();
    float error = 0.0F;
    const std::size_t written =
        meshopt_simplify(destination.data(), soup.indices.data(), soup.indices.size(),
                         positions.data(), vertex_count, 3 * sizeof(float), target_indices,
                         std::numeric_limits<float>::max(), 0, &error);
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    soup.indices.assign(destination.begin(),
                        destination.begin() + static_cast<std::ptrdiff_t>(written));
    result.mesh = from_soup(soup, mesh_origin(input));
    result.ok = true;
    return result;
}

}  // namespace citylod::peers
