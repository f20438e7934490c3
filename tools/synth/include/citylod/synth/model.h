#pragma once
//! \file model.h
//! The pieces make_building() is made of, for generators that assemble their own exact models
//! (cities of several buildings on a ground, real LoD2 roofs): an exact polygon model, its dense
//! irregular triangulation with per-face truth labels, and the normal noise.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/synth/building.h"

namespace citylod::synth
{

enum class SurfaceKind
{
    plane,
    cylinder,  //!< axis along z through centre, radius
    sphere,    //!< centre, radius
    torus,     //!< axis along z through centre, major radius, minor radius
};

struct Surface
{
    SurfaceKind kind = SurfaceKind::plane;
    Vec3d centre{0.0, 0.0, 0.0};
    double radius = 0.0;
    double minor_radius = 0.0;
};

//! A polygon of an exact model. Planar polygons on one truth plane share a planar surface; curved
//! patches (re-projected onto their surface while densifying) use a curved surface.
struct ModelPolygon
{
    std::vector<Vec3d> loop;  //!< simple loop, counter-clockwise seen from outside
    int surface = 0;          //!< index into PolygonModel::surfaces
    int part = 0;             //!< caller's label (a building of a city), carried to the faces
};

struct PolygonModel
{
    std::vector<Surface> surfaces;
    std::vector<ModelPolygon> polygons;
    //! Per surface: truth plane index, -1 for curved surfaces and for planar surfaces that belong
    //! to no truth plane (a terrain TIN).
    std::vector<int> surface_plane;
    //! Per surface: target edge length of the dense triangulation, 0 = the global target.
    std::vector<double> surface_edge_length;
    int plane_count = 0;
    //! Plane equations of the truth planes; empty: taken from the first polygon of each plane.
    std::vector<Plane> planes;

    int add_plane();
    int add_curved(const Surface& surface);
    //! A planar surface on no truth plane.
    int add_unlabelled_plane();
    //! Adds a polygon, reversed if needed so its Newell normal points along \p outward_hint.
    void add(std::vector<Vec3d> loop, int surface, const Vec3d& outward_hint, int part = 0);
};

//! The exact model of a synthetic shape (building.h), before densification.
[[nodiscard]] PolygonModel shape_model(Shape shape);

//! Inserts every model corner that lies inside a polygon edge (closer to it than
//! max(absolute_tolerance, relative_tolerance * max(1, edge length))) into that edge, so polygons
//! meet vertex to vertex (no T-junctions). A spatial hash keeps it near-linear for models of many
//! buildings. Real data rounded to the millimetre needs an absolute tolerance of about that much.
void make_conforming(PolygonModel& model, double relative_tolerance = 1e-9,
                     double absolute_tolerance = 0.0);

[[nodiscard]] Vec3d project_onto(const Surface& surface, const Vec3d& p);

struct DensifyOptions
{
    double edge_length_m = 0.5;  //!< global target edge length (see surface_edge_length)
    double jitter_ratio = 0.3;   //!< tangential jitter, fraction of the local altitude
    std::uint64_t seed = 1;      //!< jitter stream (make_building uses 2 seed + 1)
    //! > 0: ignore the edge lengths and bisect longest edges first until the mesh has exactly this
    //! many vertices (it must not have more to start with).
    std::size_t target_vertices = 0;
    //! false: polygons of different parts never share vertices, even at equal positions.
    bool weld_parts = true;
};

struct DenseModel
{
    Mesh mesh;                       //!< exact positions on the truth surface
    std::vector<int> face_plane;     //!< per face: truth plane, -1 if none
    std::vector<int> face_part;      //!< per face: ModelPolygon::part of the polygon it came from
    std::vector<TruthPlane> planes;  //!< area_m2 summed over the dense faces
    double mean_edge_length_m = 0.0;
    //! Coarse triangles whose corners were already joined in another orientation (non-manifold
    //! real data): added with their own vertex copies, so they stay detached from the rest.
    std::size_t detached_triangles = 0;
    std::size_t degenerate_triangles = 0;  //!< zero-area coarse triangles, dropped
};

//! Triangulates the polygons (core's ear clipping), joins equal positions, then bisects the
//! longest edge until every edge is at most its target (Rivara), slides vertices inside their facet
//! or along their crease (jitter), and labels every face. Throws std::invalid_argument when
//! target_vertices is below the coarse vertex count.
[[nodiscard]] DenseModel densify_model(const PolygonModel& model, const DensifyOptions& options);

//! Gaussian noise of standard deviation \p sigma along the area-weighted vertex normals; the same
//! seed and mesh give the same result on every machine.
void add_normal_noise(Mesh& mesh, double sigma, std::uint64_t seed);

//! Moves \p count distinct vertices (seeded choice) by +-\p offset along their normal: outliers.
void add_outliers(Mesh& mesh, std::size_t count, double offset, std::uint64_t seed);

}  // namespace citylod::synth
