#pragma once
// A mesh flattened for the metrics: its triangles and vertices in a common frame, the running sum
// of the triangle areas for area-uniform sampling, and the deterministic sample generator.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::detail
{

struct FlatSurface
{
    std::vector<std::array<Vec3d, 3>> triangles;
    std::vector<Vec3d> vertices;          //!< non-deleted vertices that have a face
    std::vector<double> cumulative_area;  //!< cumulative_area[t] = area of triangles 0..t
    [[nodiscard]] double area() const
    {
        return cumulative_area.empty() ? 0.0 : cumulative_area.back();
    }
};

//! Flattens \p mesh with every point moved by \p shift (the mesh's origin minus the common frame's
//! origin). \return empty_mesh or invalid_geometry with \p name in the detail.
[[nodiscard]] Status flatten_surface(const Mesh& mesh, const Vec3d& shift, std::string_view name,
                                     FlatSurface& surface);

//! splitmix64 (S. Vigna): as a counter-based generator, the k-th output is a pure function of the
//! seed and k, so a sample depends on its index only, never on which thread draws it.
[[nodiscard]] inline std::uint64_t splitmix64_at(std::uint64_t seed, std::uint64_t k)
{
    std::uint64_t z = seed + (k + 1) * 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31U);
}

//! Uniform in [0, 1) with 53 random bits.
[[nodiscard]] inline double unit_interval(std::uint64_t bits)
{
    return static_cast<double>(bits >> 11U) * 0x1.0p-53;
}

//! Sample \p index of \p count area-uniform samples of \p surface (area > 0), drawn from
//! \p stream. Stratified along the cumulative area: sample i falls in the i-th of count equal
//! slices of the total area, so each triangle gets its area's share of samples to within one,
//! and consecutive samples lie on the same or neighbouring triangles (cheap queries).
[[nodiscard]] Vec3d area_sample(const FlatSurface& surface, std::size_t index, std::size_t count,
                                std::uint64_t stream, std::uint32_t* triangle = nullptr);

}  // namespace citylod::detail
