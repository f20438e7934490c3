#include "detail/lod_surfaces.h"

#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "citylod/core/io.h"

#include "detail/format_file.h"

namespace citylod::scheduler::detail
{
namespace
{

using OrderedJson = nlohmann::ordered_json;

constexpr const char* kFormat = "citylod-surfaces";

}  // namespace

Status write_lod_surfaces(const std::filesystem::path& path, std::span<const Mesh* const> meshes,
                          std::span<const std::span<const std::int32_t>> regions)
{
    OrderedJson lods = OrderedJson::array();
    for (std::size_t k = 0; k < meshes.size(); ++k)
    {
        const Mesh& mesh = *meshes[k];
        const Vec3d origin = mesh_origin(mesh);
        OrderedJson points = OrderedJson::array();
        for (const auto v : mesh.vertices())
        {
            const Vec3d p = mesh.point(v) + origin;
            for (int axis = 0; axis < 3; ++axis)
            {
                // -0 prints as "-0.0": keep the bytes independent of how a zero was reached.
                points.push_back(p[axis] == 0.0 ? 0.0 : p[axis]);
            }
        }
        OrderedJson faces = OrderedJson::array();
        for (const auto f : mesh.faces())
        {
            for (const auto v : mesh.fv_range(f))
            {
                faces.push_back(v.idx());
            }
        }
        OrderedJson region = OrderedJson::array();
        if (k < regions.size() && regions[k].size() == mesh.n_faces())
        {
            for (const std::int32_t r : regions[k])
            {
                region.push_back(r);
            }
        }
        lods.push_back({{"points", std::move(points)},
                        {"faces", std::move(faces)},
                        {"regions", std::move(region)}});
    }
    const OrderedJson document = {
        {"format", kFormat}, {"format_version", 1}, {"lods", std::move(lods)}};
    return write_file_atomic(path, document.dump() + "\n");
}

Result<std::vector<LodSurfaces>> read_lod_surfaces(const std::filesystem::path& path,
                                                   const Vec3d& origin)
{
    Result<OrderedJson> read = detail::read_format_file<OrderedJson>(path, kFormat);
    if (!read)
    {
        return read.status;
    }
    const OrderedJson& document = *read;
    if (!document.contains("lods") || !document["lods"].is_array())
    {
        return detail::format_error(path, "/lods", "missing or not an array");
    }
    std::vector<LodSurfaces> lods;
    for (std::size_t k = 0; k < document["lods"].size(); ++k)
    {
        const OrderedJson& lod = document["lods"][k];
        const std::string where = "/lods/" + std::to_string(k);
        if (!lod.is_object() || !lod.contains("points") || !lod["points"].is_array() ||
            !lod.contains("faces") || !lod["faces"].is_array() || !lod.contains("regions") ||
            !lod["regions"].is_array())
        {
            return detail::format_error(path, where, "needs the arrays points, faces and regions");
        }
        const OrderedJson& points = lod["points"];
        const OrderedJson& faces = lod["faces"];
        const OrderedJson& regions = lod["regions"];
        if (points.size() % 3 != 0 || faces.size() % 3 != 0 ||
            (!regions.empty() && regions.size() != faces.size() / 3))
        {
            return detail::format_error(
                path, where, "points and faces must come in threes, one region per face");
        }
        LodSurfaces out;
        const std::size_t vertex_count = points.size() / 3;
        for (std::size_t i = 0; i < vertex_count; ++i)
        {
            Vec3d p;
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                const OrderedJson& value = points[3 * i + axis];
                if (!value.is_number())
                {
                    return detail::format_error(
                        path, where + "/points/" + std::to_string(3 * i + axis), "not a number");
                }
                p[static_cast<int>(axis)] = value.get<double>();
            }
            out.mesh.add_vertex(p);
        }
        for (std::size_t f = 0; f < faces.size() / 3; ++f)
        {
            std::array<VertexHandle, 3> corners;
            for (std::size_t c = 0; c < 3; ++c)
            {
                const OrderedJson& value = faces[3 * f + c];
                if (!value.is_number_unsigned() || value.get<std::size_t>() >= vertex_count)
                {
                    return detail::format_error(path, where + "/faces/" + std::to_string(3 * f + c),
                                                "not a vertex index");
                }
                corners[c] = VertexHandle(value.get<int>());
            }
            if (!out.mesh.add_face(corners[0], corners[1], corners[2]).is_valid())
            {
                return detail::format_error(path, where + "/faces/" + std::to_string(3 * f),
                                            "face cannot be added (not manifold)");
            }
        }
        for (std::size_t f = 0; f < regions.size(); ++f)
        {
            if (!regions[f].is_number_integer())
            {
                return detail::format_error(path, where + "/regions/" + std::to_string(f),
                                            "not an integer");
            }
            out.face_region.push_back(regions[f].get<std::int32_t>());
        }
        out.mesh.update_normals();
        set_mesh_origin(out.mesh, origin);
        lods.push_back(std::move(out));
    }
    return lods;
}

}  // namespace citylod::scheduler::detail
