#pragma once
// Helpers of the segmentation tests: matching found regions against the truth of a synthetic
// building.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "citylod/core/segment.h"
#include "citylod/synth/building.h"

namespace citylod::testing
{

// A connected set of faces on one truth plane. Two dormers share their front plane, but a region
// is connected, so regions are matched against patches rather than planes.
struct TruthPatch
{
    int plane = -1;
    double area_m2 = 0.0;
    Vec3d centroid{0.0, 0.0, 0.0};
};

struct TruthPatches
{
    std::vector<TruthPatch> patches;
    std::vector<int> face_patch;  // per face, -1 on curved parts
};

inline TruthPatches truth_patches(const synth::SyntheticBuilding& b)
{
    const Mesh& mesh = b.clean;
    TruthPatches out;
    out.face_patch.assign(mesh.n_faces(), -1);
    std::vector<FaceHandle> stack;
    for (const FaceHandle seed : mesh.faces())
    {
        const auto s = static_cast<std::size_t>(seed.idx());
        if (b.face_plane[s] < 0 || out.face_patch[s] >= 0)
        {
            continue;
        }
        const int id = static_cast<int>(out.patches.size());
        TruthPatch patch;
        patch.plane = b.face_plane[s];
        Vec3d weighted(0.0, 0.0, 0.0);
        out.face_patch[s] = id;
        stack.assign(1, seed);
        while (!stack.empty())
        {
            const FaceHandle f = stack.back();
            stack.pop_back();
            const double area = mesh.calc_face_area(f);
            patch.area_m2 += area;
            weighted += mesh.calc_face_centroid(f) * area;
            for (const FaceHandle g : mesh.ff_range(f))
            {
                const auto gi = static_cast<std::size_t>(g.idx());
                if (out.face_patch[gi] < 0 && b.face_plane[gi] == patch.plane)
                {
                    out.face_patch[gi] = id;
                    stack.push_back(g);
                }
            }
        }
        patch.centroid = weighted / patch.area_m2;
        out.patches.push_back(patch);
    }
    return out;
}

inline double angle_deg(const Vec3d& a, const Vec3d& b)
{
    const double c = std::clamp(OpenMesh::dot(a, b) / (a.norm() * b.norm()), -1.0, 1.0);
    return std::acos(c) * 180.0 / std::numbers::pi;
}

struct Match
{
    std::size_t regions = 0;
    std::size_t patches = 0;
    std::size_t matched = 0;  // one-to-one pairs (region's main patch <-> patch's main region)
    double max_normal_error_deg = 0.0;        // over matched pairs of patches >= small_area_m2
    double max_small_normal_error_deg = 0.0;  // over matched pairs of patches < small_area_m2
    double max_offset_error_m = 0.0;          // |region plane distance| at the patch centroid
    double min_patch_coverage = 1.0;  // smallest share of a patch's area in its matched region
};

// Each region is assigned the patch that holds most of its area, each patch the region that holds
// most of its area; a pair is matched when both choices agree.
inline Match match_regions(const synth::SyntheticBuilding& b, const Structure& s,
                           double small_area_m2 = 0.0)
{
    const TruthPatches truth = truth_patches(b);
    const std::size_t nr = s.regions.size();
    const std::size_t np = truth.patches.size();
    std::vector<double> overlap(nr * np, 0.0);
    for (const FaceHandle f : b.clean.faces())
    {
        const auto fi = static_cast<std::size_t>(f.idx());
        const int r = s.face_region[fi];
        const int p = truth.face_patch[fi];
        if (r >= 0 && p >= 0)
        {
            overlap[static_cast<std::size_t>(r) * np + static_cast<std::size_t>(p)] +=
                b.clean.calc_face_area(f);
        }
    }
    const auto argmax_row = [&](std::size_t r)
    {
        std::size_t best = np;
        double best_area = 0.0;
        for (std::size_t p = 0; p < np; ++p)
        {
            if (overlap[r * np + p] > best_area)
            {
                best_area = overlap[r * np + p];
                best = p;
            }
        }
        return best;
    };
    const auto argmax_column = [&](std::size_t p)
    {
        std::size_t best = nr;
        double best_area = 0.0;
        for (std::size_t r = 0; r < nr; ++r)
        {
            if (overlap[r * np + p] > best_area)
            {
                best_area = overlap[r * np + p];
                best = r;
            }
        }
        return best;
    };
    Match m;
    m.regions = nr;
    m.patches = np;
    for (std::size_t p = 0; p < np; ++p)
    {
        const std::size_t r = argmax_column(p);
        if (r == nr || argmax_row(r) != p)
        {
            continue;
        }
        ++m.matched;
        const TruthPatch& patch = truth.patches[p];
        m.min_patch_coverage = std::min(m.min_patch_coverage, overlap[r * np + p] / patch.area_m2);
        const Plane& truth_plane = b.planes[static_cast<std::size_t>(patch.plane)].plane;
        const Plane& found = s.regions[r].plane;
        double& worst =
            patch.area_m2 < small_area_m2 ? m.max_small_normal_error_deg : m.max_normal_error_deg;
        worst = std::max(worst, angle_deg(found.normal, truth_plane.normal));
        m.max_offset_error_m =
            std::max(m.max_offset_error_m, std::abs(found.signed_distance(patch.centroid)));
        if (std::getenv("SEG_VERBOSE") != nullptr)
        {
            const Region& region = s.regions[r];
            std::printf(
                "  patch %zu (plane %d, %.2f m2) <-> region %zu (%.2f m2, %zu faces): %.3f deg, "
                "%.4f m%s%s%s\n",
                p, patch.plane, patch.area_m2, r, region.area_m2, region.faces,
                angle_deg(found.normal, truth_plane.normal), found.signed_distance(patch.centroid),
                region.snapped_horizontal ? " horizontal" : "",
                region.snapped_vertical ? " vertical" : "",
                region.snapped_azimuth ? " azimuth" : "");
        }
    }
    return m;
}

}  // namespace citylod::testing
