// A hand-written 3x3 Jacobi eigen solver: the only linear algebra gen needs, not worth a library.

#include "snap.h"

#include <cmath>

namespace citylod::gen::detail
{

void symmetric_eigen(const double matrix[3][3], double values[3], double vectors[3][3])
{
    double a[3][3];
    for (int i = 0; i < 3; ++i)
    {
        for (int j = 0; j < 3; ++j)
        {
            a[i][j] = matrix[i][j];
            vectors[i][j] = i == j ? 1.0 : 0.0;
        }
    }
    for (int sweep = 0; sweep < 50; ++sweep)
    {
        const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if (off < 1e-30)
        {
            break;
        }
        for (int p = 0; p < 2; ++p)
        {
            for (int q = p + 1; q < 3; ++q)
            {
                if (a[p][q] == 0.0)
                {
                    continue;
                }
                const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                                 (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0);
                const double s = t * c;
                for (int k = 0; k < 3; ++k)
                {
                    const double akp = a[k][p];
                    const double akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k)
                {
                    const double apk = a[p][k];
                    const double aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k)
                {
                    const double vkp = vectors[k][p];
                    const double vkq = vectors[k][q];
                    vectors[k][p] = c * vkp - s * vkq;
                    vectors[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    for (int i = 0; i < 3; ++i)
    {
        values[i] = a[i][i];
    }
}

Vec3d snap_to_planes(const Vec3d& p, const std::vector<Plane>& planes, double max_step)
{
    if (planes.empty())
    {
        return p;
    }
    if (planes.size() == 1)
    {
        const Plane& plane = planes[0];
        return p - plane.normal * plane.signed_distance(p);
    }
    // Minimise sum (n.x + d)^2: A x = b with A = sum n n^T, b = -sum d n; solve for the step
    // x - p from the residual r = b - A p.
    double a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    Vec3d residual(0, 0, 0);
    for (const Plane& plane : planes)
    {
        for (int i = 0; i < 3; ++i)
        {
            for (int j = 0; j < 3; ++j)
            {
                a[i][j] += plane.normal[i] * plane.normal[j];
            }
        }
        residual -= plane.normal * plane.signed_distance(p);
    }
    double values[3];
    double vectors[3][3];
    symmetric_eigen(a, values, vectors);
    Vec3d step(0, 0, 0);
    for (int k = 0; k < 3; ++k)
    {
        if (values[k] <= 1e-12)
        {
            continue;
        }
        const Vec3d u(vectors[0][k], vectors[1][k], vectors[2][k]);
        const double along = OpenMesh::dot(u, residual) / values[k];
        if (std::abs(along) <= max_step)
        {
            step += u * along;
        }
    }
    return p + step;
}

}  // namespace citylod::gen::detail
