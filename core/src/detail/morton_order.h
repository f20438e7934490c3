#pragma once
// Faces in a spatial order: consecutive faces lie close together, so that passes over them in
// that order (the filter's sweeps, the collapse's chunks) touch memory and space coherently.

#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

//! The face indices of \p mesh in Morton order of their centroids (21 bits per axis over the
//! bounding box, ties by index), deleted faces last. The same on any number of threads.
[[nodiscard]] std::vector<std::uint32_t> morton_face_order(const Mesh& mesh);

}  // namespace citylod::detail
