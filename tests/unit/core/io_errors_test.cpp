// Bad input of any format: a clear one-line message naming the file, the right Errc, no exception.

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

constexpr std::array<const char*, 4> kExtensions = {".obj", ".ply", ".off", ".stl"};

std::string random_bytes(std::uint64_t seed, std::size_t size)
{
    std::uint64_t state = seed;
    std::string bytes(size, '\0');
    for (char& c : bytes)
    {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        c = static_cast<char>(state >> 56U);
    }
    return bytes;
}

bool starts_with(const std::string& text, const std::string& prefix)
{
    return text.rfind(prefix, 0) == 0;
}

TEST(ReadMeshErrors, EmptyFiles)
{
    const io_test::ScratchDir dir;
    for (const char* extension : kExtensions)
    {
        for (const char* content : {"", "  \n\n\t\n"})
        {
            const auto path = dir.write(std::string("empty") + extension, content);
            const auto result = read_mesh(path);
            ASSERT_FALSE(result.ok()) << path;
            EXPECT_EQ(result.status.code, Errc::empty_mesh) << result.status.detail;
            EXPECT_EQ(result.status.detail, path.string() + ": file is empty");
        }
    }
}

TEST(ReadMeshErrors, MissingFileAndDirectory)
{
    const io_test::ScratchDir dir;
    const auto missing = read_mesh(dir / "missing.obj");
    EXPECT_EQ(missing.status.code, Errc::io_error);
    EXPECT_TRUE(starts_with(missing.status.detail, (dir / "missing.obj").string() + ": "))
        << missing.status.detail;

    std::filesystem::create_directory(dir / "folder.ply");
    const auto folder = read_mesh(dir / "folder.ply");
    EXPECT_EQ(folder.status.code, Errc::io_error);
    EXPECT_TRUE(starts_with(folder.status.detail, (dir / "folder.ply").string() + ": "))
        << folder.status.detail;
    EXPECT_NE(folder.status.detail.find("directory"), std::string::npos);
}

TEST(ReadMeshErrors, UnknownFormat)
{
    const io_test::ScratchDir dir;
    const auto path = dir.write("mesh.gltf", "{}");
    const auto result = read_mesh(path);
    EXPECT_EQ(result.status.code, Errc::unknown_format);
    EXPECT_TRUE(starts_with(result.status.detail, path.string() + ": ")) << result.status.detail;
    EXPECT_EQ(read_mesh_from_memory("v 0 0 0", MeshFormat::unknown, "m").status.code,
              Errc::unknown_format);
    EXPECT_EQ(format_from_path("A/B.OBJ"), MeshFormat::obj);
    EXPECT_EQ(format_from_path("b.Ply"), MeshFormat::ply);
    EXPECT_EQ(format_from_path("c.off"), MeshFormat::off);
    EXPECT_EQ(format_from_path("d.stl"), MeshFormat::stl);
    EXPECT_EQ(format_from_path("e"), MeshFormat::unknown);
    EXPECT_STREQ(to_string(MeshFormat::ply), "ply");
}

TEST(ReadMeshErrors, BinaryGarbageNamedAsEachFormat)
{
    const io_test::ScratchDir dir;
    for (const char* extension : kExtensions)
    {
        const auto path = dir.write(std::string("garbage") + extension, random_bytes(42, 3001));
        const auto result = read_mesh(path);
        ASSERT_FALSE(result.ok()) << path;
        EXPECT_EQ(result.status.code, Errc::parse_error) << result.status.detail;
        EXPECT_TRUE(starts_with(result.status.detail, path.string() + ":")) << result.status.detail;
        EXPECT_EQ(result.status.detail.find('\n'), std::string::npos) << "one line";
    }
}

TEST(ReadMeshErrors, BadOptions)
{
    const io_test::ScratchDir dir;
    const auto path = dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(read_mesh(path, {.weld_tolerance_m = -0.5}).status.code, Errc::bad_params);
    EXPECT_TRUE(read_mesh(path).ok());
}

// Every prefix of a valid file and many random buffers: never a crash or an exception, and any
// failure names the file on one line.
TEST(ReadMeshErrors, TruncationsAndRandomBuffersNeverThrow)
{
    std::string ply_binary =
        "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double "
        "y\n"
        "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    for (double v : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0})
    {
        io_test::append_raw(ply_binary, v, true);
    }
    ply_binary += '\x03';
    for (std::int32_t i : {0, 1, 2})
    {
        io_test::append_raw(ply_binary, i, true);
    }
    std::string stl_binary(80, ' ');
    io_test::append_raw(stl_binary, std::uint32_t{1});
    for (float v : {0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F, 0.F, 0.F, 0.F, 1.F, 0.F})
    {
        io_test::append_raw(stl_binary, v);
    }
    stl_binary += std::string(2, '\0');
    const std::vector<std::pair<MeshFormat, std::string>> valid = {
        {MeshFormat::obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n"},
        {MeshFormat::off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
        {MeshFormat::ply, ply_binary},
        {MeshFormat::ply,
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
         "float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 "
         "0\n3 0 1 2\n"},
        {MeshFormat::stl, stl_binary},
        {MeshFormat::stl,
         "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
         "0\nendloop\nendfacet\n"
         "endsolid t\n"},
    };
    std::size_t failures = 0;
    for (const auto& [format, bytes] : valid)
    {
        ASSERT_TRUE(read_mesh_from_memory(bytes, format, "whole").ok()) << to_string(format);
        for (std::size_t size = 0; size < bytes.size(); ++size)
        {
            const auto result =
                read_mesh_from_memory(std::string_view(bytes).substr(0, size), format, "cut");
            if (!result.ok())
            {
                ++failures;
                EXPECT_TRUE(starts_with(result.status.detail, "cut:")) << result.status.detail;
                EXPECT_EQ(result.status.detail.find('\n'), std::string::npos)
                    << result.status.detail;
            }
        }
    }
    EXPECT_GT(failures, 0U);
    for (std::uint64_t seed = 1; seed <= 50; ++seed)
    {
        for (MeshFormat format :
             {MeshFormat::obj, MeshFormat::ply, MeshFormat::off, MeshFormat::stl})
        {
            const std::string bytes = random_bytes(seed, 10 + 37 * seed);
            const auto result = read_mesh_from_memory(bytes, format, "random");
            EXPECT_FALSE(result.ok());
            EXPECT_TRUE(starts_with(result.status.detail, "random:")) << result.status.detail;
        }
    }
}

}  // namespace
}  // namespace citylod
