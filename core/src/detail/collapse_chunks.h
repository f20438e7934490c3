#pragma once
// The collapse of a large mesh in chunks (CollapseParams::chunk_faces): cut along a space-filling
// curve, the cheap collapses of each chunk in parallel, then the one greedy collapse on the mesh
// joined again.

#include <cstdint>
#include <optional>
#include <span>

#include "citylod/core/collapse.h"

namespace citylod::detail
{

//! Whether collapse() cuts \p mesh into chunks first.
[[nodiscard]] bool collapses_in_chunks(const Mesh& mesh, const CollapseParams& params);

//! collapse() on a mesh collapses_in_chunks() accepts; arguments as collapse(), already checked.
//! \p cancelled: whether the progress callback cancelled; cancelled in the chunks, \p mesh is left
//! as it was but for the repair of its degenerate faces.
//! Returns nothing when the chunks could not be joined into one manifold mesh again (not seen:
//! the faces around the seams never change), in which case \p mesh is unchanged but for the
//! repair of its degenerate faces and the caller collapses it whole.
[[nodiscard]] std::optional<CollapseReport> collapse_in_chunks(
    Mesh& mesh, const Structure& structure, const CollapseParams& params,
    std::span<const std::uint8_t> locked_vertices, std::span<const std::size_t> snapshot_vertices,
    const Progress* progress, bool& cancelled);

}  // namespace citylod::detail
