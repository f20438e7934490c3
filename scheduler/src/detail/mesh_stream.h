#pragma once
// Mesh files bigger than memory should hold: our own OBJ/PLY files read back exactly as write_mesh
// wrote them (no welding or repair, so every face survives), and a file written piece by piece
// in the same layout, atomically (temporary name, then rename).

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string_view>
#include <vector>

#include "citylod/core/io.h"

namespace citylod::scheduler::detail
{

//! Points in the file's coordinates, triangles as 0-based indices.
struct WrittenMesh
{
    std::vector<Vec3d> points;
    std::vector<std::array<std::uint32_t, 3>> triangles;
};

//! An .obj or .ply file in write_mesh's layout (no per-face attributes). parse_error naming the
//! file for anything else (a file citylod did not write, or a truncated one), io_error when it
//! cannot be read.
[[nodiscard]] Result<WrittenMesh> read_written_mesh(const std::filesystem::path& path);

//! One OBJ or PLY file in write_mesh's layout whose vertex and face counts are known up front:
//! parts are added one at a time (vertices go to the file, faces to a side file appended at the
//! end), so only one part is in memory. Nothing appears at the path until commit() succeeds.
class StreamedMeshFile
{
public:
    //! \p format obj or ply; \p binary for PLY only. \p frame names the frame the points are
    //! given in, for the PLY header's comment.
    [[nodiscard]] static Result<StreamedMeshFile> open(const std::filesystem::path& path,
                                                       MeshFormat format, bool binary,
                                                       std::size_t vertices, std::size_t faces,
                                                       std::string_view frame);
    StreamedMeshFile(StreamedMeshFile&& other) noexcept;
    StreamedMeshFile& operator=(StreamedMeshFile&&) = delete;
    StreamedMeshFile(const StreamedMeshFile&) = delete;
    StreamedMeshFile& operator=(const StreamedMeshFile&) = delete;
    //! Removes the temporary files when commit() was not reached.
    ~StreamedMeshFile();

    //! Appends \p part, its points shifted by \p offset.
    [[nodiscard]] Status add(const WrittenMesh& part, const Vec3d& offset);
    //! Checks the counts given to open(), joins the faces to the vertices and renames into place.
    [[nodiscard]] Status commit();

private:
    StreamedMeshFile() = default;
    [[nodiscard]] Status fail(const std::string& reason);
    void discard();

    std::filesystem::path path_;
    std::filesystem::path vertex_temp_;
    std::filesystem::path face_temp_;
    std::FILE* vertex_file_ = nullptr;
    std::FILE* face_file_ = nullptr;
    MeshFormat format_ = MeshFormat::obj;
    bool binary_ = true;
    std::size_t vertices_expected_ = 0;
    std::size_t faces_expected_ = 0;
    std::size_t vertices_ = 0;
    std::size_t faces_ = 0;
};

}  // namespace citylod::scheduler::detail
