#include "detail/output_glb.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <tiny_gltf.h>

#include "citylod/core/io.h"

#include "detail/meshopt_encode.h"

namespace citylod::scheduler
{
namespace detail
{
namespace
{

// Colours of the surface classes (linear RGB), so roofs and walls read apart without normals.
constexpr std::array<std::array<double, 4>, 4> kColours = {{
    {0.62, 0.20, 0.14, 1.0},  // roof
    {0.85, 0.83, 0.78, 1.0},  // wall
    {0.35, 0.35, 0.35, 1.0},  // ground
    {0.55, 0.58, 0.66, 1.0},  // outer ceiling
}};

constexpr std::array<const char*, 4> kMaterialNames = {"roof", "wall", "ground", "outer_ceiling"};

void append_bytes(std::vector<unsigned char>& buffer, const void* data, std::size_t size)
{
    const auto* bytes = static_cast<const unsigned char*>(data);
    buffer.insert(buffer.end(), bytes, bytes + size);
}

void pad_to_4(std::vector<unsigned char>& buffer)
{
    while (buffer.size() % 4 != 0)
    {
        buffer.push_back(0);
    }
}

int add_view(tinygltf::Model& model, std::size_t offset, std::size_t length, std::size_t stride,
             int target)
{
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = length;
    view.byteStride = stride;
    view.target = target;
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
}

// Positions as floats; returns the accessor.
int add_float_positions(tinygltf::Model& model, std::vector<unsigned char>& buffer,
                        const GlbMesh& mesh)
{
    std::array<double, 3> low{INFINITY, INFINITY, INFINITY};
    std::array<double, 3> high{-INFINITY, -INFINITY, -INFINITY};
    const std::size_t offset = buffer.size();
    for (const auto& p : mesh.positions)
    {
        std::array<float, 3> f{};
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            f[axis] = static_cast<float>(p[axis]);
            // The bounds must be those of the stored floats, or the validator flags them.
            low[axis] = std::min(low[axis], static_cast<double>(f[axis]));
            high[axis] = std::max(high[axis], static_cast<double>(f[axis]));
        }
        append_bytes(buffer, f.data(), sizeof(f));
    }
    tinygltf::Accessor accessor;
    accessor.bufferView =
        add_view(model, offset, buffer.size() - offset, 0, TINYGLTF_TARGET_ARRAY_BUFFER);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.type = TINYGLTF_TYPE_VEC3;
    accessor.count = mesh.positions.size();
    accessor.minValues.assign(low.begin(), low.end());
    accessor.maxValues.assign(high.begin(), high.end());
    model.accessors.push_back(accessor);
    return static_cast<int>(model.accessors.size()) - 1;
}

// KHR_mesh_quantization: normalised int16 in [-1, 1] per axis, the node's scale and translation
// map them back. Each vertex padded to 8 bytes (attributes must be 4-byte aligned).
int add_quantised_positions(tinygltf::Model& model, std::vector<unsigned char>& buffer,
                            const GlbMesh& mesh, tinygltf::Node& node)
{
    std::array<double, 3> low{INFINITY, INFINITY, INFINITY};
    std::array<double, 3> high{-INFINITY, -INFINITY, -INFINITY};
    for (const auto& p : mesh.positions)
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            low[axis] = std::min(low[axis], p[axis]);
            high[axis] = std::max(high[axis], p[axis]);
        }
    }
    std::array<double, 3> centre{};
    std::array<double, 3> half{};
    for (std::size_t axis = 0; axis < 3; ++axis)
    {
        centre[axis] = 0.5 * (low[axis] + high[axis]);
        half[axis] = 0.5 * (high[axis] - low[axis]);
        if (!(half[axis] > 0.0))
        {
            half[axis] = 1.0;
        }
    }
    std::array<double, 3> qlow{INFINITY, INFINITY, INFINITY};
    std::array<double, 3> qhigh{-INFINITY, -INFINITY, -INFINITY};
    const std::size_t offset = buffer.size();
    for (const auto& p : mesh.positions)
    {
        std::array<std::int16_t, 4> q{0, 0, 0, 0};
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            const double unit = std::clamp((p[axis] - centre[axis]) / half[axis], -1.0, 1.0);
            q[axis] = static_cast<std::int16_t>(std::lround(unit * 32767.0));
            // Bounds of a normalised accessor are its stored integers (the validator checks).
            qlow[axis] = std::min(qlow[axis], static_cast<double>(q[axis]));
            qhigh[axis] = std::max(qhigh[axis], static_cast<double>(q[axis]));
        }
        append_bytes(buffer, q.data(), sizeof(q));
    }
    tinygltf::Accessor accessor;
    accessor.bufferView =
        add_view(model, offset, buffer.size() - offset, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_SHORT;
    accessor.normalized = true;
    accessor.type = TINYGLTF_TYPE_VEC3;
    accessor.count = mesh.positions.size();
    accessor.minValues.assign(qlow.begin(), qlow.end());
    accessor.maxValues.assign(qhigh.begin(), qhigh.end());
    model.accessors.push_back(accessor);
    node.translation.assign(centre.begin(), centre.end());
    node.scale.assign(half.begin(), half.end());
    model.extensionsUsed.push_back("KHR_mesh_quantization");
    model.extensionsRequired.push_back("KHR_mesh_quantization");
    return static_cast<int>(model.accessors.size()) - 1;
}

// \p mesh with its vertices renumbered in order of first use by the concatenated index lists,
// and each triangle's corners rotated as the meshopt triangle codec returns them, so the
// compressed file decodes to the bytes of the quantised one.
GlbMesh in_stream_order(const GlbMesh& mesh)
{
    GlbMesh out;
    out.name = mesh.name;
    std::vector<std::uint32_t> remap(mesh.positions.size(), UINT32_MAX);
    for (std::size_t surface = 0; surface < mesh.indices.size(); ++surface)
    {
        for (const std::uint32_t index : mesh.indices[surface])
        {
            if (remap[index] == UINT32_MAX)
            {
                remap[index] = static_cast<std::uint32_t>(out.positions.size());
                out.positions.push_back(mesh.positions[index]);
            }
            out.indices[surface].push_back(remap[index]);
        }
    }
    std::vector<std::uint32_t> stream;
    for (const auto& list : out.indices)
    {
        stream.insert(stream.end(), list.begin(), list.end());
    }
    std::vector<std::uint32_t> rotated;
    (void)meshopt_encode_triangles(stream, &rotated);
    auto from = rotated.begin();
    for (auto& list : out.indices)
    {
        std::copy(from, from + static_cast<std::ptrdiff_t>(list.size()), list.begin());
        from += static_cast<std::ptrdiff_t>(list.size());
    }
    return out;
}

}  // namespace

GlbOptions glb_options(config::GlbCompression compression)
{
    GlbOptions options;
    options.quantize = compression != config::GlbCompression::none;
    options.meshopt = compression == config::GlbCompression::meshopt;
    return options;
}

Result<std::string> encode_glb(const GlbMesh& source, const GlbOptions& options)
{
    const bool compressed = options.quantize || options.meshopt;
    const GlbMesh reordered = compressed ? in_stream_order(source) : GlbMesh{};
    const GlbMesh& mesh = compressed ? reordered : source;
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "citylod";
    std::vector<unsigned char> buffer;
    tinygltf::Node node;
    node.name = mesh.name;
    const int positions = options.quantize ? add_quantised_positions(model, buffer, mesh, node)
                                           : add_float_positions(model, buffer, mesh);
    pad_to_4(buffer);
    const std::size_t index_offset = buffer.size();
    for (const auto& list : mesh.indices)
    {
        append_bytes(buffer, list.data(), list.size() * sizeof(std::uint32_t));
    }
    const int index_view = add_view(model, index_offset, buffer.size() - index_offset, 0,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Mesh gltf_mesh;
    gltf_mesh.name = mesh.name;
    std::size_t first = 0;
    for (std::size_t surface = 0; surface < mesh.indices.size(); ++surface)
    {
        const auto& list = mesh.indices[surface];
        if (list.empty())
        {
            continue;
        }
        tinygltf::Material material;
        material.name = kMaterialNames[surface];
        material.pbrMetallicRoughness.baseColorFactor.assign(kColours[surface].begin(),
                                                             kColours[surface].end());
        material.pbrMetallicRoughness.metallicFactor = 0.0;
        material.pbrMetallicRoughness.roughnessFactor = 0.9;
        model.materials.push_back(material);

        tinygltf::Accessor accessor;
        accessor.bufferView = index_view;
        accessor.byteOffset = first * sizeof(std::uint32_t);
        accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        accessor.type = TINYGLTF_TYPE_SCALAR;
        accessor.count = list.size();
        const auto [low, high] = std::minmax_element(list.begin(), list.end());
        accessor.minValues = {static_cast<double>(*low)};
        accessor.maxValues = {static_cast<double>(*high)};
        model.accessors.push_back(accessor);

        tinygltf::Primitive primitive;
        primitive.attributes["POSITION"] = positions;
        primitive.indices = static_cast<int>(model.accessors.size()) - 1;
        primitive.material = static_cast<int>(model.materials.size()) - 1;
        primitive.mode = TINYGLTF_MODE_TRIANGLES;
        gltf_mesh.primitives.push_back(primitive);
        first += list.size();
    }
    model.meshes.push_back(gltf_mesh);
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    tinygltf::Buffer gltf_buffer;
    gltf_buffer.data = std::move(buffer);
    model.buffers.push_back(std::move(gltf_buffer));

    std::ostringstream stream;
    tinygltf::TinyGLTF writer;
    writer.WriteGltfSceneToStream(&model, stream, false, true);
    if (options.meshopt)
    {
        return meshopt_compress_glb(stream.str());
    }
    return stream.str();
}

}  // namespace detail

Status write_glb(const Mesh& mesh, std::span<const std::int32_t> face_region,
                 const std::filesystem::path& path, const GlbOptions& options)
{
    Status status = detail::check_surface_params(options.surfaces);
    if (!status.ok())
    {
        return status;
    }
    LodOutput lod;
    lod.mesh = &mesh;
    lod.face_region = face_region;
    status = detail::check_lod(lod, path.string());
    if (!status.ok())
    {
        return status;
    }
    const detail::SurfaceSet surfaces =
        detail::build_surfaces(lod, bounding_box(mesh).min[2], options.surfaces);
    const detail::GlbMesh glb =
        detail::make_glb_mesh(mesh, surfaces, path.stem().string(),
                              [&](VertexHandle v)
                              {
                                  const Vec3d& p = mesh.point(v);
                                  return std::array<double, 3>{p[0], p[2], -p[1]};
                              });
    const Result<std::string> bytes = detail::encode_glb(glb, options);
    if (!bytes)
    {
        return bytes.status;
    }
    return write_file_atomic(path, *bytes);
}

}  // namespace citylod::scheduler
