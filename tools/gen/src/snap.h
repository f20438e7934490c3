#pragma once
// Moving a point onto the planes it should lie on, as far as they are independent.

#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::gen::detail
{

// The point nearest to \p p that lies on every plane of \p planes, solved in the eigenbasis of
// sum(n n^T): directions the planes fix (eigenvalue > 1e-12) are solved exactly, others keep p's
// coordinate, and a direction whose step would exceed \p max_step is left alone too. With more
// than three planes the solution is the least-squares one.
[[nodiscard]] Vec3d snap_to_planes(const Vec3d& p, const std::vector<Plane>& planes,
                                   double max_step);

// Eigen-decomposition of a symmetric 3x3 matrix (Jacobi rotations): values and unit vectors
// (columns of vectors).
void symmetric_eigen(const double matrix[3][3], double values[3], double vectors[3][3]);

}  // namespace citylod::gen::detail
