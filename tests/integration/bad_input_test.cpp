// The bad-input catalogue of docs/reliability.md, through the citylod executable: each mesh input
// (generated here, no fixture files) with the exit code and the one-line error `convert` and
// `simplify` must give, never a crash, never a partial output; then outputs that cannot be written
// (unwritable folders, a full disk, a file-size limit). cli_test.cpp covers the first few inputs
// (empty OBJ, NaN OBJ, out-of-range OBJ index, two-corner face, ELF bytes as PLY, truncated OFF,
// unknown extension); the cases here are the rest.

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <sys/mount.h>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_cities.h"
#include "cli_runner.h"
#include "mesh_checks.h"

namespace citylod
{
namespace
{

using testing::quoted;
using testing::run_command;
using testing::TempDir;

// ---- Input generators ---------------------------------------------------------------------------

// OBJ text of points and 1-based polygons.
std::string obj_text(const std::vector<Vec3d>& points, const std::vector<std::vector<int>>& faces)
{
    std::string text;
    char line[128];
    for (const Vec3d& p : points)
    {
        std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
        text += line;
    }
    for (const auto& face : faces)
    {
        text += "f";
        for (int index : face)
        {
            text += " " + std::to_string(index);
        }
        text += "\n";
    }
    return text;
}

std::string seeded_garbage(std::uint64_t seed, std::size_t size)
{
    std::string bytes(size, '\0');
    for (char& c : bytes)
    {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        c = static_cast<char>(seed >> 56U);
    }
    return bytes;
}

template <class T>
void append_le(std::string& out, T value)
{
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
}

// Binary STL of \p triangles (9 floats each) declaring \p declared triangles in its header.
std::string binary_stl(const std::vector<std::array<float, 9>>& triangles, std::uint32_t declared)
{
    std::string out(80, ' ');
    append_le(out, declared);
    for (const auto& t : triangles)
    {
        for (int i = 0; i < 3; ++i)
        {
            append_le(out, 0.0F);  // facet normal, recomputed by the reader
        }
        for (float value : t)
        {
            append_le(out, value);
        }
        out += std::string(2, '\0');
    }
    return out;
}

// Binary little-endian PLY header for float x/y/z vertices and uchar/int index lists.
std::string binary_ply_header(int vertices, int faces)
{
    return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
           std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

const std::vector<Vec3d> kCube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

// Two apexes over and under a ring of \p ring vertices: each apex is shared by \p ring faces.
std::string double_cone(int ring)
{
    std::vector<Vec3d> points = {{0, 0, 1}, {0, 0, -1}};
    std::vector<std::vector<int>> faces;
    for (int i = 0; i < ring; ++i)
    {
        const double a = 2.0 * std::numbers::pi * i / ring;
        points.emplace_back(std::cos(a), std::sin(a), 0.0);
        const int here = 3 + i;
        const int next = 3 + (i + 1) % ring;
        faces.push_back({1, here, next});
        faces.push_back({2, next, here});
    }
    return obj_text(points, faces);
}

// \p count separate triangles that meet only at the origin: one vertex with \p count fans.
std::string triangles_meeting_at_one_vertex(int count)
{
    std::vector<Vec3d> points = {{0, 0, 0}};
    std::vector<std::vector<int>> faces;
    for (int i = 0; i < count; ++i)
    {
        const double a = 2.0 * std::numbers::pi * i / count;
        const double b = a + 0.5 * 2.0 * std::numbers::pi / count;
        points.emplace_back(std::cos(a), std::sin(a), 0.1 * (i % 2));
        points.emplace_back(std::cos(b), std::sin(b), 0.1 * (i % 2));
        faces.push_back({1, 2 * i + 2, 2 * i + 3});
    }
    return obj_text(points, faces);
}

// A closed box with five extra triangles hinged on its edge 0-1: an edge shared by 7 faces.
std::string non_manifold_fan()
{
    std::vector<Vec3d> points = kCube;
    std::vector<std::vector<int>> faces = {{1, 4, 3, 2}, {5, 6, 7, 8}, {1, 2, 6, 5},
                                           {2, 3, 7, 6}, {3, 4, 8, 7}, {4, 1, 5, 8}};
    for (int k = 0; k < 5; ++k)
    {
        const double a = 0.3 + 0.25 * k;
        points.emplace_back(0.5, -std::cos(a), -std::sin(a));
        faces.push_back({1, 2, static_cast<int>(points.size())});
    }
    return obj_text(points, faces);
}

// ---- The catalogue ------------------------------------------------------------------------------

struct Outcome
{
    int exit_code = 0;
    std::string message;  // a substring of the one-line error; empty when the input is accepted
};

struct CatalogueCase
{
    std::string id;
    std::string file;  // its extension chooses the reader
    std::function<std::string()> make;
    Outcome convert;
    Outcome simplify;
};

std::ostream& operator<<(std::ostream& out, const CatalogueCase& c)
{
    return out << c.id;
}

const Outcome kAccepted{0, ""};

std::vector<CatalogueCase> catalogue()
{
    const auto both = [](int code, const std::string& message) { return Outcome{code, message}; };
    return {
        {"empty_ply", "empty.ply", [] { return std::string(); }, both(1, "file is empty"),
         both(1, "file is empty")},
        {"blank_stl", "blank.stl", [] { return std::string(" \n\t\n"); }, both(1, "file is empty"),
         both(1, "file is empty")},
        {"truncated_binary_ply", "truncated.ply",
         []
         {
             std::string ply = binary_ply_header(3, 1);
             for (float v : {0.F, 0.F, 0.F, 1.F, 0.F})
             {
                 append_le(ply, v);
             }
             return ply;
         },
         both(1, "truncated"), both(1, "truncated")},
        {"truncated_binary_stl", "truncated.stl",
         [] {
             return binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}}, 10);
         },
         both(1, "truncated"), both(1, "truncated")},
        {"truncated_ascii_stl", "cut.stl",
         [] { return std::string("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"); },
         both(1, "truncated"), both(1, "truncated")},
        {"garbage_obj", "garbage.obj", [] { return seeded_garbage(7, 2000); },
         both(1, "binary data"), both(1, "binary data")},
        {"garbage_off", "garbage.off", [] { return seeded_garbage(8, 2000); },
         both(1, "not an OFF file"), both(1, "not an OFF file")},
        {"garbage_stl", "garbage.stl", [] { return seeded_garbage(9, 2000); },
         both(1, "not an STL file"), both(1, "not an STL file")},
        {"inf_off", "inf.off",
         [] { return std::string("OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"); },
         both(1, "NaN or infinite"), both(1, "NaN or infinite")},
        {"nan_ascii_ply", "nan.ply",
         []
         {
             return std::string(
                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                 "end_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
         },
         both(1, "NaN or infinite"), both(1, "NaN or infinite")},
        {"nan_binary_stl", "nan.stl",
         [] {
             return binary_stl({{0, 0, 0, 1, 0, 0, 0, std::nanf(""), 0}}, 1);
         },
         both(1, "NaN or infinite"), both(1, "NaN or infinite")},
        {"coordinate_1e300", "far.obj",
         [] {
             return obj_text({{0, 0, 0}, {1e300, 0, 0}, {0, 1, 0}}, {{1, 2, 3}});
         },
         both(1, "beyond 1e15"), both(1, "beyond 1e15")},
        {"index_out_of_range_off", "index.off",
         [] { return std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"); },
         both(1, "out of range"), both(1, "out of range")},
        {"negative_index_ply", "negative.ply",
         []
         {
             std::string ply = binary_ply_header(3, 1);
             for (float v : {0.F, 0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F, 0.F})
             {
                 append_le(ply, v);
             }
             ply += '\x03';
             for (std::int32_t i : {0, -1, 2})
             {
                 append_le(ply, i);
             }
             return ply;
         },
         both(1, "out of range"), both(1, "out of range")},
        {"relative_index_before_first_obj", "relative.obj",
         [] {
             return obj_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{-4, -2, -1}});
         },
         both(1, "before the first vertex"), both(1, "before the first vertex")},
        // Repeated corners are removed and counted: the cube of pentagons "a b b c d" is a cube.
        {"polygons_with_repeated_vertices", "repeated.obj",
         []
         {
             return obj_text(kCube, {{1, 4, 4, 3, 2},
                                     {5, 6, 7, 7, 8},
                                     {1, 2, 2, 6, 5},
                                     {2, 3, 7, 6, 6},
                                     {3, 3, 4, 8, 7},
                                     {4, 1, 5, 8, 4}});
         },
         kAccepted, kAccepted},
        {"only_repeated_vertices", "repeated_only.obj",
         [] {
             return obj_text(kCube, {{1, 1, 1}, {2, 3, 2, 3}});
         },
         both(1, "no faces left after dropping 3 degenerate"),
         both(1, "no faces left after dropping 3 degenerate")},
        {"all_degenerate", "collinear.obj",
         [] {
             return obj_text({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}, {{1, 2, 3}, {2, 3, 4}});
         },
         both(1, "no faces left after dropping 2 degenerate"),
         both(1, "no faces left after dropping 2 degenerate")},
        {"single_triangle", "triangle.obj",
         [] {
             return obj_text({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{1, 2, 3}});
         },
         kAccepted, kAccepted},
        {"vertex_shared_by_1000_faces", "cone.obj", [] { return double_cone(1000); }, kAccepted,
         kAccepted},
        {"1000_fans_at_one_vertex", "fans.obj",
         [] { return triangles_meeting_at_one_vertex(1000); }, kAccepted, kAccepted},
        {"non_manifold_fan", "book.obj", [] { return non_manifold_fan(); }, kAccepted, kAccepted},
    };
}

class MeshInputCatalogue : public ::testing::TestWithParam<CatalogueCase>
{
};

TEST_P(MeshInputCatalogue, ExpectedExitCodeAndOneLineErrorWithoutPartialOutput)
{
    const CatalogueCase& c = GetParam();
    TempDir dir;
    const auto input = dir / c.file;
    testing::write_text(input, c.make());
    for (const auto& [command, expected] : {std::pair{std::string("convert"), c.convert},
                                            std::pair{std::string("simplify"), c.simplify}})
    {
        const auto output = dir / "out.ply";
        const auto result =
            run_command("-q " + command + " " + quoted(input) + " " + quoted(output), dir);
        // In the XML report (--gtest_output=xml): the catalogue table of docs/reliability.md.
        RecordProperty(command + "_exit", result.exit_code);
        RecordProperty(command + "_error", result.err);
        ASSERT_EQ(result.exit_code, expected.exit_code) << command << ": " << result.err;
        if (expected.exit_code == 0)
        {
            EXPECT_EQ(result.err, "") << command;
            auto written = read_mesh(output);
            ASSERT_TRUE(written.ok()) << command << ": " << written.status.detail;
            EXPECT_EQ(testing::validity_problem(written->mesh), "") << command;
            std::filesystem::remove(output);
        }
        else
        {
            EXPECT_EQ(testing::line_count(result.err), 1U) << command << ": " << result.err;
            EXPECT_NE(result.err.find(input.string()), std::string::npos)
                << command << ": " << result.err;
            EXPECT_NE(result.err.find(expected.message), std::string::npos)
                << command << ": " << result.err;
        }
        // Nothing but the input is left in the folder: no partial output, no temporary file.
        std::vector<std::string> left;
        for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
        {
            left.push_back(entry.path().filename().string());
        }
        EXPECT_EQ(left, std::vector<std::string>{c.file}) << command;
    }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, MeshInputCatalogue, ::testing::ValuesIn(catalogue()),
                         [](const auto& param_info) { return param_info.param.id; });

// UTM/RD-sized coordinates (10^7 m) keep sub-millimetre precision through every command: a round
// trip is exact, and the simplified house lies as close to its true surface as it does at the
// origin (single precision would put its vertices on a 1 m grid).
TEST(MeshInputCatalogueLarge, CoordinatesOfTenToTheSeven)
{
    TempDir dir;
    auto house = synth::make_building(
        {.shape = synth::Shape::gable, .edge_length_m = 0.5, .noise_ratio = 0.1});
    const Vec3d offset(9999000.25, 10000000.5, 1.0e7);
    for (Mesh* mesh : {&house.noisy, &house.clean})
    {
        for (auto v : mesh->vertices())
        {
            mesh->set_point(v, mesh->point(v) + offset);
        }
    }
    const Mesh& mesh = house.noisy;
    const auto input = dir / "utm.obj";
    ASSERT_TRUE(write_mesh(mesh, input).ok());

    const auto converted = dir / "converted.ply";
    ASSERT_EQ(run_command("-q convert " + quoted(input) + " " + quoted(converted), dir).exit_code,
              0);
    auto copy = read_mesh(converted);
    ASSERT_TRUE(copy.ok()) << copy.status.detail;
    ASSERT_EQ(copy->mesh.n_vertices(), mesh.n_vertices());
    double worst = 0.0;
    for (auto v : mesh.vertices())
    {
        const Vec3d back = copy->mesh.point(v) + mesh_origin(copy->mesh);
        worst = std::max(worst, (back - mesh.point(v)).norm());
    }
    EXPECT_LT(worst, 1e-9) << "a round trip through PLY is exact to double precision";

    const auto simplified = dir / "simplified.obj";
    const auto result = run_command(
        "-q simplify " + quoted(input) + " " + quoted(simplified) + " --vertices 40", dir);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    auto lod = read_mesh(simplified);
    ASSERT_TRUE(lod.ok()) << lod.status.detail;
    EXPECT_EQ(testing::validity_problem(lod->mesh), "");
    const testing::SurfaceDistance to_truth(house.clean);
    const Vec3d origin = mesh_origin(lod->mesh);
    double sum = 0.0;
    for (auto v : lod->mesh.vertices())
    {
        sum += to_truth(lod->mesh.point(v) + origin);
    }
    EXPECT_LT(sum / static_cast<double>(lod->mesh.n_vertices()), 0.05);
}

// ---- Outputs that cannot be written -------------------------------------------------------------

// A valid input of about 170 KB as OBJ: a 60 x 60 grid, gently wavy so simplify keeps a few dozen
// vertices.
std::filesystem::path write_grid(const TempDir& dir)
{
    std::vector<Vec3d> points;
    std::vector<std::vector<int>> faces;
    constexpr int kN = 60;
    for (int i = 0; i <= kN; ++i)
    {
        for (int j = 0; j <= kN; ++j)
        {
            points.emplace_back(0.1 * i, 0.1 * j, 0.001 * ((7 * i + 3 * j) % 5));
        }
    }
    for (int i = 0; i < kN; ++i)
    {
        for (int j = 0; j < kN; ++j)
        {
            const int a = i * (kN + 1) + j + 1;
            faces.push_back({a, a + kN + 1, a + 1});
            faces.push_back({a + 1, a + kN + 1, a + kN + 2});
        }
    }
    const auto path = dir / "grid.obj";
    testing::write_text(path, obj_text(points, faces));
    return path;
}

std::vector<std::string> entries_of(const std::filesystem::path& folder)
{
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(folder))
    {
        names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

void expect_clean_write_failure(const testing::CommandResult& result,
                                const std::filesystem::path& output, const std::string& reason)
{
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_EQ(testing::line_count(result.err), 1U) << result.err;
    EXPECT_NE(result.err.find(output.string()), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(reason), std::string::npos) << result.err;
}

TEST(UnwritableOutput, FolderIsARegularFileOrInProc)
{
    TempDir dir;
    const auto input = write_grid(dir);
    testing::write_text(dir / "file.txt", "not a folder\n");
    const std::vector<std::pair<std::filesystem::path, std::string>> outputs = {
        {dir / "file.txt" / "out.ply", "Not a directory"},
        {"/proc/citylod-out.ply", "cannot write"},
    };
    for (const auto& [output, reason] : outputs)
    {
        for (const std::string command : {"convert", "simplify"})
        {
            const auto result =
                run_command("-q " + command + " " + quoted(input) + " " + quoted(output), dir);
            expect_clean_write_failure(result, output, reason);
            EXPECT_FALSE(std::filesystem::exists(output));
        }
    }
    EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"file.txt", "grid.obj"}));
}

TEST(UnwritableOutput, OutputPathIsAFolder)
{
    TempDir dir;
    const auto input = write_grid(dir);
    const auto output = dir / "taken.ply";
    std::filesystem::create_directory(output);
    const auto result = run_command("-q convert " + quoted(input) + " " + quoted(output), dir);
    expect_clean_write_failure(result, output, "cannot write");
    EXPECT_TRUE(std::filesystem::is_directory(output));
    EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"grid.obj", "taken.ply"}));
}

// The outputs of one command (meshes, LOD files, report, planes) are written all or nothing: the
// report is written last, so it fails after the mesh was produced, and nothing may be left.
TEST(UnwritableOutput, UnwritableReportLeavesNoMeshBehind)
{
    TempDir dir;
    const auto input = write_grid(dir);
    testing::write_text(dir / "file.txt", "not a folder\n");
    const auto report = dir / "file.txt" / "report.json";
    const auto output = dir / "out.ply";
    const auto result = run_command(
        "-q simplify " + quoted(input) + " " + quoted(output) + " --report " + quoted(report), dir);
    expect_clean_write_failure(result, report, "Not a directory");
    EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"file.txt", "grid.obj"}));
}

// A later LOD that cannot be put in place (a folder holds its name) leaves no earlier LOD, and an
// earlier run's LOD 0 keeps its content.
TEST(UnwritableOutput, UnwritableLaterLodLeavesNoEarlierLod)
{
    TempDir dir;
    const auto input = write_grid(dir);
    testing::write_text(dir / "out_lod0.ply", "earlier run\n");
    std::filesystem::create_directory(dir / "out_lod2.ply");
    const auto result = run_command(
        "-q simplify " + quoted(input) + " " + quoted(dir / "out.ply") + " --lods 0.5,0.2,0.1",
        dir);
    expect_clean_write_failure(result, dir / "out_lod2.ply", "cannot write");
    EXPECT_EQ(entries_of(dir.path()),
              (std::vector<std::string>{"grid.obj", "out_lod0.ply", "out_lod2.ply"}));
    EXPECT_EQ(testing::read_text(dir / "out_lod0.ply"), "earlier run\n");
    EXPECT_TRUE(std::filesystem::is_empty(dir / "out_lod2.ply"));
}

TEST(UnwritableOutput, UnwritablePlanesFileLeavesNoSegmentedMesh)
{
    TempDir dir;
    const auto input = write_grid(dir);
    testing::write_text(dir / "file.txt", "not a folder\n");
    const auto planes = dir / "file.txt" / "planes.json";
    const auto result = run_command("-q segment " + quoted(input) + " " + quoted(dir / "out.ply") +
                                        " --planes " + quoted(planes),
                                    dir);
    expect_clean_write_failure(result, planes, "Not a directory");
    EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"file.txt", "grid.obj"}));
}

// gen writes the noisy mesh, the truth and the planes file as one; a planes file that cannot be put
// in place leaves no mesh and keeps an earlier run's files as they were.
TEST(UnwritableOutput, GenWritesItsThreeFilesAllOrNothing)
{
    TempDir dir;
    testing::write_text(dir / "b_noisy.obj", "earlier run\n");
    std::filesystem::create_directory(dir / "b_planes.json");
    const auto result = run_command("-q gen flat " + quoted(dir / "b"), dir);
    expect_clean_write_failure(result, dir / "b_planes.json", "cannot write");
    EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"b_noisy.obj", "b_planes.json"}));
    EXPECT_EQ(testing::read_text(dir / "b_noisy.obj"), "earlier run\n");
}

TEST(UnwritableOutput, ReadOnlyFolder)
{
    if (geteuid() == 0)
    {
        GTEST_SKIP() << "running as root: permission bits do not stop root from writing (the "
                        "regular-file and /proc cases cover unwritable folders)";
    }
    TempDir dir;
    const auto input = write_grid(dir);
    const auto locked = dir / "locked";
    std::filesystem::create_directory(locked);
    std::filesystem::permissions(
        locked, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
    const auto output = locked / "out.ply";
    const auto result = run_command("-q convert " + quoted(input) + " " + quoted(output), dir);
    std::filesystem::permissions(locked, std::filesystem::perms::owner_all);
    expect_clean_write_failure(result, output, "Permission denied");
    EXPECT_TRUE(entries_of(locked).empty());
}

// A 64 KB tmpfs, smaller than the output: the write fails with ENOSPC and leaves the file system
// empty. Mounting needs root (CAP_SYS_ADMIN); elsewhere the file-size limit test below covers the
// same path through the writer.
TEST(FullDisk, SmallTmpfsLeavesNothingBehind)
{
    TempDir dir;
    const auto input = write_grid(dir);
    const auto disk = dir / "disk";
    std::filesystem::create_directory(disk);
    if (mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=64k") != 0)
    {
        GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                     << "); FileSizeLimit covers a full disk instead";
    }
    // Unmounted however the test ends, so the scratch folder can be removed.
    const std::unique_ptr<const std::filesystem::path, void (*)(const std::filesystem::path*)>
        unmount(&disk, [](const std::filesystem::path* path) { umount(path->c_str()); });
    for (const std::string command : {"convert", "simplify --ratio 0.9"})
    {
        const auto output = disk / "out.obj";
        const auto result =
            run_command("-q " + command + " " + quoted(input) + " " + quoted(output), dir);
        expect_clean_write_failure(result, output, "No space left on device");
        EXPECT_TRUE(entries_of(disk).empty()) << command;
    }
}

// Under a file-size limit (ulimit -f, as batch schedulers set) writes fail with EFBIG; citylod
// must not die of SIGXFSZ with a temporary file left half-written.
TEST(FullDisk, FileSizeLimitLeavesNothingBehind)
{
    if (std::system("command -v prlimit >/dev/null 2>&1") != 0)
    {
        GTEST_SKIP() << "prlimit (util-linux) is not installed";
    }
    TempDir dir;
    const auto input = write_grid(dir);
    const auto output = dir / "out.obj";
    const auto out_log = dir / "stdout.txt";
    const auto err_log = dir / "stderr.txt";
    const std::string command = "prlimit --fsize=32768 " + std::string(CITYLOD_EXE) +
                                " -q convert " + quoted(input) + " " + quoted(output) + " >" +
                                quoted(out_log) + " 2>" + quoted(err_log);
    const int status = std::system(command.c_str());
    testing::CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.err = testing::read_text(err_log);
    std::filesystem::remove(out_log);
    std::filesystem::remove(err_log);
    expect_clean_write_failure(result, output, "File too large");
    EXPECT_EQ(entries_of(dir.path()), std::vector<std::string>{"grid.obj"});
}

}  // namespace
}  // namespace citylod
