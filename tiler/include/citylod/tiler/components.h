#pragma once
//! \file components.h
//! Splitting a mesh into its connected components (the `components` building split).

#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::tiler
{

//! Per face: the index of its connected component (faces connected through shared vertices).
//! Components are numbered in the order of their lowest face index, so the numbering is
//! deterministic.
[[nodiscard]] std::vector<int> face_components(const Mesh& mesh, int& component_count);

//! One mesh per component, in component order, each keeping the input's origin.
[[nodiscard]] std::vector<Mesh> split_components(const Mesh& mesh);

}  // namespace citylod::tiler
