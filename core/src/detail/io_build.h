#pragma once
// The steps of build_mesh (soup -> cleaned triangle mesh), one file each.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "citylod/core/io.h"

namespace citylod::detail
{

using Triangle = std::array<std::uint32_t, 3>;

inline constexpr std::uint32_t kNoIndex = 0xFFFFFFFFU;

//! Positions in the local frame, computed when read from the world positions and the origin (a
//! copy of millions of points would cost more than the subtractions).
struct LocalPoints
{
    std::span<const Vec3d> world;
    Vec3d origin{0.0, 0.0, 0.0};

    [[nodiscard]] Vec3d operator[](std::size_t i) const { return world[i] - origin; }
    [[nodiscard]] std::size_t size() const { return world.size(); }
};

//! For each point, the lowest-index point with exactly the same position (itself if none);
//! \p welded counts the points merged away. -0 and +0 are the same position.
[[nodiscard]] std::vector<std::uint32_t> weld_exact(std::span<const Vec3d> points,
                                                    std::size_t& welded);

//! Merges the representatives of \p remap (remap[i] == i) that lie within \p tolerance of each
//! other, transitively, into the lowest index; updates remap and adds the merged points to \p
//! welded. Grid hashing with cells of the tolerance's size, so only neighbouring cells are
//! compared.
void weld_near(const LocalPoints& points, double tolerance, std::vector<std::uint32_t>& remap,
               std::size_t& welded);

//! Polygons -> triangles over welded indices: removes repeated consecutive corners, triangulates,
//! drops degenerate and duplicate faces (counted in \p report), keeps face order.
[[nodiscard]] std::vector<Triangle> clean_faces(const PolygonSoup& soup,
                                                std::span<const std::uint32_t> remap,
                                                const LocalPoints& points, LoadReport& report);

struct RepairedTopology
{
    std::vector<Triangle> triangles;  //!< consistently oriented, over the new vertex indices
    std::vector<std::uint32_t> vertex_source;  //!< new vertex -> vertex of the input triangles
    std::size_t edge_bound = 0;                //!< at least the number of edges of the result
    //! Twin of each half-edge 3 f + s (corner s to s + 1 of triangles[f]), kNoIndex on the
    //! boundary; empty when cut edges may have left faces adjacent that the repair did not link, in
    //! which case the assembly finds the twins itself.
    std::vector<std::uint32_t> twin;
};

//! Orients the faces of each component consistently (flipping the minority), cuts non-manifold
//! and non-orientable edges apart and splits every vertex into one copy per fan of faces, so that
//! the result is an oriented 2-manifold (with boundary) that OpenMesh accepts face by face.
//! Unreferenced vertices get no new index. Counts go to \p report.
[[nodiscard]] RepairedTopology repair_topology(std::span<const Triangle> triangles,
                                               std::size_t vertex_count, LoadReport& report);

//! The OpenMesh mesh of \p topology (points of vertex_source), face f = triangle f, with unit face
//! normals; appends to an empty \p mesh.
void assemble_mesh(const RepairedTopology& topology, const LocalPoints& points, Mesh& mesh,
                   LoadReport& report);

//! A soup checked, welded, cleaned and repaired: everything of build_mesh but the OpenMesh mesh.
struct CleanedTopology
{
    Vec3d origin{0.0, 0.0, 0.0};  //!< the mesh origin; local points are soup points - origin
    RepairedTopology topology;
};

//! The steps of build_mesh up to and including repair_topology, with its checks and errors.
[[nodiscard]] Status clean_and_repair(const PolygonSoup& soup, std::string_view name,
                                      const ReadOptions& options, LoadReport& report,
                                      CleanedTopology& out);

//! read_soup's back end: what build_cleaned_mesh would build, as a triangle list.
[[nodiscard]] Status build_cleaned_soup(const PolygonSoup& soup, std::string_view name,
                                        const ReadOptions& options, LoadedSoup& out);

//! build_mesh into \p out, whose report a parser may have started (format, materials ...). Filling
//! the caller's mesh in place matters: OpenMesh meshes have no move constructor, so every "move" of
//! a Mesh is a deep copy.
[[nodiscard]] Status build_cleaned_mesh(const PolygonSoup& soup, std::string_view name,
                                        const ReadOptions& options, LoadedMesh& out);

//! Runs \p fill on a fresh LoadedMesh inside the Result that is returned, so the mesh is never
//! copied.
template <class Fill>
Result<LoadedMesh> fill_in_place(Fill&& fill)
{
    Result<LoadedMesh> result(LoadedMesh{});
    Status status = fill(*result);
    if (!status)
    {
        result.status = std::move(status);
        result.value.reset();
    }
    return result;
}

}  // namespace citylod::detail
