#pragma once
//! \file io.h
//! Mesh reading and writing: OBJ, PLY (ASCII, binary little/big endian), OFF and STL in; OBJ, PLY
//! (binary by default) and OFF out. Readers keep double precision, choose a local origin for large
//! coordinates, clean the mesh up (each repair counted in the LoadReport) and fail with one line
//! naming the file, the line or element, and the problem. Writers are atomic: a temporary file is
//! renamed into place, so a failure never leaves a partial output.

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod
{

enum class MeshFormat
{
    unknown,
    obj,
    ply,
    off,
    stl,
};

[[nodiscard]] const char* to_string(MeshFormat format);

//! Format from the file extension (case-insensitive); unknown when the extension names none.
[[nodiscard]] MeshFormat format_from_path(const std::filesystem::path& path);

//! Faces as read: polygon f is indices[offsets[f] .. offsets[f+1]), positions in world coordinates.
struct PolygonSoup
{
    std::vector<Vec3d> points;
    std::vector<std::uint32_t> offsets{0};
    std::vector<std::uint32_t> indices;

    [[nodiscard]] std::size_t face_count() const { return offsets.size() - 1; }
    void add_face(std::span<const std::uint32_t> face)
    {
        indices.insert(indices.end(), face.begin(), face.end());
        offsets.push_back(static_cast<std::uint32_t>(indices.size()));
    }
};

struct ReadOptions
{
    double weld_tolerance_m = 0.0;  //!< 0 welds exactly equal positions only; > 0 also near ones
    bool recentre = true;           //!< store points relative to the bbox centre rounded to the metre
};

//! What the reader found and repaired; every repair is counted, nothing is dropped silently.
struct LoadReport
{
    MeshFormat format = MeshFormat::unknown;
    std::size_t input_vertices = 0;
    std::size_t input_faces = 0;               //!< polygons as read
    std::size_t welded_vertices = 0;           //!< vertices merged into an equal (or near) one
    std::size_t polygons_triangulated = 0;     //!< faces with more than 3 corners
    std::size_t repeated_corners_removed = 0;  //!< consecutive equal corners inside a polygon
    std::size_t degenerate_faces = 0;          //!< zero-area triangles dropped
    std::size_t duplicate_faces = 0;           //!< faces with the same corner set as an earlier one, dropped
    std::size_t faces_flipped = 0;             //!< flipped for a consistent orientation of their component
    std::size_t non_manifold_edges = 0;        //!< edges with more than two faces, split
    std::size_t non_manifold_vertices = 0;     //!< vertices whose faces form several fans, split
    std::size_t vertices_added_by_split = 0;
    std::size_t unreferenced_vertices = 0;     //!< dropped
    std::size_t materials = 0;                 //!< OBJ usemtl names seen (ignored)
    bool had_texcoords = false;                //!< ignored: citylod outputs carry no texture
    bool had_normals = false;                  //!< ignored: normals are recomputed
};

struct LoadedMesh
{
    Mesh mesh;  //!< triangle mesh, points relative to mesh_origin(mesh)
    LoadReport report;
};

//! \return the mesh, or parse_error / io_error / unknown_format / empty_mesh / invalid_geometry with
//! a detail line "<file>[:<line>]: <problem>".
[[nodiscard]] Result<LoadedMesh> read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

//! Same as read_mesh for bytes in memory (fuzzing, archives); \p name is used in messages.
[[nodiscard]] Result<LoadedMesh> read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                                       std::string_view name, const ReadOptions& options = {});

//! Builds the cleaned triangle mesh from a polygon soup (the common back end of all readers).
[[nodiscard]] Result<LoadedMesh> build_mesh(const PolygonSoup& soup, std::string_view name,
                                            const ReadOptions& options = {});

struct WriteOptions
{
    MeshFormat format = MeshFormat::unknown;  //!< unknown: from the file extension
    bool binary = true;                       //!< PLY only
    std::span<const std::int32_t> face_region;              //!< optional per-face "region" (PLY)
    std::span<const std::array<std::uint8_t, 3>> face_color;  //!< optional per-face colour (PLY)
};

//! Writes world coordinates (points + mesh_origin). PLY writes doubles; OBJ and OFF write 17 significant
//! digits, so a round trip is exact.
[[nodiscard]] Status write_mesh(const Mesh& mesh, const std::filesystem::path& path, const WriteOptions& options = {});

//! Writes \p bytes to \p path through a temporary file in the same folder and a rename.
[[nodiscard]] Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace citylod
