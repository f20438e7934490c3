#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

using io_test::append_raw;

// A tetrahedron: 4 vertices (UTM-sized), 4 outward triangles.
const std::vector<Vec3d> kTetra = {{391200.25, 5812300.5, 10.0},
                                   {391210.25, 5812300.5, 10.0},
                                   {391200.25, 5812310.5, 10.0},
                                   {391200.25, 5812300.5, 20.125}};
const std::vector<std::array<int, 3>> kTetraFaces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

Result<LoadedMesh> read_ply(std::string_view bytes)
{
    return read_mesh_from_memory(bytes, MeshFormat::ply, "mem.ply");
}

void expect_tetra(const Result<LoadedMesh>& loaded)
{
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->report.format, MeshFormat::ply);
    const Mesh& mesh = loaded->mesh;
    ASSERT_EQ(mesh.n_vertices(), kTetra.size());
    ASSERT_EQ(mesh.n_faces(), kTetraFaces.size());
    for (std::size_t i = 0; i < kTetra.size(); ++i)
    {
        EXPECT_LT(io_test::relative_error(io_test::world(mesh, VertexHandle(static_cast<int>(i))),
                                          kTetra[i]),
                  1e-15)
            << "vertex " << i;
    }
    EXPECT_EQ(loaded->report.faces_flipped, 0U);
    io_test::expect_face_normals(mesh);
}

TEST(PlyReader, AsciiWithExtraPropertiesListsAndElements)
{
    std::string text =
        "ply\nformat ascii 1.0\ncomment made by hand\nobj_info nothing\n"
        "element vertex 4\nproperty float nx\nproperty double x\nproperty double y\nproperty uchar "
        "red\n"
        "property list uchar float extra\nproperty double z\nproperty float ny\n"
        "element face 4\nproperty int label\nproperty list uchar int vertex_indices\n"
        "property list uchar float texcoord\nproperty uchar green\n"
        "element edge 2\nproperty int vertex1\nproperty list uchar int junk\n"
        "end_header\n";
    for (const Vec3d& p : kTetra)
    {
        text += "0.5 " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " 200 2 1.5 2.5 " +
                std::to_string(p[2]) + " -0.5\n";
    }
    for (const auto& f : kTetraFaces)
    {
        text += "7 3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                std::to_string(f[2]) + " 6 0 0 1 0 1 1 255\n";
    }
    text += "0 0\n1 3 4 5 6\n";
    const auto loaded = read_ply(text);
    expect_tetra(loaded);
    EXPECT_EQ(loaded->report.ignored_elements, 2U);
}

// One binary fixture per (count type, index type) pair, little or big endian, float or double xyz.
struct BinaryCase
{
    const char* count_type;
    const char* index_type;
    bool big_endian;
    bool doubles;
};

std::string binary_tetra(const BinaryCase& c)
{
    std::string header = std::string("ply\nformat ") +
                         (c.big_endian ? "binary_big_endian" : "binary_little_endian") +
                         " 1.0\nelement vertex 4\n";
    const char* real = c.doubles ? "double" : "float";
    header += std::string("property ") + real + " x\nproperty ushort flags\nproperty " + real +
              " y\nproperty " + real + " z\nproperty list uchar int neighbours\n";
    header += "element material 1\nproperty list uchar uchar name\n";
    header += std::string("element face 4\nproperty short label\nproperty list ") + c.count_type +
              " " + c.index_type + " vertex_index\nend_header\n";
    std::string data = header;
    const bool be = c.big_endian;
    for (const Vec3d& p : kTetra)
    {
        for (std::size_t axis = 0; axis < 3; ++axis)
        {
            if (c.doubles)
            {
                append_raw(data, p[axis], be);
            }
            else
            {
                append_raw(data, static_cast<float>(p[axis]), be);
            }
            if (axis == 0)
            {
                append_raw(data, std::uint16_t{0xBEEF}, be);
            }
        }
        append_raw(data, std::uint8_t{2}, be);
        append_raw(data, std::int32_t{1}, be);
        append_raw(data, std::int32_t{2}, be);
    }
    data += std::string(
        "\x03"
        "abc",
        4);
    const std::string count_type = c.count_type;
    const std::string index_type = c.index_type;
    for (const auto& f : kTetraFaces)
    {
        append_raw(data, std::int16_t{-3}, be);
        if (count_type == "uchar")
        {
            append_raw(data, std::uint8_t{3}, be);
        }
        else if (count_type == "ushort")
        {
            append_raw(data, std::uint16_t{3}, be);
        }
        else
        {
            append_raw(data, std::int32_t{3}, be);
        }
        for (int v : f)
        {
            if (index_type == "int")
            {
                append_raw(data, static_cast<std::int32_t>(v), be);
            }
            else if (index_type == "uint")
            {
                append_raw(data, static_cast<std::uint32_t>(v), be);
            }
            else if (index_type == "ushort")
            {
                append_raw(data, static_cast<std::uint16_t>(v), be);
            }
            else
            {
                append_raw(data, static_cast<std::uint8_t>(v), be);
            }
        }
    }
    return data;
}

TEST(PlyReader, BinaryLittleAndBigEndianWithAnyListTypes)
{
    const std::vector<BinaryCase> cases = {
        {"uchar", "int", false, true},  {"uchar", "int", true, true},
        {"uchar", "uint", true, false}, {"ushort", "uint", false, false},
        {"int", "ushort", true, true},  {"uchar", "uchar", false, true},
    };
    for (const BinaryCase& c : cases)
    {
        SCOPED_TRACE(std::string(c.count_type) + "/" + c.index_type +
                     (c.big_endian ? " BE" : " LE") + (c.doubles ? " double" : " float"));
        if (c.doubles)
        {
            const auto loaded = read_ply(binary_tetra(c));
            expect_tetra(loaded);
            EXPECT_EQ(loaded->report.ignored_elements, 1U);
            continue;
        }
        // Float coordinates of this size are only good to the float's precision.
        const auto loaded = read_ply(binary_tetra(c));
        ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
        ASSERT_EQ(loaded->mesh.n_faces(), 4U);
        for (std::size_t i = 0; i < kTetra.size(); ++i)
        {
            const Vec3d expected(static_cast<float>(kTetra[i][0]), static_cast<float>(kTetra[i][1]),
                                 static_cast<float>(kTetra[i][2]));
            EXPECT_EQ(io_test::world(loaded->mesh, VertexHandle(static_cast<int>(i))), expected);
        }
    }
}

TEST(PlyReader, BinaryShorterThanDeclared)
{
    const std::string full = binary_tetra({"uchar", "int", false, true});
    // Cut inside the vertex data, then inside the face data.
    const std::size_t header_end = full.find("end_header\n") + 11;
    for (const std::size_t cut : {header_end + 60, full.size() - 5})
    {
        const auto result = read_ply(full.substr(0, cut));
        ASSERT_FALSE(result.ok());
        EXPECT_EQ(result.status.code, Errc::parse_error);
        EXPECT_EQ(result.status.detail.rfind("mem.ply: truncated", 0), 0U) << result.status.detail;
    }
    const auto in_vertices = read_ply(full.substr(0, header_end + 60));
    EXPECT_NE(in_vertices.status.detail.find("vertex 1 of 4"), std::string::npos)
        << in_vertices.status.detail;
    const auto in_faces = read_ply(full.substr(0, full.size() - 5));
    EXPECT_NE(in_faces.status.detail.find("face 3 of 4"), std::string::npos)
        << in_faces.status.detail;
}

TEST(PlyReader, AsciiWithFewerElementsThanTheHeader)
{
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty "
        "float z\n"
        "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n";
    const auto result = read_ply(text);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::parse_error);
    EXPECT_EQ(result.status.detail.rfind("mem.ply:14: truncated", 0), 0U) << result.status.detail;
    EXPECT_NE(result.status.detail.find("face 1 of 2"), std::string::npos) << result.status.detail;
}

TEST(PlyReader, NanCoordinateInBinaryNamesTheVertex)
{
    std::string data =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty "
        "double y\n"
        "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const Vec3d& p : {Vec3d(0, 0, 0), Vec3d(1, nan, 0), Vec3d(0, 1, 0)})
    {
        append_raw(data, p[0]);
        append_raw(data, p[1]);
        append_raw(data, p[2]);
    }
    append_raw(data, std::uint8_t{3});
    for (std::int32_t v : {0, 1, 2})
    {
        append_raw(data, v);
    }
    const auto result = read_ply(data);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::invalid_geometry);
    EXPECT_EQ(result.status.detail.rfind("mem.ply: vertex 1 of 3", 0), 0U) << result.status.detail;
}

TEST(PlyReader, IndexOutOfRangeAndShortFacesNameTheLine)
{
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
        "float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    const auto out_of_range = read_ply(head + "3 0 1 3\n");
    ASSERT_FALSE(out_of_range.ok());
    EXPECT_EQ(out_of_range.status.code, Errc::parse_error);
    EXPECT_EQ(
        out_of_range.status.detail.rfind("mem.ply:13: face 0 of 1: vertex index 3 out of range", 0),
        0U)
        << out_of_range.status.detail;
    const auto negative = read_ply(head + "3 0 -1 2\n");
    EXPECT_EQ(negative.status.code, Errc::parse_error);
    const auto two = read_ply(head + "2 0 1\n");
    ASSERT_FALSE(two.ok());
    EXPECT_EQ(two.status.code, Errc::parse_error);
    EXPECT_EQ(two.status.detail.rfind("mem.ply:13: ", 0), 0U) << two.status.detail;
}

TEST(PlyReader, MalformedHeaders)
{
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"plx\nformat ascii 1.0\nend_header\n", "mem.ply:1: "},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
         "mem.ply:"},  // no end_header
        {"ply\nformat utf8 1.0\nend_header\n", "mem.ply:2: "},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "mem.ply:4: "},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
         "y\nend_header\n0 0\n",
         "mem.ply: "},  // no z
    };
    for (const auto& [text, prefix] : cases)
    {
        const auto result = read_ply(text);
        ASSERT_FALSE(result.ok()) << text;
        EXPECT_EQ(result.status.code, Errc::parse_error) << text;
        EXPECT_EQ(result.status.detail.rfind(prefix, 0), 0U) << result.status.detail;
    }
}

TEST(PlyReader, VerticesOnlyIsAnEmptyMesh)
{
    const auto result = read_ply(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
        "float z\n"
        "end_header\n1 2 3\n");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::empty_mesh);
}

}  // namespace
}  // namespace citylod
