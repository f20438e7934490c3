#include <cstring>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

using io_test::append_raw;
using Tri = std::array<Vec3d, 3>;

// A unit cube at UTM-like coordinates as 12 outward triangles, each with its own corners (as STL
// has).
std::vector<Tri> cube_triangles()
{
    const Vec3d o(391000.0, 5812000.0, 30.0);
    const std::array<Vec3d, 8> p = {o + Vec3d(0, 0, 0), o + Vec3d(1, 0, 0), o + Vec3d(1, 1, 0),
                                    o + Vec3d(0, 1, 0), o + Vec3d(0, 0, 1), o + Vec3d(1, 0, 1),
                                    o + Vec3d(1, 1, 1), o + Vec3d(0, 1, 1)};
    const std::array<std::array<std::size_t, 4>, 6> quads = {
        {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
    std::vector<Tri> triangles;
    for (const auto& q : quads)
    {
        triangles.push_back({p[q[0]], p[q[1]], p[q[2]]});
        triangles.push_back({p[q[0]], p[q[2]], p[q[3]]});
    }
    return triangles;
}

std::string binary_stl(const std::vector<Tri>& triangles, std::string_view header_text)
{
    std::string data(80, ' ');
    std::memcpy(data.data(), header_text.data(), std::min<std::size_t>(header_text.size(), 80));
    append_raw(data, static_cast<std::uint32_t>(triangles.size()));
    for (const Tri& t : triangles)
    {
        for (int i = 0; i < 3; ++i)
        {
            append_raw(data, 0.0F);  // normal: ignored by the reader
        }
        for (const Vec3d& p : t)
        {
            for (std::size_t axis = 0; axis < 3; ++axis)
            {
                append_raw(data, static_cast<float>(p[axis]));
            }
        }
        append_raw(data, std::uint16_t{0});
    }
    return data;
}

std::string ascii_stl(const std::vector<Tri>& triangles)
{
    std::string text = "solid cube made by hand\n";
    for (const Tri& t : triangles)
    {
        text += "  facet normal 0 0 0\n    outer loop\n";
        for (const Vec3d& p : t)
        {
            text += "      vertex " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                    std::to_string(p[2]) + "\n";
        }
        text += "    endloop\n  endfacet\n";
    }
    text += "endsolid cube made by hand\n";
    return text;
}

void expect_welded_cube(const Result<LoadedMesh>& loaded)
{
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const LoadReport& r = loaded->report;
    EXPECT_EQ(r.format, MeshFormat::stl);
    EXPECT_EQ(r.input_vertices, 36U);
    EXPECT_EQ(r.input_faces, 12U);
    EXPECT_EQ(r.welded_vertices, 28U);  // 36 corners, 8 positions
    const Mesh& mesh = loaded->mesh;
    EXPECT_EQ(mesh.n_vertices(), 8U);
    EXPECT_EQ(mesh.n_faces(), 12U);
    for (auto e : mesh.edges())
    {
        EXPECT_FALSE(mesh.is_boundary(e)) << "welding must close the cube";
    }
    EXPECT_NEAR(surface_area(mesh), 6.0, 1e-9);
    EXPECT_EQ(mesh_origin(mesh), Vec3d(391001.0, 5812001.0, 31.0));  // rounded from .5
    io_test::expect_face_normals(mesh);
}

TEST(StlReader, BinaryWhoseHeaderStartsWithSolid)
{
    // Many exporters write "solid" into the binary header: detection goes by size.
    expect_welded_cube(read_mesh_from_memory(
        binary_stl(cube_triangles(), "solid exported by a CAD tool"), MeshFormat::stl, "mem.stl"));
}

TEST(StlReader, Ascii)
{
    expect_welded_cube(
        read_mesh_from_memory(ascii_stl(cube_triangles()), MeshFormat::stl, "mem.stl"));
}

TEST(StlReader, AsciiUppercaseKeywords)
{
    const auto loaded = read_mesh_from_memory(
        "SOLID x\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\nVERTEX 0 1 "
        "0\nENDLOOP\nENDFACET\n"
        "ENDSOLID x\n",
        MeshFormat::stl, "mem.stl");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->mesh.n_faces(), 1U);
}

TEST(StlReader, TruncatedBinary)
{
    const std::string full = binary_stl(cube_triangles(), "binary");
    const auto result =
        read_mesh_from_memory(full.substr(0, full.size() - 7), MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::parse_error);
    EXPECT_EQ(result.status.detail.rfind("mem.stl: binary STL declares 12 triangles", 0), 0U)
        << result.status.detail;
}

TEST(StlReader, TruncatedBinaryStartingWithSolid)
{
    const std::string full = binary_stl(cube_triangles(), "solid but binary");
    const auto result =
        read_mesh_from_memory(full.substr(0, full.size() - 50), MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::parse_error);
    EXPECT_NE(result.status.detail.find("truncated"), std::string::npos) << result.status.detail;
}

TEST(StlReader, NanInBinaryNamesTheTriangle)
{
    auto triangles = cube_triangles();
    triangles[3][1][2] = std::numeric_limits<double>::infinity();
    const auto result =
        read_mesh_from_memory(binary_stl(triangles, "x"), MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::invalid_geometry);
    EXPECT_EQ(result.status.detail.rfind("mem.stl: triangle 3: ", 0), 0U) << result.status.detail;
}

TEST(StlReader, AsciiErrorsNameTheLine)
{
    const auto truncated = read_mesh_from_memory(
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(truncated.ok());
    EXPECT_EQ(truncated.status.code, Errc::parse_error);
    EXPECT_EQ(truncated.status.detail.rfind("mem.stl:4: truncated", 0), 0U)
        << truncated.status.detail;

    const auto two = read_mesh_from_memory(
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n",
        MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(two.ok());
    EXPECT_EQ(two.status.detail.rfind("mem.stl:7: ", 0), 0U) << two.status.detail;

    const auto bad = read_mesh_from_memory(
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n", MeshFormat::stl, "mem.stl");
    EXPECT_EQ(bad.status.detail.rfind("mem.stl:4: ", 0), 0U) << bad.status.detail;
}

TEST(StlReader, EmptyBinaryIsAnEmptyMesh)
{
    const auto result =
        read_mesh_from_memory(binary_stl({}, "nothing"), MeshFormat::stl, "mem.stl");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::empty_mesh);
}

}  // namespace
}  // namespace citylod
