// The sweeps of one filter iteration. References:
//   S. Li, L. Nan, "Feature-preserving 3D mesh simplification for urban buildings", ISPRS Journal
//   of Photogrammetry and Remote Sensing 173 (2021), section 3.1: eq. (1) face normals, eq. (2)-(3)
//   bilateral normal filtering over an adaptive neighbourhood, eq. (5) vertex update.
// Hot loops index flat arrays only; nothing here allocates except normal_dispersion_deg's scratch
// on its first use and neighbourhood_normals (once per filter call).

#include "detail/filter_sweeps.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "detail/filter_blocks.h"
#include "detail/filter_exp.h"

namespace citylod::detail
{
namespace
{

// A face whose cross product is this small relative to its squared edges has no trustworthy
// normal (a sliver of about 1e-10 rad); it keeps its previous one.
constexpr double kDegenerateRatio = 1e-10;

[[nodiscard]] bool has_normal(const Vec3d& n)
{
    return n.sqrnorm() > 0.0;
}

// Writes the normalised sum, or the face's own normal when the sum vanished (every weight
// underflowed, or a face without a defined normal).
void store_filtered(double sx, double sy, double sz, const Vec3d& own, Vec3d& out)
{
    const double norm2 = sx * sx + sy * sy + sz * sz;
    if (norm2 > std::numeric_limits<double>::min())
    {
        const double inverse = 1.0 / std::sqrt(norm2);
        out = Vec3d(sx * inverse, sy * inverse, sz * inverse);
    }
    else
    {
        out = own;
    }
}

// The bilateral exponent of eq. (2): -d^2 / (2 sigma^2) - (1 - n_i.n_j)^2 / (1 - cos theta)^2, for
// one neighbour (double) or two (Double2); the weight is A_j exp(exponent).
template <bool kAlpha, bool kBeta, class T>
[[nodiscard]] T bilateral_exponent(T distance2, T dot, double inverse_two_sigma2,
                                   double inverse_beta_scale)
{
    T exponent{};
    if constexpr (kAlpha)
    {
        exponent -= distance2 * inverse_two_sigma2;
    }
    if constexpr (kBeta)
    {
        const T t = 1.0 - dot;
        exponent -= t * t * inverse_beta_scale;
    }
    return exponent;
}

template <bool kAlpha, bool kBeta>
void filter_topological_impl(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                             const NormalKernel& kernel, std::span<Vec3d> filtered)
{
    constexpr bool kWeighted = kAlpha || kBeta;
    const double cos_theta = kernel.cos_theta;
    const double inverse_two_sigma2 = kernel.inverse_two_sigma2;
    const double inverse_beta_scale = kernel.inverse_beta_scale;
    const std::uint32_t* neighbours = topology.face_faces.data();
    for_each_block(
        topology.n_faces,
        [&](std::size_t begin, std::size_t end, std::size_t)
        {
            for (std::size_t f = begin; f != end; ++f)
            {
                const FaceGeometry& fi = faces[f];
                if (topology.face_alive[f] == 0)
                {
                    filtered[f] = Vec3d(0.0, 0.0, 0.0);
                    continue;
                }
                const double nx = fi.normal[0];
                const double ny = fi.normal[1];
                const double nz = fi.normal[2];
                const double cx = fi.centroid[0];
                const double cy = fi.centroid[1];
                const double cz = fi.centroid[2];
                // Neighbours two at a time; the lane sums are added in a fixed order afterwards.
                Double2 sx = {0.0, 0.0};
                Double2 sy = {0.0, 0.0};
                Double2 sz = {0.0, 0.0};
                std::size_t k = topology.face_face_begin[f];
                const std::size_t last = topology.face_face_begin[f + 1];
                for (; k + 2 <= last; k += 2)
                {
                    const FaceGeometry& a = faces[neighbours[k]];
                    const FaceGeometry& b = faces[neighbours[k + 1]];
                    const Double2 mx = {a.normal[0], b.normal[0]};
                    const Double2 my = {a.normal[1], b.normal[1]};
                    const Double2 mz = {a.normal[2], b.normal[2]};
                    const Double2 dot = nx * mx + ny * my + nz * mz;
                    Double2 w = {a.area, b.area};
                    if constexpr (kWeighted)
                    {
                        const Double2 dx = cx - Double2{a.centroid[0], b.centroid[0]};
                        const Double2 dy = cy - Double2{a.centroid[1], b.centroid[1]};
                        const Double2 dz = cz - Double2{a.centroid[2], b.centroid[2]};
                        w *= kernel_exp(bilateral_exponent<kAlpha, kBeta>(
                            dx * dx + dy * dy + dz * dz, dot, inverse_two_sigma2,
                            inverse_beta_scale));
                    }
                    // The neighbourhood test (dot > cos theta) as a mask: it is unpredictable on
                    // noisy input.
                    w = std::bit_cast<Double2>(std::bit_cast<Int2>(w) & (dot > cos_theta));
                    sx += w * mx;
                    sy += w * my;
                    sz += w * mz;
                }
                // The face itself: distance 0 and dot 1, so alpha = beta = 1.
                double tx = fi.area * nx + (sx[0] + sx[1]);
                double ty = fi.area * ny + (sy[0] + sy[1]);
                double tz = fi.area * nz + (sz[0] + sz[1]);
                if (k < last)
                {
                    const FaceGeometry& a = faces[neighbours[k]];
                    const double dot = nx * a.normal[0] + ny * a.normal[1] + nz * a.normal[2];
                    double w = a.area;
                    if constexpr (kWeighted)
                    {
                        const double dx = cx - a.centroid[0];
                        const double dy = cy - a.centroid[1];
                        const double dz = cz - a.centroid[2];
                        w *= kernel_exp(bilateral_exponent<kAlpha, kBeta>(
                            dx * dx + dy * dy + dz * dz, dot, inverse_two_sigma2,
                            inverse_beta_scale));
                    }
                    w = dot > cos_theta ? w : 0.0;
                    tx += w * a.normal[0];
                    ty += w * a.normal[1];
                    tz += w * a.normal[2];
                }
                store_filtered(tx, ty, tz, fi.normal, filtered[f]);
            }
        });
}

// Sums w_j n_j over a batch of neighbours (eq. 3), two at a time, with their centroid distances
// already known; the lane sums are added in a fixed order.
template <bool kAlpha, bool kBeta>
void accumulate_batch(std::span<const FaceGeometry> faces, const std::uint32_t* index,
                      const double* distance2, std::size_t n, const Vec3d& normal,
                      const NormalKernel& kernel, double& tx, double& ty, double& tz)
{
    const double nx = normal[0];
    const double ny = normal[1];
    const double nz = normal[2];
    Double2 sx = {0.0, 0.0};
    Double2 sy = {0.0, 0.0};
    Double2 sz = {0.0, 0.0};
    std::size_t k = 0;
    for (; k + 2 <= n; k += 2)
    {
        const FaceGeometry& a = faces[index[k]];
        const FaceGeometry& b = faces[index[k + 1]];
        const Double2 mx = {a.normal[0], b.normal[0]};
        const Double2 my = {a.normal[1], b.normal[1]};
        const Double2 mz = {a.normal[2], b.normal[2]};
        Double2 w = {a.area, b.area};
        if constexpr (kAlpha || kBeta)
        {
            const Double2 dot = nx * mx + ny * my + nz * mz;
            const Double2 d2 = {distance2[k], distance2[k + 1]};
            w *= kernel_exp(bilateral_exponent<kAlpha, kBeta>(d2, dot, kernel.inverse_two_sigma2,
                                                              kernel.inverse_beta_scale));
        }
        sx += w * mx;
        sy += w * my;
        sz += w * mz;
    }
    tx += sx[0] + sx[1];
    ty += sy[0] + sy[1];
    tz += sz[0] + sz[1];
    if (k < n)
    {
        const FaceGeometry& a = faces[index[k]];
        double w = a.area;
        if constexpr (kAlpha || kBeta)
        {
            const double dot = nx * a.normal[0] + ny * a.normal[1] + nz * a.normal[2];
            w *= kernel_exp(bilateral_exponent<kAlpha, kBeta>(
                distance2[k], dot, kernel.inverse_two_sigma2, kernel.inverse_beta_scale));
        }
        tx += w * a.normal[0];
        ty += w * a.normal[1];
        tz += w * a.normal[2];
    }
}

template <bool kAlpha, bool kBeta>
void filter_geometric_impl(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                           const FaceGrid& grid, double radius, const NormalKernel& kernel,
                           std::span<Vec3d> filtered)
{
    // Candidates within the radius are gathered (branch-free) into a batch on the stack, then
    // weighted in pairs like the topological neighbours.
    constexpr std::size_t kBatch = 128;
    const double radius2 = radius * radius;
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       std::array<std::uint32_t, kBatch> index{};
                       std::array<double, kBatch> distance2{};
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           const FaceGeometry& fi = faces[f];
                           if (topology.face_alive[f] == 0)
                           {
                               filtered[f] = Vec3d(0.0, 0.0, 0.0);
                               continue;
                           }
                           const double cx = fi.centroid[0];
                           const double cy = fi.centroid[1];
                           const double cz = fi.centroid[2];
                           double tx = 0.0;  // the face itself comes from the grid (distance 0)
                           double ty = 0.0;
                           double tz = 0.0;
                           std::size_t n = 0;
                           grid.for_each_candidate(
                               fi.centroid,
                               [&](std::uint32_t g)
                               {
                                   const FaceGeometry& fj = faces[g];
                                   const double dx = cx - fj.centroid[0];
                                   const double dy = cy - fj.centroid[1];
                                   const double dz = cz - fj.centroid[2];
                                   const double d2 = dx * dx + dy * dy + dz * dz;
                                   index[n] = g;
                                   distance2[n] = d2;
                                   n += d2 <= radius2 ? 1U : 0U;
                                   if (n == kBatch)
                                   {
                                       accumulate_batch<kAlpha, kBeta>(
                                           faces, index.data(), distance2.data(), n, fi.normal,
                                           kernel, tx, ty, tz);
                                       n = 0;
                                   }
                               });
                           accumulate_batch<kAlpha, kBeta>(faces, index.data(), distance2.data(), n,
                                                           fi.normal, kernel, tx, ty, tz);
                           store_filtered(tx, ty, tz, fi.normal, filtered[f]);
                       }
                   });
}

}  // namespace

void compute_face_geometry(const FilterTopology& topology, std::span<const Vec3d> points,
                           std::span<FaceGeometry> faces, BlockPartials& partials)
{
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t block)
                   {
                       double perimeter_sum = 0.0;
                       std::size_t degenerate = 0;
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           if (topology.face_alive[f] == 0)
                           {
                               continue;
                           }
                           const auto& c = topology.corners[f];
                           const Vec3d& p0 = points[c[0]];
                           const Vec3d& p1 = points[c[1]];
                           const Vec3d& p2 = points[c[2]];
                           const double ax = p1[0] - p0[0];
                           const double ay = p1[1] - p0[1];
                           const double az = p1[2] - p0[2];
                           const double bx = p2[0] - p0[0];
                           const double by = p2[1] - p0[1];
                           const double bz = p2[2] - p0[2];
                           const double ux = p2[0] - p1[0];
                           const double uy = p2[1] - p1[1];
                           const double uz = p2[2] - p1[2];
                           const double nx = ay * bz - az * by;
                           const double ny = az * bx - ax * bz;
                           const double nz = ax * by - ay * bx;
                           const double length = std::sqrt(nx * nx + ny * ny + nz * nz);
                           const double a2 = ax * ax + ay * ay + az * az;
                           const double b2 = bx * bx + by * by + bz * bz;
                           const std::uint8_t border = topology.border_edges[f];
                           FaceGeometry& g = faces[f];
                           g.perimeter = std::sqrt(a2) * ((border & 1U) != 0 ? 2.0 : 1.0) +
                                         std::sqrt(ux * ux + uy * uy + uz * uz) *
                                             ((border & 2U) != 0 ? 2.0 : 1.0) +
                                         std::sqrt(b2) * ((border & 4U) != 0 ? 2.0 : 1.0);
                           g.area = 0.5 * length;
                           g.centroid =
                               Vec3d((p0[0] + p1[0] + p2[0]) / 3.0, (p0[1] + p1[1] + p2[1]) / 3.0,
                                     (p0[2] + p1[2] + p2[2]) / 3.0);
                           if (length > kDegenerateRatio * (a2 + b2))
                           {
                               const double inverse = 1.0 / length;
                               g.normal = Vec3d(nx * inverse, ny * inverse, nz * inverse);
                           }
                           else
                           {
                               ++degenerate;  // keeps g.normal of the previous iteration
                           }
                           perimeter_sum += g.perimeter;
                       }
                       partials.sum[block] = perimeter_sum;
                       partials.count[block] = degenerate;
                   });
}

void update_centroids(const FilterTopology& topology, std::span<const Vec3d> points,
                      std::span<FaceGeometry> faces)
{
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           if (topology.face_alive[f] == 0)
                           {
                               continue;
                           }
                           const auto& c = topology.corners[f];
                           faces[f].centroid = (points[c[0]] + points[c[1]] + points[c[2]]) / 3.0;
                       }
                   });
}

void adopt_filtered_normals(const FilterTopology& topology, std::span<const Vec3d> filtered,
                            std::span<FaceGeometry> faces)
{
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           if (topology.face_alive[f] != 0 && has_normal(filtered[f]))
                           {
                               faces[f].normal = filtered[f];
                           }
                       }
                   });
}

double normal_dispersion_deg(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                             std::vector<double>& scratch)
{
    scratch.resize(topology.n_faces);
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           scratch[f] = -1.0;
                           if (topology.face_alive[f] == 0 || !has_normal(faces[f].normal))
                           {
                               continue;
                           }
                           double sum = 0.0;
                           std::size_t count = 0;
                           for (const std::uint32_t g : topology.neighbours_of_face(f))
                           {
                               if (has_normal(faces[g].normal))
                               {
                                   sum += 1.0 - OpenMesh::dot(faces[f].normal, faces[g].normal);
                                   ++count;
                               }
                           }
                           if (count > 0)
                           {
                               scratch[f] = sum / static_cast<double>(count);
                           }
                       }
                   });
    // The median, not the mean: the faces along creases of a clean building have a large spread and
    // must not make the whole mesh look crumpled.
    const auto valid_end =
        std::remove_if(scratch.begin(), scratch.end(), [](double v) { return v < 0.0; });
    if (valid_end == scratch.begin())
    {
        return 0.0;
    }
    const auto middle = scratch.begin() + (valid_end - scratch.begin()) / 2;
    std::nth_element(scratch.begin(), middle, valid_end);
    const double one_minus_cos = std::clamp(*middle, 0.0, 2.0);
    return std::acos(1.0 - one_minus_cos) * 180.0 / M_PI;
}

void filter_normals_topological(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                                const NormalKernel& kernel, std::span<Vec3d> filtered)
{
    if (kernel.use_alpha && kernel.use_beta)
    {
        filter_topological_impl<true, true>(topology, faces, kernel, filtered);
    }
    else if (kernel.use_alpha)
    {
        filter_topological_impl<true, false>(topology, faces, kernel, filtered);
    }
    else if (kernel.use_beta)
    {
        filter_topological_impl<false, true>(topology, faces, kernel, filtered);
    }
    else
    {
        filter_topological_impl<false, false>(topology, faces, kernel, filtered);
    }
}

void filter_normals_geometric(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                              const FaceGrid& grid, double radius, const NormalKernel& kernel,
                              std::span<Vec3d> filtered)
{
    if (kernel.use_alpha && kernel.use_beta)
    {
        filter_geometric_impl<true, true>(topology, faces, grid, radius, kernel, filtered);
    }
    else if (kernel.use_alpha)
    {
        filter_geometric_impl<true, false>(topology, faces, grid, radius, kernel, filtered);
    }
    else if (kernel.use_beta)
    {
        filter_geometric_impl<false, true>(topology, faces, grid, radius, kernel, filtered);
    }
    else
    {
        filter_geometric_impl<false, false>(topology, faces, grid, radius, kernel, filtered);
    }
}

void update_vertices(const FilterTopology& topology, std::span<const FaceGeometry> faces,
                     std::span<const Vec3d> filtered, std::span<const Vec3d> in,
                     std::span<const Vec3d> reference, std::span<Vec3d> out,
                     BlockPartials& partials)
{
    const std::uint32_t* ring_faces = topology.vertex_faces.data();
    for_each_block(
        topology.n_vertices,
        [&](std::size_t begin, std::size_t end, std::size_t block)
        {
            double sum = 0.0;
            double max = 0.0;
            std::size_t free_vertices = 0;
            for (std::size_t v = begin; v != end; ++v)
            {
                const Vec3d p = in[v];
                const std::size_t first = topology.vertex_face_begin[v];
                const std::size_t last = topology.vertex_face_begin[v + 1];
                if (topology.vertex_fixed[v] != 0 || first == last)
                {
                    out[v] = p;
                    continue;
                }
                ++free_vertices;
                // Eq. (5): the mean over the one-ring of the offset to each face's filtered plane.
                double dx = 0.0;
                double dy = 0.0;
                double dz = 0.0;
                std::size_t count = 0;
                for (std::size_t k = first; k != last; ++k)
                {
                    const std::uint32_t f = ring_faces[k];
                    const Vec3d& n = filtered[f];
                    const Vec3d& c = faces[f].centroid;
                    const double offset =
                        (c[0] - p[0]) * n[0] + (c[1] - p[1]) * n[1] + (c[2] - p[2]) * n[2];
                    dx += offset * n[0];
                    dy += offset * n[1];
                    dz += offset * n[2];
                    // A face without a normal (zero vector) adds nothing and is not counted.
                    count += n[0] != 0.0 || n[1] != 0.0 || n[2] != 0.0 ? 1U : 0U;
                }
                const double inverse = count > 0 ? 1.0 / static_cast<double>(count) : 0.0;
                const Vec3d moved(p[0] + dx * inverse, p[1] + dy * inverse, p[2] + dz * inverse);
                out[v] = moved;
                const Vec3d& r = reference[v];
                const double ex = moved[0] - r[0];
                const double ey = moved[1] - r[1];
                const double ez = moved[2] - r[2];
                const double distance = std::sqrt(ex * ex + ey * ey + ez * ez);
                sum += distance;
                max = std::max(max, distance);
            }
            partials.sum[block] = sum;
            partials.max[block] = max;
            partials.count[block] = free_vertices;
        });
}

namespace
{

// Halvings of a folding move before it is undone: where half the step no longer folds, part of the
// smoothing is kept.
constexpr int kFoldHalvings = 3;

// A face's cross product (p1 - p0) x (p2 - p0), written out: OpenMesh's vector operators are not
// inlined at -O2, and these loops run over every face several times per iteration. Same operations
// in the same order as OpenMesh's, so the bits are the same.
struct CornerCross
{
    double x;
    double y;
    double z;
};

[[nodiscard]] inline CornerCross corner_cross(std::span<const Vec3d> points,
                                              const std::array<std::uint32_t, 3>& c)
{
    const Vec3d& p0 = points[c[0]];
    const Vec3d& p1 = points[c[1]];
    const Vec3d& p2 = points[c[2]];
    const double ax = p1[0] - p0[0];
    const double ay = p1[1] - p0[1];
    const double az = p1[2] - p0[2];
    const double bx = p2[0] - p0[0];
    const double by = p2[1] - p0[1];
    const double bz = p2[2] - p0[2];
    return {ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx};
}

[[nodiscard]] inline double dot_with(const CornerCross& a, const Vec3d& n)
{
    return a.x * n[0] + a.y * n[1] + a.z * n[2];
}

// Bits of the fold flags: folded by the current move, and agreed with the reference in the state
// before the move (which does not change while the move is undone, so it is computed once).
constexpr std::uint8_t kFoldedBit = 1U;
constexpr std::uint8_t kAgreedBeforeBit = 2U;

}  // namespace

void neighbourhood_normals(const FilterTopology& topology, std::span<const Vec3d> points,
                           std::span<Vec3d> out)
{
    // Each face's cross product once, then the sums over the faces around each corner: the same
    // values added in the same order as computing them per visit.
    std::vector<CornerCross> crosses(topology.n_faces);
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           crosses[f] = topology.face_alive[f] != 0
                                            ? corner_cross(points, topology.corners[f])
                                            : CornerCross{0.0, 0.0, 0.0};
                       }
                   });
    for_each_block(topology.n_faces,
                   [&](std::size_t begin, std::size_t end, std::size_t)
                   {
                       for (std::size_t f = begin; f != end; ++f)
                       {
                           double sx = 0.0;
                           double sy = 0.0;
                           double sz = 0.0;
                           if (topology.face_alive[f] != 0)
                           {
                               for (const std::uint32_t v : topology.corners[f])
                               {
                                   for (const std::uint32_t g : topology.faces_of_vertex(v))
                                   {
                                       const CornerCross& c = crosses[g];
                                       sx += c.x;
                                       sy += c.y;
                                       sz += c.z;
                                   }
                               }
                           }
                           out[f] = Vec3d(sx, sy, sz);
                       }
                   });
}

bool unfold_vertex_moves(const FilterTopology& topology, std::span<const Vec3d> reference,
                         std::span<const Vec3d> in, std::span<Vec3d> out,
                         std::span<std::uint8_t> folded)
{
    bool changed = false;
    for (int pass = 0;; ++pass)
    {
        // A boolean OR: the same whatever the order the blocks set it in.
        std::atomic<bool> any_folded{false};
        for_each_block(topology.n_faces,
                       [&](std::size_t begin, std::size_t end, std::size_t)
                       {
                           bool block_folded = false;
                           for (std::size_t f = begin; f != end; ++f)
                           {
                               const Vec3d& n = reference[f];
                               if (topology.face_alive[f] == 0 || !has_normal(n))
                               {
                                   folded[f] = 0;
                                   continue;
                               }
                               const auto& c = topology.corners[f];
                               // A face that already disagreed with its neighbourhood (a noise
                               // spike) is not folded by this move; the filter may yet turn it
                               // back.
                               const bool agreed_before =
                                   pass == 0 ? dot_with(corner_cross(in, c), n) > 0.0
                                             : (folded[f] & kAgreedBeforeBit) != 0;
                               std::uint8_t flags = agreed_before ? kAgreedBeforeBit : 0U;
                               if (agreed_before && dot_with(corner_cross(out, c), n) <= 0.0)
                               {
                                   flags |= kFoldedBit;
                                   block_folded = true;
                               }
                               folded[f] = flags;
                           }
                           if (block_folded)
                           {
                               any_folded.store(true, std::memory_order_relaxed);
                           }
                       });
        if (!any_folded.load(std::memory_order_relaxed))
        {
            return changed;
        }
        changed = true;
        // Undoing every move restores every face, so the undo rounds end: each one undoes at least
        // one move (a folded face has a corner that still moves).
        const double keep = pass < kFoldHalvings ? 0.5 : 0.0;
        for_each_block(topology.n_vertices,
                       [&](std::size_t begin, std::size_t end, std::size_t)
                       {
                           for (std::size_t v = begin; v != end; ++v)
                           {
                               bool touches_fold = false;
                               for (const std::uint32_t f : topology.faces_of_vertex(v))
                               {
                                   touches_fold = touches_fold || (folded[f] & kFoldedBit) != 0;
                               }
                               if (touches_fold)
                               {
                                   const Vec3d& p = in[v];
                                   Vec3d& q = out[v];
                                   q = Vec3d(p[0] + (q[0] - p[0]) * keep,
                                             p[1] + (q[1] - p[1]) * keep,
                                             p[2] + (q[2] - p[2]) * keep);
                               }
                           }
                       });
    }
}

void displacement_partials(const FilterTopology& topology, std::span<const Vec3d> out,
                           std::span<const Vec3d> reference, BlockPartials& partials)
{
    for_each_block(topology.n_vertices,
                   [&](std::size_t begin, std::size_t end, std::size_t block)
                   {
                       double sum = 0.0;
                       double max = 0.0;
                       std::size_t free_vertices = 0;
                       for (std::size_t v = begin; v != end; ++v)
                       {
                           if (topology.vertex_fixed[v] != 0 ||
                               topology.vertex_face_begin[v] == topology.vertex_face_begin[v + 1])
                           {
                               continue;
                           }
                           ++free_vertices;
                           const double distance = (out[v] - reference[v]).norm();
                           sum += distance;
                           max = std::max(max, distance);
                       }
                       partials.sum[block] = sum;
                       partials.max[block] = max;
                       partials.count[block] = free_vertices;
                   });
}

}  // namespace citylod::detail
