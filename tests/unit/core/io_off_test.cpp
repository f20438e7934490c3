#include <cmath>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

void expect_off_error_at(const Result<LoadedMesh>& result, Errc code, int line)
{
    io_test::expect_error_at(result, code, "mem.off", line);
}

Result<LoadedMesh> read_off(std::string_view text)
{
    return read_mesh_from_memory(text, MeshFormat::off, "mem.off");
}

TEST(OffReader, ColouredVariantWithCommentsAndPolygons)
{
    const auto loaded =
        read_mesh(std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "io" / "house_comments.off");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->report.format, MeshFormat::off);
    EXPECT_EQ(loaded->report.input_vertices, 9U);
    EXPECT_EQ(loaded->report.input_faces, 9U);
    EXPECT_EQ(loaded->report.polygons_triangulated, 5U);
    const Mesh& mesh = loaded->mesh;
    EXPECT_EQ(mesh.n_vertices(), 9U);
    EXPECT_EQ(mesh.n_faces(), 14U);
    EXPECT_NEAR(surface_area(mesh), 5.0 + 4.0 * 0.5 * std::sqrt(0.5), 1e-12);
    EXPECT_EQ(io_test::world(mesh, VertexHandle(8)), Vec3d(0.5, 0.5, 1.5));
    EXPECT_EQ(loaded->report.faces_flipped, 0U);
    io_test::expect_face_normals(mesh);
}

TEST(OffReader, NormalsVariantAndCountsOnTheHeaderLine)
{
    const auto loaded = read_off("NOFF 3 1 0\n0 0 0 0 0 1\n2 0 0 0 0 1\n0 2 0 0 0 1\n3 0 1 2\n");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->mesh.n_faces(), 1U);
    EXPECT_NEAR(surface_area(loaded->mesh), 2.0, 1e-12);
}

TEST(OffReader, TruncatedVerticesAndFaces)
{
    expect_off_error_at(read_off("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n"), Errc::parse_error, 5);
    const auto faces = read_off("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect_off_error_at(faces, Errc::parse_error, 6);
    EXPECT_NE(faces.status.detail.find("truncated"), std::string::npos) << faces.status.detail;
}

TEST(OffReader, BadFaces)
{
    const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
    expect_off_error_at(read_off(head + "3 0 1 3\n"), Errc::parse_error, 6);
    expect_off_error_at(read_off(head + "3 0 -1 2\n"), Errc::parse_error, 6);
    expect_off_error_at(read_off(head + "2 0 1\n"), Errc::parse_error, 6);
    expect_off_error_at(read_off(head + "3 0 1\n"), Errc::parse_error, 6);
}

TEST(OffReader, BadVerticesAndHeaders)
{
    expect_off_error_at(read_off("OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"),
                        Errc::invalid_geometry, 4);
    expect_off_error_at(read_off("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"), Errc::parse_error, 4);
    expect_off_error_at(read_off("4OFF\n1 0 0\n0 0 0 1\n"), Errc::parse_error, 1);
    expect_off_error_at(read_off("OFF BINARY\n"), Errc::parse_error, 1);
    expect_off_error_at(read_off("PLY\n3 1 0\n"), Errc::parse_error, 1);
    expect_off_error_at(read_off("# only a comment\nOFF\n3 x 0\n"), Errc::parse_error, 3);
}

}  // namespace
}  // namespace citylod
