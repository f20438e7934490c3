#pragma once
//! \file io.h
//! Mesh reading and writing: OBJ, PLY (ASCII, binary little/big endian), OFF and STL in; OBJ, PLY
//! (binary by default) and OFF out. Readers keep double precision, choose a local origin for large
//! coordinates, clean the mesh up (each repair counted in the LoadReport) and fail with one line
//! naming the file, the line or element, and the problem. Writers are atomic: a temporary file is
//! renamed into place, so a failure never leaves a partial output.

#include <array>
#include <cstdint>
#include <cstdio>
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
    //! 0 welds exactly equal positions only; > 0 also vertices closer than this (chains of near
    //! vertices merge transitively, into the lowest index of the chain).
    double weld_tolerance_m = 0.0;
    //! Store points relative to the bbox centre of the referenced vertices rounded to the metre, so
    //! UTM/RD-sized coordinates keep full precision in the algorithms; false keeps the origin at 0.
    bool recentre = true;
};

//! bad_params when weld_tolerance_m is negative or not finite.
[[nodiscard]] Status validate(const ReadOptions& options);

//! What the reader found and repaired; every repair is counted, nothing is dropped silently.
struct LoadReport
{
    MeshFormat format = MeshFormat::unknown;
    std::size_t input_vertices = 0;
    std::size_t input_faces = 0;               //!< polygons as read
    std::size_t welded_vertices = 0;           //!< vertices merged into an equal (or near) one
    std::size_t polygons_triangulated = 0;     //!< faces with more than 3 corners
    std::size_t repeated_corners_removed = 0;  //!< consecutive equal corners inside a polygon
    //! Dropped: zero-area triangles, triangles with a repeated corner and polygons left with fewer
    //! than 3 distinct corners.
    std::size_t degenerate_faces = 0;
    std::size_t duplicate_faces = 0;  //!< faces with the same corner set as an earlier one, dropped
    std::size_t faces_flipped = 0;    //!< flipped for a consistent orientation of their component
    //! Edges with more than two faces: the first consistently oriented pair (in face order) stays
    //! connected, the other faces are cut off the edge by vertex splits.
    std::size_t non_manifold_edges = 0;
    //! Edges whose two faces cannot be oriented consistently (Moebius-like strips), cut apart.
    std::size_t non_orientable_edges = 0;
    //! Vertices whose faces formed several fans (bowties, and the ends of cut edges), one copy per
    //! fan.
    std::size_t non_manifold_vertices = 0;
    std::size_t vertices_added_by_split = 0;
    std::size_t unreferenced_vertices = 0;  //!< dropped
    //! Faces OpenMesh still refused (should not happen): added with their own vertex copies.
    std::size_t faces_detached = 0;
    std::size_t materials = 0;  //!< distinct OBJ usemtl names seen (ignored)
    std::size_t groups = 0;     //!< OBJ o/g statements seen (ignored)
    std::size_t ignored_statements =
        0;  //!< other OBJ statements (mtllib, s, l, unknown ...), ignored
    std::size_t ignored_elements = 0;  //!< PLY records of elements other than vertex and face
    bool had_texcoords = false;        //!< ignored: citylod outputs carry no texture
    bool had_normals = false;          //!< ignored: normals are recomputed
};

struct LoadedMesh
{
    Mesh mesh;  //!< triangle mesh, points relative to mesh_origin(mesh)
    LoadReport report;
};

//! Reads, cleans up and repairs a mesh; never throws.
//! \return the mesh (face f has a unit normal; nothing dropped silently, see LoadReport), or
//! - io_error: missing, unreadable or a directory;
//! - unknown_format: the extension names no supported format;
//! - parse_error: malformed, truncated, garbage, bad or out-of-range indices, faces with < 3
//! corners;
//! - invalid_geometry: NaN or infinite coordinates, or coordinates beyond 1e15 in magnitude;
//! - empty_mesh: an empty file, or no face (left after dropping degenerate and duplicate ones);
//! - bad_params: see validate(ReadOptions);
//! with one detail line "<file>:<line>: <problem>" (text formats) or "<file>: <element>:
//! <problem>".
[[nodiscard]] Result<LoadedMesh> read_mesh(const std::filesystem::path& path,
                                           const ReadOptions& options = {});

//! Same as read_mesh for bytes in memory (fuzzing, archives); \p name is used in messages.
[[nodiscard]] Result<LoadedMesh> read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                                       std::string_view name,
                                                       const ReadOptions& options = {});

//! read_mesh's result as a plain triangle list, for callers that need no mesh topology (a city
//! tile is only indexed and cut): vertex i, face f and the boundary are those of read_mesh's mesh.
struct LoadedSoup
{
    std::vector<Vec3d> points;    //!< relative to origin, as the mesh's points
    Vec3d origin{0.0, 0.0, 0.0};  //!< mesh_origin() of read_mesh's mesh
    std::vector<std::array<std::uint32_t, 3>> triangles;  //!< corners in the face's vertex order
    std::vector<std::uint32_t> boundary_vertices;  //!< sorted; those Mesh::is_boundary reports
    LoadReport report;
};

//! Same reading, clean-up, repair, report and errors as read_mesh, without building the OpenMesh
//! halfedge structure (the costliest step of a read and most of its memory); never throws.
[[nodiscard]] Result<LoadedSoup> read_soup(const std::filesystem::path& path,
                                           const ReadOptions& options = {});

//! Builds the cleaned triangle mesh from a polygon soup (the common back end of all readers), in
//! this order: weld (exact, then near), drop repeated consecutive corners, triangulate polygons,
//! drop degenerate then duplicate faces, orient each component, split non-manifold edges and
//! vertices, drop unreferenced vertices. Vertex and face order follow the soup's (split copies
//! appended), so a clean soup comes back index for index.
[[nodiscard]] Result<LoadedMesh> build_mesh(const PolygonSoup& soup, std::string_view name,
                                            const ReadOptions& options = {});

struct WriteOptions
{
    MeshFormat format = MeshFormat::unknown;  //!< unknown: from the file extension
    bool binary = true;                       //!< PLY only
    //! Optional per-face "region" (PLY only), indexed by FaceHandle::idx(): size must be n_faces().
    std::span<const std::int32_t> face_region = {};
    //! Optional per-face red/green/blue (PLY only), indexed like face_region.
    std::span<const std::array<std::uint8_t, 3>> face_color = {};
    //! PLY only: the header's comment, saying which frame the coordinates are in for a caller
    //! that wrote them relative to some origin of its own; empty: world coordinates.
    std::string_view ply_comment = {};
};

//! Writes world coordinates (points + mesh_origin) of the non-deleted elements. PLY writes doubles;
//! OBJ and OFF write 17 significant digits, so a round trip is exact.
//! \return unknown_format (no writer for the format: OBJ, PLY and OFF only), bad_params (per-face
//! arrays of the wrong size) or io_error naming the path; on failure no file is left behind.
[[nodiscard]] Status write_mesh(const Mesh& mesh, const std::filesystem::path& path,
                                const WriteOptions& options = {});

//! Writes \p bytes to \p path through a temporary file in the same folder and a rename, so \p path
//! holds either its old content or all of \p bytes. \return io_error naming the path on failure,
//! with the temporary file removed.
[[nodiscard]] Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

//! How many names temp_path_for gives one writer to try before it gives up.
inline constexpr int kTempPathAttempts = 8;

//! A hidden name in \p path's folder for a file that is renamed over \p path once complete (the
//! same folder keeps the rename atomic): ".<file name>.<kind>-<clock>-<serial>-<attempt>", \p kind
//! telling apart the temporaries of one writer. Unique within the process by a counter and across
//! processes very likely by a clock, not certainly: create the file exclusively (fopen "wbx", a
//! hard link) and, when the name exists, ask again with the next \p attempt, up to
//! kTempPathAttempts. This is the name write_file_atomic and StagedFiles use.
[[nodiscard]] std::filesystem::path temp_path_for(const std::filesystem::path& path,
                                                  std::string_view kind, int attempt);

//! Creates, exclusively, the first free temp_path_for(\p path, \p kind, attempt) and opens it for
//! writing; its name goes to \p temp only once the file is the caller's, so cleaning up never
//! removes someone else's. \return nullptr with errno set on failure (EEXIST: every attempt's
//! name was taken). write_file_atomic, StagedFiles and the streamed city outputs use it.
[[nodiscard]] std::FILE* create_temp_for(const std::filesystem::path& path, std::string_view kind,
                                         std::filesystem::path& temp);

//! The outputs of one command, written all or nothing: each write goes to a temporary file next to
//! its destination (as write_file_atomic's), and commit() renames them all into place only once
//! every write succeeded. Destroying an uncommitted batch removes its temporary files, so a failed
//! write leaves every destination as it was. The destinations are checked first (a folder or a
//! repeated path is refused before any rename), and a rename that still fails during commit()
//! puts back the files renamed before it (kept under a hard link meanwhile; a file system without
//! hard links keeps the new file there). Only a crash in the middle of commit() can leave part of
//! a batch.
class StagedFiles
{
public:
    StagedFiles() = default;
    StagedFiles(const StagedFiles&) = delete;
    StagedFiles& operator=(const StagedFiles&) = delete;
    ~StagedFiles();

    //! Writes \p bytes to a temporary file for \p path. \return io_error naming \p path (also
    //! when \p path is already staged in this batch); the batch is then discarded.
    [[nodiscard]] Status write(const std::filesystem::path& path, std::string_view bytes);
    //! write_mesh into the batch: same formats, options and errors; the batch is discarded on one.
    [[nodiscard]] Status write_mesh(const Mesh& mesh, const std::filesystem::path& path,
                                    const WriteOptions& options = {});
    //! Creates \p folder and its missing parents for the batch's files. The folders it had to
    //! create belong to the batch: discarding it removes those left empty, so a failed command
    //! leaves no empty folders behind either. \return io_error naming \p folder.
    [[nodiscard]] Status create_folders(const std::filesystem::path& folder);
    //! Renames every staged file into place, in the order written. \return io_error naming the
    //! destination that could not be replaced; the files already renamed are put back as they
    //! were and the remaining temporary files are removed.
    [[nodiscard]] Status commit();
    //! Removes every temporary file and the batch's own folders that are empty; no destination
    //! is touched.
    void discard() noexcept;

    [[nodiscard]] std::size_t size() const { return staged_.size(); }

private:
    struct Staged
    {
        std::filesystem::path temp;
        std::filesystem::path target;
    };
    std::vector<Staged> staged_;
    std::vector<std::filesystem::path> created_folders_;  // parents before children
};

}  // namespace citylod
