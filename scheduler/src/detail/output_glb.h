#pragma once
//! \file output_glb.h
//! glTF 2.0 binary encoding of a building mesh, shared by write_glb and the 3D Tiles writer.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "citylod/config/run_config.h"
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

//! The .glb bytes (tinygltf), KHR_mesh_quantization positions when options.quantize, every
//! buffer view in EXT_meshopt_compression when options.meshopt. With either, the vertices are
//! stored in the order the index stream first uses them (what the index codec compresses best)
//! and each triangle's corners as the codec returns them, so both modes hold the same bytes.
//! \return bad_params when the meshopt encoder refuses the layout (a bug, never a data problem).
[[nodiscard]] Result<std::string> encode_glb(const GlbMesh& mesh, const GlbOptions& options);

//! The GLB options of a run's `output.glb_compression`.
[[nodiscard]] GlbOptions glb_options(config::GlbCompression compression);

}  // namespace citylod::scheduler::detail
