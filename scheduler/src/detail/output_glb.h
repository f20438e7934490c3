#pragma once
//! \file output_glb.h
//! glTF 2.0 binary encoding of a building mesh, shared by write_glb and the 3D Tiles writer.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "citylod/scheduler/output_3dtiles.h"

#include "detail/output_surfaces.h"

namespace citylod::scheduler::detail
{

//! Triangles ready for glTF: positions already in glTF axes (Y up), one index list per surface
//! class (the material), counter-clockwise seen from outside.
struct GlbMesh
{
    std::string name;
    std::vector<std::array<double, 3>> positions;
    std::array<std::vector<std::uint32_t>, 4> indices;  //!< by SurfaceClass
};

//! Positions of \p mesh (as \p to_gltf maps them, in order of vertex index) and its triangles
//! split by the classes of \p surfaces, reversed when surfaces.flipped. Unused vertices dropped.
template <class ToGltf>
GlbMesh make_glb_mesh(const Mesh& mesh, const SurfaceSet& surfaces, std::string name,
                      ToGltf&& to_gltf)
{
    GlbMesh out;
    out.name = std::move(name);
    std::vector<std::uint32_t> remap(mesh.n_vertices(), UINT32_MAX);
    for (const auto face : mesh.faces())
    {
        std::array<std::uint32_t, 3> corner{};
        int k = 0;
        for (const auto v : mesh.fv_range(face))
        {
            auto& slot = remap[static_cast<std::size_t>(v.idx())];
            if (slot == UINT32_MAX)
            {
                slot = static_cast<std::uint32_t>(out.positions.size());
                out.positions.push_back(to_gltf(v));
            }
            corner[static_cast<std::size_t>(k++)] = slot;
        }
        if (surfaces.flipped)
        {
            std::swap(corner[1], corner[2]);
        }
        auto& list = out.indices[static_cast<std::size_t>(
            surfaces.face_class[static_cast<std::size_t>(face.idx())])];
        list.insert(list.end(), corner.begin(), corner.end());
    }
    return out;
}

//! The .glb bytes (tinygltf), KHR_mesh_quantization positions when options.quantize.
[[nodiscard]] std::string encode_glb(const GlbMesh& mesh, const GlbOptions& options);

}  // namespace citylod::scheduler::detail
