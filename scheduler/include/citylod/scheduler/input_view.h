#pragma once
//! \file input_view.h
//! `buildings/<id>/input_view.json`: a building's input mesh, as loaded, kept for the "before"
//! of the run report's 3D view. The building job writes it next to its LODs and the report is
//! made from it, so a resumed run and a merge of cluster shards show the same input as one
//! uninterrupted run (the input tiles need not be at hand when the report is written).
//!
//! Compact on purpose (docs/outputs.md): points are integers, millimetres in the building's local
//! frame (the manifest's `origin`, the frame of its LOD files), faces are vertex index triples.
//! A building above the face cap keeps only its counts, and the view says why it draws no input:
//! the file and the report's script cost about 25 bytes per face each, so the cap bounds both to
//! some megabytes per building whatever the input.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "citylod/core/mesh.h"
#include "citylod/core/status.h"

namespace citylod::scheduler
{

//! The file name inside a building's folder.
inline constexpr const char* kInputViewFile = "input_view.json";

//! Inputs with more faces keep only their counts. Chosen by us: a browser draws 10^5 triangles
//! of one building at once without trouble, and the two copies (building file, report script)
//! stay near 2.5 MB each.
inline constexpr std::size_t kInputViewFaceCap = 100'000;

struct InputView
{
    std::size_t vertex_count = 0;  //!< of the input, also when not kept
    std::size_t face_count = 0;
    //! Why the mesh is not kept (e.g. above the face cap); empty when points and faces are there.
    std::string omitted;
    std::vector<std::int64_t> points_mm;  //!< x, y, z per vertex, in the building's frame
    std::vector<std::uint32_t> faces;     //!< three vertex indices per face
};

//! Writes \p mesh (a written point is point + mesh_origin - \p frame, rounded to the millimetre;
//! deleted elements are skipped) atomically to \p path; above \p face_cap faces, or with a point
//! that is not finite, only the counts and the reason. \return io_error naming the file.
[[nodiscard]] Status write_input_view(const std::filesystem::path& path, const Mesh& mesh,
                                      const Vec3d& frame, std::size_t face_cap = kInputViewFaceCap);

//! Reads the file back. \return io_error (cannot open) or parse_error naming the file and the
//! JSON path (wrong format, counts that do not match the arrays, an index out of range).
[[nodiscard]] Result<InputView> read_input_view(const std::filesystem::path& path);

}  // namespace citylod::scheduler
