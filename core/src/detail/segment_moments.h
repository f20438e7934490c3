#pragma once
// Area moments of triangle sets and the least-squares plane they define.
//
// A region's plane is the area-weighted PCA of its faces: the plane through the area centroid whose
// normal is the eigenvector of the smallest eigenvalue of the covariance of the surface (each
// triangle integrated exactly, not sampled at its corners). Integrating over the area instead of
// averaging the vertices (the paper fits "all related face vertices", section 3.2) makes the fit
// independent of the triangulation density: a finely meshed strip along one border does not pull
// the plane towards itself.
//
// Moments are additive, so merging two regions costs O(1) and the merged plane follows from the
// summed moments; that is what lets region refinement run on the region graph alone.

#include <array>
#include <cmath>

#include "citylod/core/mesh.h"

#include "segment_eigen.h"

namespace citylod::detail
{

struct AreaMoments
{
    double area = 0.0;
    Vec3d first{0.0, 0.0, 0.0};        // integral of x dA
    std::array<double, 6> second{};    // integral of x x^T dA: xx, xy, xz, yy, yz, zz
    Vec3d vector_area{0.0, 0.0, 0.0};  // sum of A n: orients the plane like the faces

    // Points are taken relative to the frame in which the moments are accumulated; callers pass
    // coordinates relative to a nearby reference point to keep the second moments well scaled.
    void add_triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c)
    {
        const Vec3d cross = OpenMesh::cross(b - a, c - a);
        const double triangle_area = 0.5 * cross.norm();
        area += triangle_area;
        vector_area += 0.5 * cross;
        const Vec3d s = a + b + c;
        first += s * (triangle_area / 3.0);
        // integral over a triangle of x_i x_j dA = A / 12 (sum_k v_ki v_kj + s_i s_j).
        const double w = triangle_area / 12.0;
        const auto term = [&](std::size_t i, std::size_t j)
        { return w * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]); };
        second[0] += term(0, 0);
        second[1] += term(0, 1);
        second[2] += term(0, 2);
        second[3] += term(1, 1);
        second[4] += term(1, 2);
        second[5] += term(2, 2);
    }

    void add(const AreaMoments& other)
    {
        area += other.area;
        first += other.first;
        for (std::size_t k = 0; k < second.size(); ++k)
        {
            second[k] += other.second[k];
        }
        vector_area += other.vector_area;
    }

    [[nodiscard]] Vec3d centroid() const
    {
        return area > 0.0 ? first / area : Vec3d(0.0, 0.0, 0.0);
    }

    // Covariance about the centroid (per unit area).
    [[nodiscard]] Matrix3 covariance() const
    {
        Matrix3 m{};
        if (area <= 0.0)
        {
            return m;
        }
        const Vec3d c = centroid();
        m[0][0] = second[0] / area - c[0] * c[0];
        m[0][1] = second[1] / area - c[0] * c[1];
        m[0][2] = second[2] / area - c[0] * c[2];
        m[1][1] = second[3] / area - c[1] * c[1];
        m[1][2] = second[4] / area - c[1] * c[2];
        m[2][2] = second[5] / area - c[2] * c[2];
        m[1][0] = m[0][1];
        m[2][0] = m[0][2];
        m[2][1] = m[1][2];
        return m;
    }

    // Mean squared distance of the surface to the plane n.x + d = 0 (same frame as the moments).
    [[nodiscard]] double mean_squared_distance(const Plane& plane) const
    {
        if (area <= 0.0)
        {
            return 0.0;
        }
        const Matrix3 cov = covariance();
        const Vec3d& n = plane.normal;
        double spread = 0.0;
        for (std::size_t i = 0; i < 3; ++i)
        {
            for (std::size_t j = 0; j < 3; ++j)
            {
                spread += n[i] * cov[i][j] * n[j];
            }
        }
        const double offset = plane.signed_distance(centroid());
        return std::max(spread, 0.0) + offset * offset;
    }
};

struct PlaneFit
{
    Plane plane;         // in the frame of the moments
    double rms_m = 0.0;  // root mean squared distance of the surface to the plane
    bool valid = false;  // false for zero area
};

[[nodiscard]] inline PlaneFit fit_plane(const AreaMoments& moments)
{
    PlaneFit fit;
    if (!(moments.area > 0.0))
    {
        return fit;
    }
    const Eigen3 eigen = symmetric_eigen(moments.covariance());
    Vec3d normal = eigen.vectors[0];
    // Orient along the region's faces; for a consistently oriented closed mesh that is outward.
    if (OpenMesh::dot(normal, moments.vector_area) < 0.0)
    {
        normal = -normal;
    }
    fit.plane.normal = normal;
    fit.plane.d = -OpenMesh::dot(normal, moments.centroid());
    fit.rms_m = std::sqrt(std::max(eigen.values[0], 0.0));
    fit.valid = true;
    return fit;
}

// The same plane expressed in a frame whose origin is at \p offset of the current one
// (x_new = x_old - offset).
[[nodiscard]] inline Plane shift_plane(const Plane& plane, const Vec3d& offset)
{
    return Plane{plane.normal, plane.d + OpenMesh::dot(plane.normal, offset)};
}

}  // namespace citylod::detail
