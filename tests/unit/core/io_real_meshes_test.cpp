// The real reconstructed meshes of the shared data folder load with the counts their sources give.

#include <cmath>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

struct RealMesh
{
    const char* path;  // under CITYLOD_SHARED_DATA_DIR
    MeshFormat format;
    std::size_t vertices;
    std::size_t faces;
};

class RealMeshes : public ::testing::TestWithParam<RealMesh>
{
};

TEST_P(RealMeshes, LoadWithTheirCounts)
{
    const RealMesh& expected = GetParam();
    const std::filesystem::path path =
        std::filesystem::path(CITYLOD_SHARED_DATA_DIR) / expected.path;
    if (!std::filesystem::exists(path))
    {
        GTEST_SKIP() << path << " not found";
    }
    const auto loaded = read_mesh(path);
    ASSERT_TRUE(loaded.ok()) << loaded.status.detail;
    const LoadReport& r = loaded->report;
    EXPECT_EQ(r.format, expected.format);
    EXPECT_EQ(r.input_vertices, expected.vertices);
    EXPECT_EQ(r.input_faces, expected.faces);
    const Mesh& mesh = loaded->mesh;
    EXPECT_EQ(mesh.n_faces(), expected.faces);
    EXPECT_EQ(r.non_manifold_edges + r.faces_detached + r.degenerate_faces + r.duplicate_faces, 0U);
    // No vertex is lost or made up: building.off has 5 bowtie vertices and 9 exactly duplicated
    // positions in separate fans, which are welded and then split again (one copy per fan), so it
    // comes out with 9708 - 9 + 14 vertices. The others need no repair.
    EXPECT_EQ(mesh.n_vertices() + r.welded_vertices + r.unreferenced_vertices,
              expected.vertices + r.vertices_added_by_split);
    if (r.non_manifold_vertices == 0)
    {
        EXPECT_EQ(mesh.n_vertices(), expected.vertices);
    }
    for (auto v : mesh.vertices())
    {
        ASSERT_TRUE(mesh.is_manifold(v)) << "vertex " << v.idx();
    }
    io_test::expect_valid_halfedges(mesh);
    // The origin is the box centre rounded to the metre, so local coordinates are centred.
    const BoundingBox box = bounding_box(mesh);
    const Vec3d origin = mesh_origin(mesh);
    for (std::size_t axis = 0; axis < 3; ++axis)
    {
        EXPECT_EQ(origin[axis], std::round(origin[axis]));
        EXPECT_LE(std::abs(box.centre()[axis]), 0.5 + 1e-9);
    }
    for (auto f : mesh.faces())
    {
        ASSERT_NEAR(mesh.normal(f).norm(), 1.0, 1e-9) << "face " << f.idx();
    }
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealMeshes,
    ::testing::Values(RealMesh{"a_real_meshes/easy3d/building.off", MeshFormat::off, 9708, 19021},
                      RealMesh{"a_real_meshes/cgal/b9_mesh.off", MeshFormat::off, 5951, 10174},
                      RealMesh{"a_real_meshes/sum_helsinki/tiny_test_c.ply", MeshFormat::ply, 1110,
                               1973}),
    [](const ::testing::TestParamInfo<RealMesh>& param_info)
    {
        const std::string path = param_info.param.path;
        std::string name = path.substr(path.rfind('/') + 1);
        for (char& c : name)
        {
            c = std::isalnum(static_cast<unsigned char>(c)) != 0 ? c : '_';
        }
        return name;
    });

}  // namespace
}  // namespace citylod
