// Flat connectivity for the filter (see detail/filter_topology.h). Built in parallel where each
// face writes its own slots; the passes that need a prefix sum or a sort are serial and at most O(n
// log n), once per call.

#include "detail/filter_topology.h"

#include <algorithm>
#include <bit>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/morton_order.h"

namespace citylod::detail
{
namespace
{

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

template <class Body>
void parallel_over(std::size_t n, const Body& body)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                          {
                              body(i);
                          }
                      });
}

// Visits every face that shares at least one vertex with face f, except f, exactly once: a face is
// visited from the first corner of f (in corner order) it contains, so faces across an edge, which
// appear in two corners' lists, are not repeated. Order: by corner, ascending inside a corner.
template <class Visit>
void visit_vertex_sharing_faces(const FilterTopology& t, std::size_t f, const Visit& visit)
{
    const auto& c = t.corners[f];
    const auto self = static_cast<std::uint32_t>(f);
    for (std::size_t k = 0; k < 3; ++k)
    {
        for (const std::uint32_t g : t.faces_of_vertex(c[k]))
        {
            if (g == self)
            {
                continue;
            }
            const auto& d = t.corners[g];
            bool seen = false;
            for (std::size_t earlier = 0; earlier < k; ++earlier)
            {
                seen = seen || d[0] == c[earlier] || d[1] == c[earlier] || d[2] == c[earlier];
            }
            if (!seen)
            {
                visit(g);
            }
        }
    }
}

struct MeshFaces
{
    std::vector<std::array<std::uint32_t, 3>> corners;  // mesh vertex indices
    std::vector<std::uint8_t> border;
    std::vector<std::uint8_t> alive;
};

MeshFaces read_faces(const Mesh& mesh)
{
    const std::size_t nf = mesh.n_faces();
    MeshFaces m;
    m.corners.assign(nf, {0U, 0U, 0U});
    m.border.assign(nf, 0);
    m.alive.assign(nf, 0);
    parallel_over(nf,
                  [&](std::size_t i)
                  {
                      const FaceHandle f(static_cast<int>(i));
                      if (mesh.status(f).deleted())
                      {
                          return;
                      }
                      m.alive[i] = 1;
                      HalfedgeHandle h = mesh.halfedge_handle(f);
                      std::uint8_t border = 0;
                      for (unsigned k = 0; k < 3; ++k)
                      {
                          m.corners[i][k] =
                              static_cast<std::uint32_t>(mesh.from_vertex_handle(h).idx());
                          if (mesh.is_boundary(mesh.opposite_halfedge_handle(h)))
                          {
                              border = static_cast<std::uint8_t>(border | (1U << k));
                          }
                          h = mesh.next_halfedge_handle(h);
                      }
                      m.border[i] = border;
                  });
    return m;
}

}  // namespace

FilterTopology build_filter_topology(const Mesh& mesh, bool fix_boundary)
{
    FilterTopology t;
    t.n_faces = mesh.n_faces();
    t.n_vertices = mesh.n_vertices();
    const std::size_t nf = t.n_faces;
    const std::size_t nv = t.n_vertices;
    const MeshFaces m = read_faces(mesh);
    t.face_order = morton_face_order(mesh);

    // Vertices in order of first use by the (sorted) faces, then the unused ones.
    std::vector<std::uint32_t> vertex_rank(nv, kNone);
    t.vertex_order.clear();
    t.vertex_order.reserve(nv);
    for (const std::uint32_t f : t.face_order)
    {
        if (m.alive[f] == 0)
        {
            continue;
        }
        for (const std::uint32_t v : m.corners[f])
        {
            if (vertex_rank[v] == kNone)
            {
                vertex_rank[v] = static_cast<std::uint32_t>(t.vertex_order.size());
                t.vertex_order.push_back(v);
            }
        }
    }
    for (std::size_t v = 0; v < nv; ++v)
    {
        if (vertex_rank[v] == kNone)
        {
            vertex_rank[v] = static_cast<std::uint32_t>(t.vertex_order.size());
            t.vertex_order.push_back(static_cast<std::uint32_t>(v));
        }
    }

    t.corners.assign(nf, {0U, 0U, 0U});
    t.border_edges.assign(nf, 0);
    t.face_alive.assign(nf, 0);
    parallel_over(nf,
                  [&](std::size_t f)
                  {
                      const std::uint32_t source = t.face_order[f];
                      t.face_alive[f] = m.alive[source];
                      t.border_edges[f] = m.border[source];
                      for (int k = 0; k < 3; ++k)
                      {
                          t.corners[f][static_cast<std::size_t>(k)] =
                              vertex_rank[m.corners[source][static_cast<std::size_t>(k)]];
                      }
                  });

    // Vertex -> faces, ascending face index (serial counting sort).
    t.vertex_face_begin.assign(nv + 1, 0);
    for (std::size_t f = 0; f < nf; ++f)
    {
        if (t.face_alive[f] == 0)
        {
            continue;
        }
        t.edge_weight_sum += 3U + static_cast<std::size_t>(std::popcount(t.border_edges[f]));
        for (const std::uint32_t v : t.corners[f])
        {
            ++t.vertex_face_begin[v + 1];
        }
    }
    for (std::size_t v = 0; v < nv; ++v)
    {
        t.vertex_face_begin[v + 1] += t.vertex_face_begin[v];
    }
    t.vertex_faces.assign(t.vertex_face_begin[nv], 0);
    {
        std::vector<std::size_t> cursor(t.vertex_face_begin.begin(), t.vertex_face_begin.end() - 1);
        for (std::size_t f = 0; f < nf; ++f)
        {
            if (t.face_alive[f] == 0)
            {
                continue;
            }
            for (const std::uint32_t v : t.corners[f])
            {
                t.vertex_faces[cursor[v]++] = static_cast<std::uint32_t>(f);
            }
        }
    }

    // Face -> vertex-sharing faces: count, prefix sum, fill.
    t.face_face_begin.assign(nf + 1, 0);
    parallel_over(nf,
                  [&](std::size_t f)
                  {
                      if (t.face_alive[f] == 0)
                      {
                          return;
                      }
                      std::size_t count = 0;
                      visit_vertex_sharing_faces(t, f, [&](std::uint32_t) { ++count; });
                      t.face_face_begin[f + 1] = count;
                  });
    for (std::size_t f = 0; f < nf; ++f)
    {
        t.face_face_begin[f + 1] += t.face_face_begin[f];
    }
    t.face_faces.assign(t.face_face_begin[nf], 0);
    parallel_over(nf,
                  [&](std::size_t f)
                  {
                      if (t.face_alive[f] == 0)
                      {
                          return;
                      }
                      std::size_t out = t.face_face_begin[f];
                      visit_vertex_sharing_faces(t, f,
                                                 [&](std::uint32_t g) { t.face_faces[out++] = g; });
                  });

    t.vertex_fixed.assign(nv, 0);
    if (fix_boundary)
    {
        parallel_over(nv,
                      [&](std::size_t i)
                      {
                          const VertexHandle v(static_cast<int>(t.vertex_order[i]));
                          const bool has_faces =
                              t.vertex_face_begin[i + 1] > t.vertex_face_begin[i];
                          if (has_faces && !mesh.status(v).deleted() && mesh.is_boundary(v))
                          {
                              t.vertex_fixed[i] = 1;
                          }
                      });
    }
    return t;
}

}  // namespace citylod::detail
