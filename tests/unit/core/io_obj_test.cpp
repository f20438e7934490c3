#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"
#include "mesh_checks.h"

namespace citylod
{
namespace
{

void expect_obj_error_at(const Result<LoadedMesh>& result, Errc code, int line)
{
    io_test::expect_error_at(result, code, "mem.obj", line);
}

Result<LoadedMesh> read_obj(std::string_view text, const ReadOptions& options = {})
{
    return read_mesh_from_memory(text, MeshFormat::obj, "mem.obj", options);
}

TEST(ObjReader, PolygonsCornerFormsAndRelativeIndices)
{
    const auto loaded =
        read_mesh(std::filesystem::path(CITYLOD_TEST_DATA_DIR) / "io" / "cube_forms.obj");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const LoadReport& r = loaded->report;
    EXPECT_EQ(r.format, MeshFormat::obj);
    EXPECT_EQ(r.input_vertices, 8U);
    EXPECT_EQ(r.input_faces, 6U);
    EXPECT_EQ(r.polygons_triangulated, 6U);
    EXPECT_TRUE(r.had_texcoords);
    EXPECT_TRUE(r.had_normals);
    EXPECT_EQ(r.materials, 2U);           // concrete, roof
    EXPECT_EQ(r.groups, 3U);              // o cube, g bottom, g top
    EXPECT_EQ(r.ignored_statements, 3U);  // mtllib, s off, s 1
    EXPECT_EQ(r.faces_flipped, 0U);
    EXPECT_EQ(r.welded_vertices + r.degenerate_faces + r.duplicate_faces + r.non_manifold_edges,
              0U);

    const Mesh& mesh = loaded->mesh;
    EXPECT_EQ(mesh.n_vertices(), 8U);
    EXPECT_EQ(mesh.n_faces(), 12U);
    EXPECT_NEAR(surface_area(mesh), 6.0, 1e-12);
    for (auto e : mesh.edges())
    {
        EXPECT_FALSE(mesh.is_boundary(e)) << "the cube must come out closed";
    }
    // The relative indices resolved to the right corners: the faces point outwards.
    EXPECT_NEAR(testing::signed_volume(mesh), 1.0, 1e-12);
    io_test::expect_face_normals(mesh);
}

TEST(ObjReader, CrlfBlankLinesCommentsAndForwardReferences)
{
    // A face may name a vertex that only comes later; w components and vertex colours are ignored.
    const auto loaded = read_obj(
        "# header\r\n\r\nf 1 2 3 # trailing comment\r\nv 0 0 0 1\r\n\tv 2 0 0 0.5 0.5 0.5\r\nv 0 2 "
        "0\r\n");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    EXPECT_EQ(loaded->mesh.n_faces(), 1U);
    EXPECT_NEAR(surface_area(loaded->mesh), 2.0, 1e-12);
}

TEST(ObjReader, KeepsDoublePrecisionOfLargeCoordinates)
{
    const auto loaded = read_obj(
        "v 391234.123456789 5812345.987654321 42.000000001\n"
        "v 391235.123456789 5812345.987654321 42.000000001\n"
        "v 391234.123456789 5812346.987654321 42.000000001\n"
        "f 1 2 3\n");
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const Mesh& mesh = loaded->mesh;
    const Vec3d origin = mesh_origin(mesh);
    EXPECT_EQ(origin, Vec3d(391235.0, 5812346.0, 42.0));  // bbox centre rounded to the metre
    const Vec3d first = io_test::world(mesh, VertexHandle(0));
    EXPECT_LT(
        io_test::relative_error(first, Vec3d(391234.123456789, 5812345.987654321, 42.000000001)),
        1e-15);
    // Local coordinates are small, so the algorithms see metres, not millions.
    EXPECT_LT(mesh.point(VertexHandle(0)).norm(), 2.0);
}

TEST(ObjReader, FaceIndexOutOfRangeNamesTheLine)
{
    expect_obj_error_at(read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"), Errc::parse_error, 5);
}

TEST(ObjReader, NegativeIndexBeforeTheFirstVertex)
{
    const auto result = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
    expect_obj_error_at(result, Errc::parse_error, 4);
    EXPECT_NE(result.status.detail.find("-4"), std::string::npos);
}

TEST(ObjReader, IndexZeroIsAnError)
{
    expect_obj_error_at(read_obj("v 0 0 0\nf 0 1 1\n"), Errc::parse_error, 2);
}

TEST(ObjReader, FaceWithTwoVertices)
{
    expect_obj_error_at(read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n"), Errc::parse_error,
                        5);
}

TEST(ObjReader, BadFaceIndexToken)
{
    expect_obj_error_at(read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n"), Errc::parse_error, 4);
}

TEST(ObjReader, NanAndInfCoordinates)
{
    expect_obj_error_at(read_obj("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), Errc::invalid_geometry,
                        2);
    expect_obj_error_at(read_obj("v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n"), Errc::invalid_geometry,
                        3);
}

TEST(ObjReader, MissingAndBadCoordinates)
{
    expect_obj_error_at(read_obj("v 0 0\n"), Errc::parse_error, 1);
    expect_obj_error_at(read_obj("v 0 0 0\nv 1 O 0\n"), Errc::parse_error, 2);
}

TEST(ObjReader, VerticesWithoutFacesAreAnEmptyMesh)
{
    const auto result = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, Errc::empty_mesh);
    EXPECT_EQ(result.status.detail.rfind("mem.obj: ", 0), 0U) << result.status.detail;
}

TEST(ObjReader, NotAStatement)
{
    expect_obj_error_at(read_obj("v 0 0 0\n{ \"json\": true }\n"), Errc::parse_error, 2);
}

}  // namespace
}  // namespace citylod
