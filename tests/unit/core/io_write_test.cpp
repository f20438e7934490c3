#include <cmath>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

// A noisy terrain-like grid at UTM coordinates (x ~ 3.9e5 m, y ~ 5.8e6 m), with digits down to the
// micrometre, so that any float or short decimal round trip would show.
Mesh utm_grid()
{
    constexpr std::uint32_t kNx = 13;
    constexpr std::uint32_t kNy = 9;
    PolygonSoup soup;
    for (std::uint32_t j = 0; j < kNy; ++j)
    {
        for (std::uint32_t i = 0; i < kNx; ++i)
        {
            const double noise = std::sin(1.7 * i + 0.3 * j) * 0.123456789;
            soup.points.emplace_back(391234.567891 + 1.25 * i + 1e-3 * noise,
                                     5812345.678912 + 1.5 * j - 1e-3 * noise, 43.210987 + noise);
        }
    }
    for (std::uint32_t j = 0; j + 1 < kNy; ++j)
    {
        for (std::uint32_t i = 0; i + 1 < kNx; ++i)
        {
            const std::uint32_t a = j * kNx + i;
            const std::array<std::uint32_t, 3> t0 = {a, a + 1, a + kNx + 1};
            const std::array<std::uint32_t, 3> t1 = {a, a + kNx + 1, a + kNx};
            soup.add_face(t0);
            soup.add_face(t1);
        }
    }
    auto loaded = build_mesh(soup, "grid");
    EXPECT_TRUE(loaded.ok()) << loaded.status.detail;
    return std::move(loaded->mesh);
}

void expect_same_mesh(const Mesh& written, const Mesh& read)
{
    io_test::expect_valid_halfedges(read);
    ASSERT_EQ(read.n_vertices(), written.n_vertices());
    ASSERT_EQ(read.n_faces(), written.n_faces());
    double worst = 0.0;
    for (auto v : written.vertices())
    {
        worst = std::max(
            worst, io_test::relative_error(io_test::world(written, v), io_test::world(read, v)));
    }
    EXPECT_LT(worst, 1e-9);
    for (auto f : written.faces())
    {
        std::vector<int> a;
        std::vector<int> b;
        for (auto v : f.vertices())
        {
            a.push_back(v.idx());
        }
        for (auto v : read.fv_range(FaceHandle(f.idx())))
        {
            b.push_back(v.idx());
        }
        EXPECT_EQ(a, b) << "face " << f.idx();
    }
}

struct RoundTripCase
{
    const char* file;
    bool binary;
};

TEST(WriteMesh, RoundTripsKeepCountsAndUtmCoordinates)
{
    const Mesh mesh = utm_grid();
    const io_test::ScratchDir dir;
    for (const RoundTripCase& c :
         {RoundTripCase{"grid.obj", true}, RoundTripCase{"grid.ply", true},
          RoundTripCase{"ascii.ply", false}, RoundTripCase{"grid.off", true}})
    {
        SCOPED_TRACE(c.file);
        const Status written = write_mesh(mesh, dir / c.file, {.binary = c.binary});
        ASSERT_TRUE(written.ok()) << written.detail;
        const auto read = read_mesh(dir / c.file);
        ASSERT_TRUE(read.ok()) << read.status.detail;
        EXPECT_EQ(mesh_origin(read->mesh), mesh_origin(mesh));
        expect_same_mesh(mesh, read->mesh);
        EXPECT_EQ(read->report.welded_vertices + read->report.faces_flipped +
                      read->report.vertices_added_by_split,
                  0U);
    }
    // The binary PLY stores the doubles themselves: bit-exact.
    const auto exact = read_mesh(dir / "grid.ply");
    for (auto v : mesh.vertices())
    {
        EXPECT_EQ(io_test::world(exact->mesh, v), io_test::world(mesh, v));
    }
    const std::string header = io_test::read_all(dir / "grid.ply").substr(0, 400);
    EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(header.find("property double x"), std::string::npos);
    EXPECT_NE(header.find("property list uchar int vertex_indices"), std::string::npos);
}

TEST(WriteMesh, TextFormatsPrintSeventeenDigits)
{
    Mesh mesh;
    const auto a = mesh.add_vertex(Vec3d(0.1, 0.0, 0.0));
    const auto b = mesh.add_vertex(Vec3d(1.0, 0.0, 0.0));
    const auto c = mesh.add_vertex(Vec3d(0.0, 1.0, 0.0));
    mesh.add_face(a, b, c);
    set_mesh_origin(mesh, Vec3d(391000.0, 0.0, 0.0));
    const io_test::ScratchDir dir;
    ASSERT_TRUE(write_mesh(mesh, dir / "m.obj").ok());
    const std::string text = io_test::read_all(dir / "m.obj");
    EXPECT_NE(text.find("v 391000.09999999998 0 0\n"), std::string::npos)
        << text;  // %.17g of 391000.1
    EXPECT_NE(text.find("f 1 2 3\n"), std::string::npos) << text;
}

TEST(WriteMesh, PlyRegionAndColourPerFace)
{
    const Mesh mesh = utm_grid();
    std::vector<std::int32_t> region(mesh.n_faces());
    std::vector<std::array<std::uint8_t, 3>> colour(mesh.n_faces());
    for (std::size_t f = 0; f < region.size(); ++f)
    {
        region[f] = static_cast<std::int32_t>(f % 7) - 1;
        colour[f] = {static_cast<std::uint8_t>(f), static_cast<std::uint8_t>(2 * f), 200};
    }
    const io_test::ScratchDir dir;
    ASSERT_TRUE(
        write_mesh(mesh, dir / "bin.ply", {.face_region = region, .face_color = colour}).ok());
    ASSERT_TRUE(write_mesh(mesh, dir / "text.ply",
                           {.binary = false, .face_region = region, .face_color = colour})
                    .ok());

    const std::string bytes = io_test::read_all(dir / "bin.ply");
    const std::size_t data = bytes.find("end_header\n") + 11;
    const std::string header = bytes.substr(0, data);
    EXPECT_NE(
        header.find(
            "property int region\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"),
        std::string::npos);
    const std::size_t face_size = 1 + 12 + 4 + 3;
    ASSERT_EQ(bytes.size(), data + 24 * mesh.n_vertices() + face_size * mesh.n_faces());
    for (std::size_t f = 0; f < mesh.n_faces(); ++f)
    {
        const char* record = bytes.data() + data + 24 * mesh.n_vertices() + face_size * f;
        std::int32_t r = 0;
        std::memcpy(&r, record + 13, 4);
        EXPECT_EQ(r, region[f]);
        EXPECT_EQ(static_cast<std::uint8_t>(record[17]), colour[f][0]);
        EXPECT_EQ(static_cast<std::uint8_t>(record[18]), colour[f][1]);
        EXPECT_EQ(static_cast<std::uint8_t>(record[19]), colour[f][2]);
    }
    const std::string text = io_test::read_all(dir / "text.ply");
    EXPECT_NE(text.find("\n3 0 1 14 -1 0 0 200\n"),
              std::string::npos);  // face 0, region -1, colour 0 0 200

    // Both still read back as the same mesh, the extra properties skipped.
    for (const char* file : {"bin.ply", "text.ply"})
    {
        const auto read = read_mesh(dir / file);
        ASSERT_TRUE(read.ok()) << read.status.detail;
        expect_same_mesh(mesh, read->mesh);
    }
}

TEST(WriteMesh, PerFaceArraysOfTheWrongSizeAreRejected)
{
    const Mesh mesh = utm_grid();
    const std::vector<std::int32_t> region(3, 0);
    const io_test::ScratchDir dir;
    const Status status = write_mesh(mesh, dir / "x.ply", {.face_region = region});
    EXPECT_EQ(status.code, Errc::bad_params);
    EXPECT_TRUE(dir.entries().empty());
}

TEST(WriteMesh, UnknownOrUnsupportedFormats)
{
    const Mesh mesh = utm_grid();
    const io_test::ScratchDir dir;
    EXPECT_EQ(write_mesh(mesh, dir / "x.xyz").code, Errc::unknown_format);
    EXPECT_EQ(write_mesh(mesh, dir / "x.stl").code, Errc::unknown_format);
    EXPECT_TRUE(dir.entries().empty());
    // An explicit format wins over the extension.
    ASSERT_TRUE(write_mesh(mesh, dir / "x.txt", {.format = MeshFormat::off}).ok());
    const auto read =
        read_mesh_from_memory(io_test::read_all(dir / "x.txt"), MeshFormat::off, "x.txt");
    ASSERT_TRUE(read.ok()) << read.status.detail;
    expect_same_mesh(mesh, read->mesh);
}

TEST(WriteMesh, UnwritablePathsFailWithoutLeavingFiles)
{
    const Mesh mesh = utm_grid();
    const io_test::ScratchDir dir;
    const std::filesystem::path missing = dir / "no" / "such" / "dir" / "out.ply";
    const Status status = write_mesh(mesh, missing);
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_EQ(status.detail.rfind(missing.string() + ": ", 0), 0U) << status.detail;
    EXPECT_TRUE(dir.entries().empty());

    // A folder in the way: the rename fails and the temporary file is removed again.
    std::filesystem::create_directory(dir / "taken.obj");
    const Status blocked = write_mesh(mesh, dir / "taken.obj");
    EXPECT_EQ(blocked.code, Errc::io_error);
    EXPECT_EQ(blocked.detail.rfind((dir / "taken.obj").string() + ": ", 0), 0U) << blocked.detail;
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"taken.obj"});
    EXPECT_TRUE(std::filesystem::is_empty(dir / "taken.obj"));
}

TEST(WriteFileAtomic, ReplacesAnExistingFileAndLeavesNoTemporary)
{
    const io_test::ScratchDir dir;
    dir.write("out.off", "old content");
    ASSERT_TRUE(write_file_atomic(dir / "out.off", "new content").ok());
    EXPECT_EQ(io_test::read_all(dir / "out.off"), "new content");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.off"});
    EXPECT_EQ(write_file_atomic(dir.path() / "", "x").code, Errc::io_error);
}

}  // namespace
}  // namespace citylod
