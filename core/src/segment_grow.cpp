// Region growing over edge-adjacent faces: Li & Nan 2021, section 3.2, Algorithm 1, steps 1-10.
//
// References:
//   M. Li, L. Nan. Feature-preserving 3D mesh simplification for urban buildings. ISPRS Journal of
//   Photogrammetry and Remote Sensing 173 (2021), section 3.2, Algorithm 1.

#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/segment_internal.h"

namespace citylod::detail
{
namespace
{

bool is_finite(const Vec3d& v)
{
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

Vec3d unit_or_zero(const Vec3d& v)
{
    if (!is_finite(v))
    {
        return Vec3d(0.0, 0.0, 0.0);
    }
    const double length = v.norm();
    return length > 0.0 ? v / length : Vec3d(0.0, 0.0, 0.0);
}

// Seeds sorted by flatness: the largest normal deviation of a face from its edge neighbours,
// bucketed (a counting sort keeps this O(F) and makes "ties by index" exact: within a bucket, faces
// stay in index order). Seeding in the middle of flat areas first means a region starts on its
// plane rather than on a crease face whose filtered normal may still lean towards the neighbour.
std::vector<std::uint32_t> flatness_order(const FaceTopology& faces, double cos_tolerance)
{
    constexpr std::size_t kBuckets = 64;  // resolution within the growing tolerance
    const std::size_t n = faces.corners.size();
    std::vector<std::uint16_t> bucket(n, 0);
    const double scale = static_cast<double>(kBuckets) / std::max(1.0 - cos_tolerance, 1e-12);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t f = range.begin(); f != range.end(); ++f)
                          {
                              double deviation = 0.0;
                              bool has_neighbour = false;
                              for (const std::int32_t g : faces.neighbours[f])
                              {
                                  if (g < 0)
                                  {
                                      continue;
                                  }
                                  has_neighbour = true;
                                  const double dot = OpenMesh::dot(
                                      faces.normals[f], faces.normals[static_cast<std::size_t>(g)]);
                                  deviation = std::max(deviation, 1.0 - dot);
                              }
                              if (!has_neighbour)
                              {
                                  deviation = 2.0;
                              }
                              const double key =
                                  std::min(deviation * scale, static_cast<double>(kBuckets));
                              bucket[f] = static_cast<std::uint16_t>(key);
                          }
                      });
    std::vector<std::size_t> start(kBuckets + 2, 0);
    for (std::size_t f = 0; f < n; ++f)
    {
        ++start[bucket[f] + 1U];
    }
    for (std::size_t b = 1; b < start.size(); ++b)
    {
        start[b] += start[b - 1];
    }
    std::vector<std::uint32_t> order(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        order[start[bucket[f]]++] = static_cast<std::uint32_t>(f);
    }
    return order;
}

}  // namespace

FaceTopology build_face_topology(const Mesh& mesh, std::span<const Vec3d> face_normals)
{
    const std::size_t n = mesh.n_faces();
    FaceTopology faces;
    faces.corners.assign(n, {0U, 0U, 0U});
    faces.neighbours.assign(n, {-1, -1, -1});
    faces.normals.assign(n, Vec3d(0.0, 0.0, 0.0));
    faces.areas.assign(n, 0.0);
    faces.active.assign(n, 0);
    const bool use_input = !face_normals.empty();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t f = range.begin(); f != range.end(); ++f)
                          {
                              const FaceHandle fh(static_cast<int>(f));
                              if (mesh.status(fh).deleted())
                              {
                                  continue;
                              }
                              faces.active[f] = 1;
                              std::size_t k = 0;
                              std::array<Vec3d, 3> p;
                              for (const HalfedgeHandle h : mesh.fh_range(fh))
                              {
                                  if (k == 3)
                                  {
                                      break;  // a TriMesh has triangles only
                                  }
                                  const VertexHandle v = mesh.from_vertex_handle(h);
                                  faces.corners[f][k] = static_cast<std::uint32_t>(v.idx());
                                  p[k] = mesh.point(v);
                                  const FaceHandle g = mesh.opposite_face_handle(h);
                                  if (g.is_valid() && !mesh.status(g).deleted())
                                  {
                                      faces.neighbours[f][k] = g.idx();
                                  }
                                  ++k;
                              }
                              const Vec3d cross = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
                              faces.areas[f] = 0.5 * cross.norm();
                              faces.normals[f] = unit_or_zero(use_input ? face_normals[f] : cross);
                          }
                      });
    return faces;
}

std::int32_t grow_regions(const FaceTopology& faces, double angle_tolerance_deg,
                          SeedOrder seed_order, std::vector<std::int32_t>& region)
{
    const std::size_t n = faces.corners.size();
    const double cos_tolerance = std::cos(angle_tolerance_deg * std::numbers::pi / 180.0);
    region.assign(n, -1);
    std::vector<std::uint32_t> order;
    if (seed_order == SeedOrder::flatness)
    {
        order = flatness_order(faces, cos_tolerance);
    }
    else
    {
        order.resize(n);
        for (std::size_t f = 0; f < n; ++f)
        {
            order[f] = static_cast<std::uint32_t>(f);
        }
    }

    std::vector<std::uint32_t> queue;
    std::int32_t count = 0;
    for (const std::uint32_t seed : order)
    {
        if (faces.active[seed] == 0 || region[seed] != -1)
        {
            continue;
        }
        const std::int32_t id = count++;
        region[seed] = id;
        // The candidate is compared with the region's running area-weighted mean normal, not with
        // the seed's normal as Algorithm 1 writes it. The mean converges to the plane's normal as
        // the region grows, so the tolerance is centred on the plane instead of on one noisy face
        // (a seed tilted by 5 deg would otherwise accept 20 deg on one side and 10 on the other).
        // Drift along curved surfaces stays bounded: every member was within the tolerance of the
        // mean when it joined, and the mean moves slowly once the region has some area.
        Vec3d sum = faces.normals[seed] * faces.areas[seed];
        Vec3d mean = faces.normals[seed];
        queue.clear();
        queue.push_back(seed);
        for (std::size_t head = 0; head < queue.size(); ++head)
        {
            const std::uint32_t f = queue[head];
            for (const std::int32_t g : faces.neighbours[f])
            {
                if (g < 0 || region[static_cast<std::size_t>(g)] != -1)
                {
                    continue;
                }
                const auto gi = static_cast<std::size_t>(g);
                if (OpenMesh::dot(faces.normals[gi], mean) > cos_tolerance)
                {
                    region[gi] = id;
                    sum += faces.normals[gi] * faces.areas[gi];
                    const double length = sum.norm();
                    if (length > 0.0)
                    {
                        mean = sum / length;
                    }
                    queue.push_back(static_cast<std::uint32_t>(g));
                }
            }
        }
    }
    return count;
}

RegionFaces group_faces(std::span<const std::int32_t> region, std::int32_t region_count)
{
    RegionFaces grouped;
    grouped.offsets.assign(static_cast<std::size_t>(region_count) + 1, 0);
    for (const std::int32_t r : region)
    {
        if (r >= 0)
        {
            ++grouped.offsets[static_cast<std::size_t>(r) + 1];
        }
    }
    for (std::size_t r = 1; r < grouped.offsets.size(); ++r)
    {
        grouped.offsets[r] += grouped.offsets[r - 1];
    }
    grouped.faces.resize(grouped.offsets.back());
    std::vector<std::uint32_t> cursor(grouped.offsets.begin(), grouped.offsets.end() - 1);
    for (std::size_t f = 0; f < region.size(); ++f)
    {
        if (region[f] >= 0)
        {
            grouped.faces[cursor[static_cast<std::size_t>(region[f])]++] =
                static_cast<std::uint32_t>(f);
        }
    }
    return grouped;
}

std::vector<AreaMoments> region_moments(const Mesh& mesh, const FaceTopology& faces,
                                        const RegionFaces& grouped, std::span<const Vec3d> centres)
{
    std::vector<AreaMoments> moments(grouped.regions());
    const Vec3d* points = mesh.points();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, moments.size()),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t r = range.begin(); r != range.end(); ++r)
                          {
                              const Vec3d& centre = centres[r];
                              AreaMoments& sum = moments[r];
                              for (const std::uint32_t f : grouped.of(static_cast<std::int32_t>(r)))
                              {
                                  const auto& c = faces.corners[f];
                                  sum.add_triangle(points[c[0]] - centre, points[c[1]] - centre,
                                                   points[c[2]] - centre);
                              }
                          }
                      });
    return moments;
}

}  // namespace citylod::detail
