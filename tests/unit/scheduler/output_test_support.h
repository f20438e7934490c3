#pragma once
// Shared by the output tests: synthetic simplified buildings, external validator lookup, a
// minimal GLB reader (independent of the writer's glTF library).

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/metrics.h"
#include "citylod/core/simplify.h"
#include "citylod/scheduler/building_output.h"
#include "citylod/synth/building.h"
#include "citylod/tiler/city.h"

#include "cli_runner.h"

namespace citylod::testing
{

// One simplified synthetic building: the LOD meshes and region ids the outputs point into.
struct SimplifiedBuilding
{
    std::string id;
    std::vector<std::pair<std::string, std::string>> attributes;
    Mesh input;
    std::vector<Mesh> meshes;                        // finest first
    std::vector<std::vector<std::int32_t>> regions;  // parallel to meshes
    std::vector<scheduler::LodError> errors;

    [[nodiscard]] scheduler::BuildingOutput output() const
    {
        scheduler::BuildingOutput out;
        out.id = id;
        out.attributes = attributes;
        for (std::size_t k = 0; k < meshes.size(); ++k)
        {
            scheduler::LodOutput lod;
            lod.mesh = &meshes[k];
            lod.face_region = regions[k];
            lod.error = errors[k];
            out.lods.push_back(lod);
        }
        return out;
    }
};

// The outputs the city writers take, pointing into \p buildings (which must outlive them).
inline std::vector<scheduler::BuildingOutput> outputs_of(
    const std::vector<SimplifiedBuilding>& buildings)
{
    std::vector<scheduler::BuildingOutput> out;
    out.reserve(buildings.size());
    for (const SimplifiedBuilding& building : buildings)
    {
        out.push_back(building.output());
    }
    return out;
}

// synth -> core simplify with an LOD chain (0.2 of the vertices, then the paper's automatic
// target); the building is moved to \p offset (mesh origin) and its errors measured.
inline SimplifiedBuilding make_simplified(const std::string& id, synth::Shape shape,
                                          std::uint64_t seed, const Vec3d& offset)
{
    synth::BuildingSpec spec;
    spec.shape = shape;
    spec.edge_length_m = 1.0;
    spec.noise_ratio = 0.05;
    spec.seed = seed;
    synth::SyntheticBuilding synthetic = synth::make_building(spec);
    SimplifiedBuilding building;
    building.id = id;
    building.attributes = {{"identificatie", id}, {"bouwjaar", "1931"}};
    set_mesh_origin(synthetic.noisy, offset);
    building.input = synthetic.noisy;
    Mesh mesh = synthetic.noisy;
    const std::vector<LodTarget> lods{{LodTarget::Kind::ratio, 0.2},
                                      {LodTarget::Kind::automatic, 0.0}};
    Result<SimplifyReport> report = simplify(mesh, {}, lods);
    EXPECT_TRUE(report.ok()) << report.status.detail;
    if (!report.ok())
    {
        return building;
    }
    ErrorParams params;
    params.min_samples = 2000;
    for (LodSnapshot& snapshot : report->collapse.lods)
    {
        Result<SurfaceError> error = measure_surface_error(building.input, snapshot.mesh, params);
        EXPECT_TRUE(error.ok()) << error.status.detail;
        building.errors.push_back(error.ok() ? scheduler::LodError{error->reference_to_result.mean,
                                                                   error->reference_to_result.rms,
                                                                   error->hausdorff}
                                             : scheduler::LodError{});
        building.meshes.push_back(std::move(snapshot.mesh));
        building.regions.push_back(std::move(snapshot.face_region));
    }
    return building;
}

inline tiler::GeoReference rd_georef()
{
    tiler::GeoReference georef;
    georef.crs = "EPSG:7415";
    georef.epsg = 7415;
    georef.origin = {85000.0, 446000.0, 0.0};
    return georef;
}

inline std::filesystem::path temp_dir(const std::string& name)
{
    const auto dir = std::filesystem::temp_directory_path() /
                     ("citylod_out_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

// Removes a test's output folder, unless CITYLOD_KEEP_TEST_OUTPUT is set (to look at it).
inline void cleanup(const std::filesystem::path& dir)
{
    if (std::getenv("CITYLOD_KEEP_TEST_OUTPUT") == nullptr)
    {
        std::filesystem::remove_all(dir);
    }
}

inline std::filesystem::path schema_dir()
{
    return std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "schemas";
}

// A python3 that can import jsonschema (PATH first, then Debian's), or empty.
inline std::string python_with_jsonschema()
{
    for (const char* candidate : {"python3", "/usr/bin/python3"})
    {
        const CommandResult probe =
            shell(std::string(candidate) + " -c 'import jsonschema' >/dev/null");
        if (probe.exit_code == 0)
        {
            return candidate;
        }
    }
    return {};
}

// The folder holding node_modules/gltf-validator (scripts/install-gltf-validator.sh), or empty.
inline std::string gltf_validator_dir()
{
    std::vector<std::filesystem::path> candidates;
    if (const char* env = std::getenv("GLTF_VALIDATOR_DIR"))
    {
        candidates.emplace_back(env);
    }
    if (const char* cache = std::getenv("XDG_CACHE_HOME"))
    {
        candidates.push_back(std::filesystem::path(cache) / "citylod" / "gltf-validator");
    }
    if (const char* home = std::getenv("HOME"))
    {
        candidates.push_back(std::filesystem::path(home) / ".cache" / "citylod" / "gltf-validator");
    }
    for (const auto& dir : candidates)
    {
        if (std::filesystem::exists(dir / "node_modules" / "gltf-validator" / "package.json"))
        {
            return dir.string();
        }
    }
    return {};
}

// A GLB read back: its JSON and the positions of mesh 0 (decoded, glTF axes, node transform
// of a quantised mesh applied).
struct GlbContents
{
    nlohmann::json json;
    std::vector<std::array<double, 3>> positions;
    std::size_t triangles = 0;
    std::string error;
};

// A GLB's two chunks, unchecked beyond the container: the JSON parsed, the BIN chunk located.
struct GlbChunks
{
    std::string bytes;  // the whole file
    nlohmann::json json;
    std::size_t bin = 0;  // where the BIN chunk's data starts in bytes
    std::string error;
};

inline GlbChunks read_glb_chunks(const std::filesystem::path& path)
{
    GlbChunks glb;
    glb.bytes = read_text(path);
    const std::string& bytes = glb.bytes;
    const auto u32 = [&](std::size_t offset)
    {
        std::uint32_t v = 0;
        std::memcpy(&v, bytes.data() + offset, 4);
        return v;
    };
    if (bytes.size() < 28 || bytes.compare(0, 4, "glTF") != 0 || u32(4) != 2 ||
        u32(8) != bytes.size())
    {
        glb.error = "bad GLB header";
        return glb;
    }
    const std::uint32_t json_length = u32(12);
    if (u32(16) != 0x4E4F534Au || 20 + json_length + 8 > bytes.size())
    {
        glb.error = "bad JSON chunk";
        return glb;
    }
    glb.json = nlohmann::json::parse(bytes.substr(20, json_length), nullptr, false);
    glb.bin = 20 + json_length + 8;
    if (glb.json.is_discarded() || u32(20 + json_length + 4) != 0x004E4942u)
    {
        glb.error = "bad JSON or no BIN chunk";
    }
    return glb;
}

inline GlbContents read_glb(const std::filesystem::path& path)
{
    GlbChunks chunks = read_glb_chunks(path);
    GlbContents glb;
    glb.json = std::move(chunks.json);
    glb.error = std::move(chunks.error);
    if (!glb.error.empty())
    {
        return glb;
    }
    const std::string& bytes = chunks.bytes;
    const std::size_t bin = chunks.bin;
    const auto& primitive = glb.json["meshes"][0]["primitives"][0];
    const auto& accessor = glb.json["accessors"][primitive["attributes"]["POSITION"].get<int>()];
    const auto& view = glb.json["bufferViews"][accessor["bufferView"].get<int>()];
    const std::size_t start = bin + view.value("byteOffset", std::size_t{0}) +
                              accessor.value("byteOffset", std::size_t{0});
    const int type = accessor["componentType"].get<int>();
    const std::size_t stride =
        view.value("byteStride", static_cast<std::size_t>(type == 5126 ? 12 : 6));
    std::array<double, 3> scale{1.0, 1.0, 1.0};
    std::array<double, 3> translation{0.0, 0.0, 0.0};
    const auto& node = glb.json["nodes"][0];
    if (node.contains("scale"))
    {
        scale = node["scale"].get<std::array<double, 3>>();
    }
    if (node.contains("translation"))
    {
        translation = node["translation"].get<std::array<double, 3>>();
    }
    const std::size_t count = accessor["count"].get<std::size_t>();
    for (std::size_t i = 0; i < count; ++i)
    {
        std::array<double, 3> p{};
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            const std::size_t at = start + i * stride;
            if (type == 5126)
            {
                float f = 0.0f;
                std::memcpy(&f, bytes.data() + at + axis * 4, 4);
                p[axis] = f;
            }
            else
            {
                std::int16_t s = 0;
                std::memcpy(&s, bytes.data() + at + axis * 2, 2);
                p[axis] = std::max(static_cast<double>(s) / 32767.0, -1.0);
            }
            p[axis] = translation[axis] + scale[axis] * p[axis];
        }
        glb.positions.push_back(p);
    }
    for (const auto& prim : glb.json["meshes"][0]["primitives"])
    {
        glb.triangles +=
            glb.json["accessors"][prim["indices"].get<int>()]["count"].get<std::size_t>() / 3;
    }
    return glb;
}

}  // namespace citylod::testing
