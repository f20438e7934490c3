#pragma once
// Helpers of the I/O tests: a scratch folder, fixture writing, and topology checks.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

namespace citylod::io_test
{

//! The reader's message must name the in-memory file and the line: "<name>:<line>: ...".
inline void expect_error_at(const Result<LoadedMesh>& result, Errc code, const std::string& name,
                            int line)
{
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status.code, code) << result.status.detail;
    EXPECT_EQ(result.status.detail.rfind(name + ":" + std::to_string(line) + ": ", 0), 0U)
        << result.status.detail;
}

//! A fresh folder under the system temp directory, removed with everything in it at scope exit.
class ScratchDir
{
public:
    ScratchDir()
    {
        static std::atomic<int> counter{0};
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = "citylod_io_";
        name +=
            info != nullptr ? std::string(info->test_suite_name()) + "_" + info->name() : "test";
        name += "_" + std::to_string(counter.fetch_add(1));
        path_ = std::filesystem::temp_directory_path() / name;
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~ScratchDir()
    {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::filesystem::path operator/(std::string_view name) const
    {
        return path_ / name;
    }

    //! Writes \p bytes to a file in the folder and returns its path.
    std::filesystem::path write(std::string_view name, std::string_view bytes) const
    {
        const std::filesystem::path file = path_ / name;
        std::ofstream out(file, std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        return file;
    }

    [[nodiscard]] std::vector<std::string> entries() const
    {
        std::vector<std::string> names;
        for (const auto& entry : std::filesystem::directory_iterator(path_))
        {
            names.push_back(entry.path().filename().string());
        }
        return names;
    }

private:
    std::filesystem::path path_;
};

inline std::string read_all(const std::filesystem::path& path)
{
    std::string bytes(static_cast<std::size_t>(std::filesystem::file_size(path)), '\0');
    std::ifstream in(path, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
}

//! Appends the raw bytes of \p value, reversed when \p big_endian (tests run on little-endian
//! hosts).
template <class T>
void append_raw(std::string& out, T value, bool big_endian = false)
{
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (big_endian)
    {
        std::reverse(bytes, bytes + sizeof(T));
    }
    out.append(bytes, sizeof(T));
}

//! Total area of the polygons of a soup (fan triangulation: exact for the planar convex test
//! faces).
inline double soup_area(const PolygonSoup& soup)
{
    double area = 0.0;
    for (std::size_t f = 0; f < soup.face_count(); ++f)
    {
        const Vec3d& a = soup.points[soup.indices[soup.offsets[f]]];
        for (std::uint32_t i = soup.offsets[f] + 1; i + 1 < soup.offsets[f + 1]; ++i)
        {
            const Vec3d& b = soup.points[soup.indices[i]];
            const Vec3d& c = soup.points[soup.indices[i + 1]];
            area += 0.5 * OpenMesh::cross(b - a, c - a).norm();
        }
    }
    return area;
}

//! Number of fans the faces around \p v form: faces are in one fan when a chain of faces sharing an
//! edge at v joins them. A manifold vertex has exactly one (or none, if isolated).
inline int fan_count(const Mesh& mesh, VertexHandle v)
{
    std::vector<FaceHandle> faces;
    for (auto f : mesh.faces())
    {
        for (auto fv : f.vertices())
        {
            if (fv == v)
            {
                faces.push_back(f);
            }
        }
    }
    std::vector<std::size_t> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0U);
    const auto find = [&](std::size_t x)
    {
        while (parent[x] != x)
        {
            x = parent[x];
        }
        return x;
    };
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        for (auto h : mesh.fh_range(faces[i]))
        {
            if (mesh.from_vertex_handle(h) != v && mesh.to_vertex_handle(h) != v)
            {
                continue;
            }
            const FaceHandle other = mesh.face_handle(mesh.opposite_halfedge_handle(h));
            for (std::size_t j = 0; j < faces.size(); ++j)
            {
                if (faces[j] == other)
                {
                    parent[find(i)] = find(j);
                }
            }
        }
    }
    int fans = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        fans += find(i) == i ? 1 : 0;
    }
    return fans;
}

//! The halfedge structure is consistent, and equal to what add_face builds from the same faces:
//! the reader links halfedges itself, so this is checked against OpenMesh's own construction.
inline void expect_valid_halfedges(const Mesh& mesh)
{
    for (auto h : mesh.halfedges())
    {
        ASSERT_EQ(mesh.prev_halfedge_handle(mesh.next_halfedge_handle(h)), h);
        ASSERT_EQ(mesh.from_vertex_handle(mesh.next_halfedge_handle(h)), mesh.to_vertex_handle(h));
        ASSERT_EQ(mesh.to_vertex_handle(mesh.opposite_halfedge_handle(h)),
                  mesh.from_vertex_handle(h));
        ASSERT_EQ(mesh.face_handle(mesh.next_halfedge_handle(h)), mesh.face_handle(h));
    }
    for (auto v : mesh.vertices())
    {
        ASSERT_EQ(mesh.from_vertex_handle(mesh.halfedge_handle(v)), v);
        bool boundary = false;
        for (auto h : mesh.voh_range(v))
        {
            boundary = boundary || mesh.is_boundary(h);
        }
        ASSERT_EQ(mesh.is_boundary(mesh.halfedge_handle(v)), boundary) << "vertex " << v.idx();
    }
    Mesh reference;
    for (auto v : mesh.vertices())
    {
        reference.add_vertex(mesh.point(v));
    }
    for (auto f : mesh.faces())
    {
        std::vector<VertexHandle> corners;
        for (auto v : mesh.fv_range(f))
        {
            corners.push_back(v);
        }
        ASSERT_TRUE(reference.add_face(corners).is_valid()) << "add_face refuses face " << f.idx();
    }
    ASSERT_EQ(reference.n_edges(), mesh.n_edges());
    for (auto f : mesh.faces())
    {
        std::vector<int> ours;
        std::vector<int> theirs;
        for (auto g : mesh.ff_range(f))
        {
            ours.push_back(g.idx());
        }
        for (auto g : reference.ff_range(FaceHandle(f.idx())))
        {
            theirs.push_back(g.idx());
        }
        std::sort(ours.begin(), ours.end());
        std::sort(theirs.begin(), theirs.end());
        ASSERT_EQ(ours, theirs) << "face " << f.idx();
    }
}

//! Every vertex has at most one fan, and OpenMesh agrees (at most one outgoing boundary halfedge).
inline void expect_manifold(const Mesh& mesh)
{
    expect_valid_halfedges(mesh);
    for (auto v : mesh.vertices())
    {
        EXPECT_LE(fan_count(mesh, v), 1) << "vertex " << v.idx() << " has several fans";
        EXPECT_TRUE(mesh.is_manifold(v)) << "vertex " << v.idx();
    }
}

//! Every face of the mesh has a unit normal that agrees with its corners' orientation.
inline void expect_face_normals(const Mesh& mesh)
{
    for (auto f : mesh.faces())
    {
        const Vec3d n = mesh.normal(f);
        EXPECT_NEAR(n.norm(), 1.0, 1e-12) << "face " << f.idx();
        std::vector<Vec3d> p;
        for (auto v : f.vertices())
        {
            p.push_back(mesh.point(v));
        }
        const Vec3d geometric = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
        EXPECT_GT(OpenMesh::dot(geometric, n), 0.0) << "face " << f.idx();
    }
}

//! Relative difference used by the round-trip checks, scaled by the magnitude of the coordinates.
inline double relative_error(const Vec3d& a, const Vec3d& b)
{
    const double scale = std::max({1.0, std::abs(a[0]), std::abs(a[1]), std::abs(a[2])});
    return (a - b).norm() / scale;
}

//! World position of vertex \p v.
inline Vec3d world(const Mesh& mesh, VertexHandle v)
{
    return mesh.point(v) + mesh_origin(mesh);
}

}  // namespace citylod::io_test
