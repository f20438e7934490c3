#pragma once
// Assembling a building (or a remainder) from triangles of several tiles: vertices are merged by
// their exact position (the seam weld and the canonical cut points make shared vertices equal bit
// for bit), locked positions are remembered, and core's mesh builder makes the mesh.

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "citylod/core/io.h"
#include "citylod/tiler/city.h"

namespace citylod::tiler::detail
{

struct PositionKey
{
    std::uint64_t x, y, z;
    bool operator==(const PositionKey& other) const
    {
        return x == other.x && y == other.y && z == other.z;
    }
};

struct PositionHash
{
    std::size_t operator()(const PositionKey& k) const;
};

[[nodiscard]] PositionKey position_key(const Vec3d& p);

class BuildingSoup
{
public:
    void add_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c);
    //! Marks a position as shared with another output: a vertex there will be locked.
    void lock(const Vec3d& p);
    [[nodiscard]] std::size_t face_count() const { return indices_.size() / 3; }

    //! The mesh, its points relative to a metre-rounded local origin; mesh_origin = that origin +
    //! \p crs_offset (the georeference origin), so it is a CRS position. \p allow_empty gives an
    //! empty mesh instead of an empty_mesh error.
    [[nodiscard]] Result<BuildingMesh> finish(const std::string& name,
                                              const std::array<double, 3>& crs_offset,
                                              bool allow_empty) const;

private:
    std::uint32_t vertex(const Vec3d& p);

    std::vector<Vec3d> points_;
    std::vector<std::uint32_t> indices_;
    std::unordered_map<PositionKey, std::uint32_t, PositionHash> index_;
    std::unordered_set<PositionKey, PositionHash> locked_;
};

}  // namespace citylod::tiler::detail
