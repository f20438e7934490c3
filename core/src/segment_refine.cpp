// Region refinement on the region adjacency graph: Li & Nan 2021, section 3.2, Algorithm 1,
// steps 11-14 and the coplanar merging that follows them.
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings. ISPRS Journal of
//   Photogrammetry and Remote Sensing 173 (2021), section 3.2, eq. (6).
//
// The paper scans every region against every other one, O(F m^2) for m coarse regions (its Table 2
// names this the most expensive step). Here everything runs on the graph G:
//   - regions carry additive area moments, so a merged region's plane costs O(1) to update;
//   - small regions are processed smallest first from a heap, and only their own faces' vertices
//     are tested against the planes of their current neighbours (union-find resolves merged ids);
//   - coplanar candidates are graph edges in a heap ordered by the angle between the planes, with
//     version stamps: an entry whose regions changed since it was queued is re-keyed when it
//     surfaces, and a merge queues only the pairs that are new to the surviving region;
//   - adjacency lists are appended on merge and compacted lazily.
// The total is O(F + E_G log E_G) plus the compaction of merged adjacency lists.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>

#include "detail/segment_internal.h"

namespace citylod::detail
{
namespace
{

enum class State : std::uint8_t
{
    large,      // area and width above the thresholds: a reliable plane, a possible target
    pending,    // small, waiting in the heap
    deferred,   // small, no target yet, but a small neighbour may still join a large region
    ungrouped,  // small, no neighbour plane fits: its faces stay ungrouped
    merged,     // joined another region (see parent)
};

class RegionGraph
{
public:
    RegionGraph(std::vector<AreaMoments> moments, std::vector<std::vector<std::int32_t>> adjacency)
        : moments_(std::move(moments)),
          adjacency_(std::move(adjacency)),
          parent_(moments_.size()),
          state_(moments_.size(), State::large),
          fits_(moments_.size()),
          fit_dirty_(moments_.size(), 1),
          version_(moments_.size(), 0)
    {
        for (std::size_t r = 0; r < parent_.size(); ++r)
        {
            parent_[r] = static_cast<std::int32_t>(r);
        }
    }

    [[nodiscard]] std::size_t size() const { return moments_.size(); }

    std::int32_t find(std::int32_t r)
    {
        auto i = static_cast<std::size_t>(r);
        while (parent_[i] != static_cast<std::int32_t>(i))
        {
            parent_[i] = parent_[static_cast<std::size_t>(parent_[i])];  // path halving
            i = static_cast<std::size_t>(parent_[i]);
        }
        return static_cast<std::int32_t>(i);
    }

    State& state(std::int32_t r) { return state_[static_cast<std::size_t>(r)]; }
    const AreaMoments& moments(std::int32_t r) const
    {
        return moments_[static_cast<std::size_t>(r)];
    }
    std::uint32_t version(std::int32_t r) const { return version_[static_cast<std::size_t>(r)]; }

    const PlaneFit& fit(std::int32_t r)
    {
        const auto i = static_cast<std::size_t>(r);
        if (fit_dirty_[i] != 0)
        {
            fits_[i] = fit_plane(moments_[i]);
            fit_dirty_[i] = 0;
        }
        return fits_[i];
    }

    // Current neighbour roots of \p r (sorted, unique, without r), written back compacted.
    const std::vector<std::int32_t>& neighbours(std::int32_t r)
    {
        auto& list = adjacency_[static_cast<std::size_t>(r)];
        for (auto& u : list)
        {
            u = find(u);
        }
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        list.erase(std::remove_if(list.begin(), list.end(),
                                  [&](std::int32_t u)
                                  {
                                      const State s = state_[static_cast<std::size_t>(u)];
                                      return u == r || s == State::ungrouped;
                                  }),
                   list.end());
        return list;
    }

    // Merges \p from into \p into (both roots); \p merged_fit, when given, is the fit of the union.
    void merge(std::int32_t from, std::int32_t into, const PlaneFit* merged_fit)
    {
        const auto f = static_cast<std::size_t>(from);
        const auto t = static_cast<std::size_t>(into);
        parent_[f] = into;
        state_[f] = State::merged;
        moments_[t].add(moments_[f]);
        if (merged_fit != nullptr)
        {
            fits_[t] = *merged_fit;
            fit_dirty_[t] = 0;
        }
        else
        {
            fit_dirty_[t] = 1;
        }
        ++version_[t];
        auto& target = adjacency_[t];
        auto& source = adjacency_[f];
        target.insert(target.end(), source.begin(), source.end());
        source.clear();
        source.shrink_to_fit();
    }

    [[nodiscard]] std::size_t degree(std::int32_t r) const
    {
        return adjacency_[static_cast<std::size_t>(r)].size();
    }

private:
    std::vector<AreaMoments> moments_;
    std::vector<std::vector<std::int32_t>> adjacency_;
    std::vector<std::int32_t> parent_;
    std::vector<State> state_;
    std::vector<PlaneFit> fits_;
    std::vector<std::uint8_t> fit_dirty_;
    std::vector<std::uint32_t> version_;
};

std::vector<std::vector<std::int32_t>> build_adjacency(const FaceTopology& faces,
                                                       std::span<const std::int32_t> region,
                                                       std::int32_t region_count)
{
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
    for (std::size_t f = 0; f < region.size(); ++f)
    {
        const std::int32_t a = region[f];
        if (a < 0)
        {
            continue;
        }
        for (const std::int32_t g : faces.neighbours[f])
        {
            if (g <= static_cast<std::int32_t>(f))
            {
                continue;  // each interior edge once, from its lower face
            }
            const std::int32_t b = region[static_cast<std::size_t>(g)];
            if (b >= 0 && b != a)
            {
                pairs.emplace_back(std::min(a, b), std::max(a, b));
            }
        }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    std::vector<std::vector<std::int32_t>> adjacency(static_cast<std::size_t>(region_count));
    for (const auto& [a, b] : pairs)
    {
        adjacency[static_cast<std::size_t>(a)].push_back(b);
        adjacency[static_cast<std::size_t>(b)].push_back(a);
    }
    return adjacency;
}

// The extent of a region across its narrow direction: sqrt(12 lambda_2), exact for a rectangle.
double region_width(const AreaMoments& m)
{
    if (!(m.area > 0.0))
    {
        return 0.0;
    }
    return std::sqrt(12.0 * std::max(symmetric_eigen(m.covariance()).values[1], 0.0));
}

// Eq. (6): small regions join the neighbour whose plane fits their vertices best. "Small" also
// covers narrow regions (see SegmentParams::min_region_width_m): a strip one face wide has no
// reliable plane across its width, whatever its area.
void reassign_small_regions(const Mesh& mesh, const FaceTopology& faces, const RegionFaces& grouped,
                            const Vec3d& reference, const RefineThresholds& thresholds,
                            RegionGraph& graph, RefineCounts& counts)
{
    using Entry = std::pair<double, std::int32_t>;  // (area, region): smallest first, ties by id
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
    for (std::size_t r = 0; r < graph.size(); ++r)
    {
        const auto id = static_cast<std::int32_t>(r);
        const AreaMoments& m = graph.moments(id);
        if (m.area < thresholds.min_region_area_m2 ||
            region_width(m) < thresholds.min_region_width_m)
        {
            const double area = m.area;
            graph.state(id) = State::pending;
            heap.emplace(area, id);
        }
    }

    const Vec3d* points = mesh.points();
    std::vector<std::uint32_t> vertices;
    std::vector<std::int32_t> candidates;
    while (!heap.empty())
    {
        const std::int32_t s = heap.top().second;
        heap.pop();
        if (graph.state(s) != State::pending)
        {
            continue;
        }
        // Small regions are never targets, so their faces are still those of the coarse region.
        vertices.clear();
        for (const std::uint32_t f : grouped.of(s))
        {
            vertices.insert(vertices.end(), faces.corners[f].begin(), faces.corners[f].end());
        }
        std::sort(vertices.begin(), vertices.end());
        vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());

        candidates = graph.neighbours(s);
        std::int32_t best = -1;
        double best_sum = 0.0;
        bool waiting_neighbour = false;
        for (const std::int32_t t : candidates)
        {
            const State state = graph.state(t);
            if (state == State::pending || state == State::deferred)
            {
                waiting_neighbour = true;
                continue;
            }
            if (state != State::large)
            {
                continue;
            }
            const PlaneFit& fit = graph.fit(t);
            if (!fit.valid)
            {
                continue;
            }
            double sum = 0.0;
            for (const std::uint32_t v : vertices)
            {
                sum += std::abs(fit.plane.signed_distance(points[v] - reference));
            }
            // Candidates are visited in increasing id, so '<' breaks ties by the smaller id.
            if (best < 0 || sum < best_sum)
            {
                best = t;
                best_sum = sum;
            }
        }
        // The paper compares the summed distance with the threshold; the mean makes the threshold
        // a length independent of the region's vertex count (the argmin is the same).
        const double mean =
            vertices.empty() ? 0.0 : best_sum / static_cast<double>(vertices.size());
        if (best >= 0 && mean < thresholds.fit_threshold_m)
        {
            graph.merge(s, best, nullptr);
            ++counts.small_regions_reassigned;
            // Deferred neighbours of s are now adjacent to a large region: give them another try.
            for (const std::int32_t u : candidates)
            {
                if (graph.state(u) == State::deferred)
                {
                    graph.state(u) = State::pending;
                    heap.emplace(graph.moments(u).area, u);
                }
            }
        }
        else if (waiting_neighbour)
        {
            graph.state(s) = State::deferred;
        }
        else
        {
            graph.state(s) = State::ungrouped;
            ++counts.small_regions_ungrouped;
        }
    }
    for (std::size_t r = 0; r < graph.size(); ++r)
    {
        const auto id = static_cast<std::int32_t>(r);
        if (graph.state(id) == State::deferred)
        {
            graph.state(id) = State::ungrouped;
            ++counts.small_regions_ungrouped;
        }
    }
}

// Merges adjacent regions whose planes are within merge_angle_deg and whose faces all stay within
// merge_offset_m (RMS) of the merged plane. The RMS test on each part, not only on the union, keeps
// a small region offset from a large one from hiding in the large one's average, and it stops the
// slow drift of a chain of slightly bent regions (a cylinder) into one wrong plane: every merge
// must leave both parts flat against the common plane.
void merge_coplanar_regions(const RefineThresholds& thresholds, RegionGraph& graph,
                            RefineCounts& counts)
{
    struct Candidate
    {
        double key;  // 1 - cos(angle between the planes)
        std::int32_t a;
        std::int32_t b;
        std::uint32_t version_a;
        std::uint32_t version_b;

        bool operator>(const Candidate& other) const
        {
            if (key != other.key)
            {
                return key > other.key;
            }
            if (a != other.a)
            {
                return a > other.a;
            }
            return b > other.b;
        }
    };
    const double cos_merge = std::cos(thresholds.merge_angle_deg * std::numbers::pi / 180.0);
    const double max_msd = thresholds.merge_offset_m * thresholds.merge_offset_m;
    std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> heap;
    const auto try_push = [&](std::int32_t a, std::int32_t b)
    {
        if (a > b)
        {
            std::swap(a, b);
        }
        const PlaneFit& fa = graph.fit(a);
        const PlaneFit& fb = graph.fit(b);
        if (!fa.valid || !fb.valid)
        {
            return;
        }
        const double dot = OpenMesh::dot(fa.plane.normal, fb.plane.normal);
        if (dot >= cos_merge)
        {
            heap.push(Candidate{1.0 - dot, a, b, graph.version(a), graph.version(b)});
        }
    };
    for (std::size_t r = 0; r < graph.size(); ++r)
    {
        const auto id = static_cast<std::int32_t>(r);
        if (graph.state(id) != State::large)
        {
            continue;
        }
        for (const std::int32_t u : graph.neighbours(id))
        {
            if (u > id && graph.state(u) == State::large)
            {
                try_push(id, u);
            }
        }
    }
    std::vector<std::int32_t> neighbours;
    while (!heap.empty())
    {
        const Candidate c = heap.top();
        heap.pop();
        if (graph.state(c.a) != State::large || graph.state(c.b) != State::large)
        {
            continue;  // one side was merged; the union re-pushed its own candidates
        }
        if (c.version_a != graph.version(c.a) || c.version_b != graph.version(c.b))
        {
            try_push(c.a, c.b);  // a merge moved a plane since: queue again with the current key
            continue;
        }
        AreaMoments merged = graph.moments(c.a);
        merged.add(graph.moments(c.b));
        const PlaneFit fit = fit_plane(merged);
        if (!fit.valid || graph.moments(c.a).mean_squared_distance(fit.plane) > max_msd ||
            graph.moments(c.b).mean_squared_distance(fit.plane) > max_msd)
        {
            continue;
        }
        // The longer adjacency list absorbs the shorter one.
        const bool keep_a = graph.degree(c.a) >= graph.degree(c.b);
        const std::int32_t keep = keep_a ? c.a : c.b;
        const std::int32_t gone = keep_a ? c.b : c.a;
        // Only the absorbed side's neighbours are new to `keep`: its own pairs are already queued
        // and are re-evaluated against the new plane when they surface (their versions are now
        // stale). Pushing all of keep's pairs after every merge would cost O(degree) per merge,
        // quadratic for a roof that absorbs its hundreds of neighbours one by one.
        neighbours = graph.neighbours(gone);
        graph.merge(gone, keep, &fit);
        ++counts.regions_merged;
        for (const std::int32_t u : neighbours)
        {
            if (u != keep && graph.state(u) == State::large)
            {
                try_push(keep, u);
            }
        }
    }
}

}  // namespace

std::int32_t refine_regions(const Mesh& mesh, const FaceTopology& faces,
                            std::vector<std::int32_t>& region, std::int32_t region_count,
                            const Vec3d& reference, const RefineThresholds& thresholds,
                            RefineCounts& counts)
{
    const RegionFaces grouped = group_faces(region, region_count);
    const std::vector<Vec3d> centres(grouped.regions(), reference);
    RegionGraph graph(region_moments(mesh, faces, grouped, centres),
                      build_adjacency(faces, region, region_count));
    reassign_small_regions(mesh, faces, grouped, reference, thresholds, graph, counts);
    if (thresholds.merge_coplanar)
    {
        merge_coplanar_regions(thresholds, graph, counts);
    }

    // Final ids: compact, in the order of each region's smallest face.
    std::vector<std::int32_t> final_id(graph.size(), -1);
    std::int32_t count = 0;
    for (auto& r : region)
    {
        if (r < 0)
        {
            continue;
        }
        const std::int32_t root = graph.find(r);
        if (graph.state(root) != State::large)
        {
            r = -1;
            continue;
        }
        auto& id = final_id[static_cast<std::size_t>(root)];
        if (id < 0)
        {
            id = count++;
        }
        r = id;
    }
    return count;
}

}  // namespace citylod::detail
