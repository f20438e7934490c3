#pragma once
// Coarse, exact building models: planar polygons and curved patches before densification.

#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::synth::detail
{

enum class SurfaceKind
{
    plane,
    cylinder,  // axis along z through centre, radius
    sphere,    // centre, radius
    torus,     // axis along z through centre, major radius, minor radius
};

struct Surface
{
    SurfaceKind kind = SurfaceKind::plane;
    Vec3d centre{0.0, 0.0, 0.0};
    double radius = 0.0;
    double minor_radius = 0.0;
};

// A polygon of the coarse model. Planar polygons sharing a plane share a plane id; curved patches
// (triangles or quads that are re-projected onto their surface while densifying) have plane -1.
struct CoarsePolygon
{
    std::vector<Vec3d> loop;
    int surface = 0;  // index into CoarseModel::surfaces
};

struct CoarseModel
{
    std::vector<Surface> surfaces;
    std::vector<CoarsePolygon> polygons;
    std::vector<int> surface_plane;  // per surface: truth plane index, -1 for curved surfaces
    int plane_count = 0;

    int add_plane()
    {
        surfaces.push_back(Surface{});
        surface_plane.push_back(plane_count++);
        return static_cast<int>(surfaces.size()) - 1;
    }
    int add_curved(const Surface& surface)
    {
        surfaces.push_back(surface);
        surface_plane.push_back(-1);
        return static_cast<int>(surfaces.size()) - 1;
    }
    // Adds a planar polygon, reversed if needed so its normal points along outward_hint.
    void add(std::vector<Vec3d> loop, int surface, const Vec3d& outward_hint);
};

[[nodiscard]] Vec3d project_onto(const Surface& surface, const Vec3d& p);

CoarseModel make_plane_patch();
CoarseModel make_flat_box();
CoarseModel make_gable_house();
CoarseModel make_hip_house();
CoarseModel make_l_shape();
CoarseModel make_dormer_house();
CoarseModel make_tower();
CoarseModel make_dome();
CoarseModel make_block();
CoarseModel make_torus();

}  // namespace citylod::synth::detail
