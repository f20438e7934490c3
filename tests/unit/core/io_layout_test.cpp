// The record functions of io_layout.h give write_mesh's bytes, so a file streamed piece by piece
// with them (the scheduler's whole-run mesh) is the file write_mesh would write; and temp_path_for
// gives the sibling names every atomic writer uses.

#include "citylod/core/io_layout.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

// Two triangles with digits that a short decimal would lose, and a negative coordinate.
Mesh layout_test_mesh()
{
    Mesh mesh;
    const auto a = mesh.add_vertex({391234.56789123, 5812345.6789123, 43.210987});
    const auto b = mesh.add_vertex({391235.1, 5812345.0000001, -0.3});
    const auto c = mesh.add_vertex({391234.0, 5812346.25, 1e-7});
    const auto d = mesh.add_vertex({391236.5, 5812347.75, 12.0});
    mesh.add_face(a, b, c);
    mesh.add_face(b, d, c);
    return mesh;
}

// The file's bytes rebuilt from the records, in the mesh's vertex and face order.
std::string layout_bytes(const Mesh& mesh, MeshFormat format, bool binary,
                         const std::int32_t* regions = nullptr)
{
    std::string out;
    if (format == MeshFormat::obj)
    {
        append_obj_header(out, mesh.n_vertices(), mesh.n_faces());
    }
    else
    {
        append_ply_header(out, {.binary = binary,
                                .vertices = mesh.n_vertices(),
                                .faces = mesh.n_faces(),
                                .face_region = regions != nullptr});
    }
    for (auto v : mesh.vertices())
    {
        if (format == MeshFormat::obj)
        {
            append_obj_vertex(out, mesh.point(v));
        }
        else
        {
            append_ply_vertex(out, binary, mesh.point(v));
        }
    }
    for (auto f : mesh.faces())
    {
        std::array<std::size_t, 3> corners{};
        std::size_t k = 0;
        for (auto v : f.vertices())
        {
            corners[k++] = static_cast<std::size_t>(v.idx());
        }
        if (format == MeshFormat::obj)
        {
            append_obj_face(out, corners);
        }
        else
        {
            append_ply_face(out, binary, corners, regions != nullptr ? &regions[f.idx()] : nullptr);
        }
    }
    return out;
}

TEST(IoLayout, RecordsRebuildWriteMeshBytes)
{
    const io_test::ScratchDir dir;
    const Mesh mesh = layout_test_mesh();
    const std::array<std::int32_t, 2> regions{-1, 7};
    struct Case
    {
        const char* file;
        MeshFormat format;
        bool binary;
        bool with_regions;
    };
    for (const Case& c :
         {Case{"a.obj", MeshFormat::obj, false, false},
          Case{"b.ply", MeshFormat::ply, false, false}, Case{"c.ply", MeshFormat::ply, true, false},
          Case{"d.ply", MeshFormat::ply, false, true}, Case{"e.ply", MeshFormat::ply, true, true}})
    {
        WriteOptions options{.binary = c.binary};
        if (c.with_regions)
        {
            options.face_region = regions;
        }
        ASSERT_TRUE(write_mesh(mesh, dir / c.file, options).ok()) << c.file;
        EXPECT_EQ(io_test::read_all(dir / c.file),
                  layout_bytes(mesh, c.format, c.binary, c.with_regions ? regions.data() : nullptr))
            << c.file;
    }
}

TEST(TempPathFor, IsAHiddenSiblingNamedAfterItsTargetAndNewOnEveryCall)
{
    const std::filesystem::path target = std::filesystem::path("out") / "city" / "lod0.ply";
    std::set<std::string> names;
    for (int attempt = 0; attempt < kTempPathAttempts; ++attempt)
    {
        const std::filesystem::path temp = temp_path_for(target, "faces", attempt);
        EXPECT_EQ(temp.parent_path(), target.parent_path());
        EXPECT_EQ(temp.filename().string().rfind(".lod0.ply.faces-", 0), 0U) << temp;
        names.insert(temp.filename().string());
        names.insert(temp_path_for(target, "faces", attempt).filename().string());
    }
    EXPECT_EQ(names.size(), 2U * static_cast<std::size_t>(kTempPathAttempts));
}

}  // namespace
}  // namespace citylod
