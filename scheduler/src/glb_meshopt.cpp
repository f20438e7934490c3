// EXT_meshopt_compression applied to a finished GLB: every buffer view is replaced by its
// compressed stream. Done on the serialized file rather than inside the tinygltf model because
// the layout the extension needs (views pointing at a buffer without data, the compressed bytes
// in the binary chunk) is one tinygltf's GLB writer cannot express.
//
// Required, without an uncompressed fallback copy: a copy would make the file larger than the
// quantised one it compresses, and the loaders that read 3D Tiles (CesiumJS, three.js with its
// MeshoptDecoder, Babylon.js, gltfpack's consumers) decode the extension.
#include <cstring>

#include <nlohmann/json.hpp>

#include "detail/meshopt_encode.h"

namespace citylod::scheduler::detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

constexpr std::uint32_t kJsonChunk = 0x4E4F534Au;
constexpr std::uint32_t kBinChunk = 0x004E4942u;
constexpr int kElementArrayBuffer = 34963;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;

std::uint32_t read_u32(std::string_view bytes, std::size_t offset)
{
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + offset, 4);
    return v;
}

void append_u32(std::string& out, std::uint32_t v)
{
    char bytes[4];
    std::memcpy(bytes, &v, 4);
    out.append(bytes, 4);
}

std::size_t component_size(int type)
{
    switch (type)
    {
        case 5120:  // BYTE
        case 5121:  // UNSIGNED_BYTE
            return 1;
        case 5122:  // SHORT
        case kUnsignedShort:
            return 2;
        default:  // UNSIGNED_INT, FLOAT
            return 4;
    }
}

std::size_t components(const std::string& type)
{
    if (type == "SCALAR")
    {
        return 1;
    }
    if (type == "VEC2")
    {
        return 2;
    }
    if (type == "VEC3")
    {
        return 3;
    }
    return type == "VEC4" || type == "MAT2" ? 4 : type == "MAT3" ? 9 : 16;
}

Status misfit(std::size_t view, const std::string& why)
{
    return Status::error(Errc::bad_params,
                         "meshopt: bufferViews/" + std::to_string(view) + ": " + why);
}

}  // namespace

Result<std::string> meshopt_compress_glb(std::string_view glb)
{
    if (glb.size() < 28 || glb.substr(0, 4) != "glTF" ||
        std::size_t{read_u32(glb, 12)} + 28 > glb.size() || read_u32(glb, 16) != kJsonChunk)
    {
        return Status::error(Errc::bad_params, "meshopt: not a GLB with a JSON chunk");
    }
    const std::size_t json_length = read_u32(glb, 12);
    const std::size_t bin_at = 20 + json_length;
    if (bin_at + 8 > glb.size() || read_u32(glb, bin_at + 4) != kBinChunk ||
        bin_at + 8 + std::size_t{read_u32(glb, bin_at)} > glb.size())
    {
        return Status::error(Errc::bad_params, "meshopt: no binary chunk");
    }
    const std::string_view bin = glb.substr(bin_at + 8, read_u32(glb, bin_at));
    OrderedJson json = OrderedJson::parse(glb.substr(20, json_length), nullptr, false);
    if (json.is_discarded() || !json.is_object())
    {
        return Status::error(Errc::bad_params, "meshopt: the JSON chunk is not a JSON object");
    }
    if (json["buffers"].size() != 1)
    {
        return Status::error(Errc::bad_params, "meshopt: expected one buffer");
    }
    const std::size_t uncompressed = json["buffers"][0]["byteLength"].get<std::size_t>();

    std::string packed;
    auto& views = json["bufferViews"];
    for (std::size_t i = 0; i < views.size(); ++i)
    {
        auto& view = views[i];
        const std::size_t offset = view.value("byteOffset", std::size_t{0});
        const std::size_t length = view["byteLength"].get<std::size_t>();
        const OrderedJson* accessor = nullptr;
        for (const auto& candidate : json["accessors"])
        {
            if (candidate.value("bufferView", -1) == static_cast<int>(i))
            {
                accessor = &candidate;
                break;
            }
        }
        if (accessor == nullptr || offset + length > bin.size() || length == 0)
        {
            return misfit(i, "no accessor or out of the buffer");
        }
        const auto* bytes = reinterpret_cast<const unsigned char*>(bin.data() + offset);
        const int type = (*accessor)["componentType"].get<int>();
        std::vector<unsigned char> encoded;
        std::size_t stride = 0;
        std::string mode;
        if (view.value("target", 0) == kElementArrayBuffer)
        {
            if (type != kUnsignedInt && type != kUnsignedShort)
            {
                return misfit(i, "indices must be 16 or 32 bits");
            }
            stride = component_size(type);
            if (length % (3 * stride) != 0)
            {
                return misfit(i, "not a triangle list");
            }
            std::vector<std::uint32_t> indices(length / stride);
            for (std::size_t k = 0; k < indices.size(); ++k)
            {
                std::uint32_t v = 0;
                std::memcpy(&v, bytes + k * stride, stride);  // little endian, like glTF
                indices[k] = v;
            }
            std::vector<std::uint32_t> decoded;
            encoded = meshopt_encode_triangles(indices, &decoded);
            if (decoded != indices)
            {
                return misfit(i, "triangles not in the rotation the codec stores");
            }
            mode = "TRIANGLES";
        }
        else
        {
            stride = view.value("byteStride", std::size_t{0});
            if (stride == 0)
            {
                stride = component_size(type) * components((*accessor)["type"].get<std::string>());
            }
            if (stride % 4 != 0 || stride > 256 || length % stride != 0)
            {
                return misfit(i, "attribute stride " + std::to_string(stride) +
                                     " is not a multiple of 4 up to 256");
            }
            encoded = meshopt_encode_attributes({bytes, length}, stride);
            mode = "ATTRIBUTES";
        }
        while (packed.size() % 4 != 0)
        {
            packed.push_back('\0');
        }
        OrderedJson extension = OrderedJson::object();
        extension["buffer"] = 0;
        extension["byteOffset"] = packed.size();
        extension["byteLength"] = encoded.size();
        extension["byteStride"] = stride;
        extension["mode"] = mode;
        extension["count"] = length / stride;
        packed.append(reinterpret_cast<const char*>(encoded.data()), encoded.size());
        view["buffer"] = 1;
        view["extensions"]["EXT_meshopt_compression"] = extension;
    }
    json["buffers"][0]["byteLength"] = packed.size();
    OrderedJson placeholder = OrderedJson::object();
    placeholder["byteLength"] = uncompressed;
    placeholder["extensions"]["EXT_meshopt_compression"]["fallback"] = true;
    json["buffers"].push_back(placeholder);
    for (const char* list : {"extensionsUsed", "extensionsRequired"})
    {
        json[list].push_back("EXT_meshopt_compression");
    }

    std::string text = json.dump();
    while (text.size() % 4 != 0)
    {
        text.push_back(' ');
    }
    while (packed.size() % 4 != 0)
    {
        packed.push_back('\0');
    }
    std::string out = "glTF";
    append_u32(out, 2);
    append_u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + packed.size()));
    append_u32(out, static_cast<std::uint32_t>(text.size()));
    append_u32(out, kJsonChunk);
    out += text;
    append_u32(out, static_cast<std::uint32_t>(packed.size()));
    append_u32(out, kBinChunk);
    out += packed;
    return out;
}

}  // namespace citylod::scheduler::detail
