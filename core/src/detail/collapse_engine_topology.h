#pragma once
// Topology helpers for the collapse engine: one-ring walks on OpenMesh's halfedge arrays and the
// link condition of an edge collapse.
//
// Why not OpenMesh's own: its compiled is_collapse_ok and collapse reach the status properties
// through checked out-of-line look-ups (Debian builds OpenMesh with assertions) that build a
// std::string per access; with circulators around that, they took a quarter of the collapse time.
// LinkCondition tests the conditions of is_collapse_ok with a flat stamp array, and
// TopologicalCollapse performs the collapse of TriConnectivity::collapse on the same kernel
// accessors (ArrayKernel's inline setters), leaving exactly the connectivity OpenMesh would, so
// every later walk visits the same halfedges in the same order.

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

//! Calls f(h) for every outgoing halfedge h of v, clockwise from mesh.halfedge_handle(v): the order
//! of OpenMesh's voh_range, so results do not depend on which walk is used.
template <typename F>
inline void for_each_outgoing(const Mesh& mesh, VertexHandle v, F&& f)
{
    const HalfedgeHandle start = mesh.halfedge_handle(v);
    if (!start.is_valid())
    {
        return;
    }
    HalfedgeHandle h = start;
    do
    {
        f(h);
        h = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(h));
    } while (h != start);
}

//! The two faces of an inner edge as seen from h = (a -> b): h lies in (a, b, c), its opposite in
//! (b, a, d). Flipping the edge makes (a, d, c) and (b, c, d).
struct EdgeQuad
{
    VertexHandle a;
    VertexHandle b;
    VertexHandle c;
    VertexHandle d;

    [[nodiscard]] std::array<VertexHandle, 4> corners() const { return {a, b, c, d}; }
};

inline EdgeQuad edge_quad(const Mesh& mesh, HalfedgeHandle h)
{
    const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
    return {mesh.from_vertex_handle(h), mesh.to_vertex_handle(h),
            mesh.to_vertex_handle(mesh.next_halfedge_handle(h)),
            mesh.to_vertex_handle(mesh.next_halfedge_handle(o))};
}

//! True when the outgoing halfedge OpenMesh keeps for v is a border halfedge (OpenMesh keeps a
//! border halfedge there whenever the vertex has one).
inline bool is_border_vertex(const Mesh& mesh, VertexHandle v)
{
    const HalfedgeHandle h = mesh.halfedge_handle(v);
    return !(h.is_valid() && mesh.face_handle(h).is_valid());
}

class LinkCondition
{
public:
    void reset(std::size_t vertices)
    {
        mark_.assign(vertices, 0);
        stamp_ = 0;
    }

    //! Whether collapsing halfedge h keeps the mesh a manifold: the two faces of the edge must not
    //! both have their other edges on the border, the edge must have a vertex on at least one side
    //! and not the same one on both, the one-rings of its ends may share only those vertices, and
    //! an edge joining two border vertices must itself be a border edge (Dey et al. 1999; the
    //! conditions of OpenMesh's is_collapse_ok, which is symmetric in the two directions).
    [[nodiscard]] bool ok(const Mesh& mesh, HalfedgeHandle h)
    {
        const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
        const VertexHandle v0 = mesh.to_vertex_handle(o);
        const VertexHandle v1 = mesh.to_vertex_handle(h);
        VertexHandle vl;
        VertexHandle vr;
        const bool left_face = mesh.face_handle(h).is_valid();
        const bool right_face = mesh.face_handle(o).is_valid();
        if (left_face)
        {
            const HalfedgeHandle h1 = mesh.next_halfedge_handle(h);
            const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
            vl = mesh.to_vertex_handle(h1);
            if (mesh.is_boundary(mesh.opposite_halfedge_handle(h1)) &&
                mesh.is_boundary(mesh.opposite_halfedge_handle(h2)))
            {
                return false;
            }
        }
        if (right_face)
        {
            const HalfedgeHandle o1 = mesh.next_halfedge_handle(o);
            const HalfedgeHandle o2 = mesh.next_halfedge_handle(o1);
            vr = mesh.to_vertex_handle(o1);
            if (mesh.is_boundary(mesh.opposite_halfedge_handle(o1)) &&
                mesh.is_boundary(mesh.opposite_halfedge_handle(o2)))
            {
                return false;
            }
        }
        if (vl == vr)
        {
            return false;
        }
        if (rings_share_a_vertex(mesh, v0, v1, vl, vr))
        {
            return false;
        }
        if (left_face && right_face && may_close_a_tetrahedron(mesh, h, vr) &&
            closes_a_tetrahedron(mesh, v0, v1, vl, vr))
        {
            return false;
        }
        return !(left_face && right_face && is_border_vertex(mesh, v0) &&
                 is_border_vertex(mesh, v1));
    }

private:
    //! Whether the one-rings of v0 and v1 share a vertex other than vl and vr. The ring of v1 is
    //! held in a small local array when it fits (it nearly always does): marks in a per-vertex
    //! array are a cache miss per ring vertex on a large mesh.
    bool rings_share_a_vertex(const Mesh& mesh, VertexHandle v0, VertexHandle v1, VertexHandle vl,
                              VertexHandle vr)
    {
        constexpr int kLocalRing = 48;
        int ring[kLocalRing];
        int size = 0;
        bool fits = true;
        for_each_outgoing(mesh, v1,
                          [&](HalfedgeHandle g)
                          {
                              if (size < kLocalRing)
                              {
                                  ring[size++] = mesh.to_vertex_handle(g).idx();
                              }
                              else
                              {
                                  fits = false;
                              }
                          });
        bool shared = false;
        if (fits)
        {
            for_each_outgoing(mesh, v0,
                              [&](HalfedgeHandle g)
                              {
                                  const VertexHandle u = mesh.to_vertex_handle(g);
                                  if (shared || u == vl || u == vr)
                                  {
                                      return;
                                  }
                                  for (int k = 0; k < size; ++k)
                                  {
                                      shared = shared || ring[k] == u.idx();
                                  }
                              });
            return shared;
        }
        next_stamp();
        for_each_outgoing(
            mesh, v1,
            [&](HalfedgeHandle g)
            { mark_[static_cast<std::size_t>(mesh.to_vertex_handle(g).idx())] = stamp_; });
        for_each_outgoing(
            mesh, v0,
            [&](HalfedgeHandle g)
            {
                const VertexHandle u = mesh.to_vertex_handle(g);
                shared = shared ||
                         (mark_[static_cast<std::size_t>(u.idx())] == stamp_ && u != vl && u != vr);
            });
        return shared;
    }

    //! A necessary condition of closes_a_tetrahedron, in O(1): its face (vl, vr, v0) holds the
    //! halfedge v0 -> vl, which (edges being unique between two vertices) is the one opposite
    //! h's face's halfedge vl -> v0, so the face across that halfedge has vr as its third vertex.
    //! Spares the walk around vl for nearly every edge.
    static bool may_close_a_tetrahedron(const Mesh& mesh, HalfedgeHandle h, VertexHandle vr)
    {
        const HalfedgeHandle across = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(h));
        return mesh.face_handle(across).is_valid() &&
               mesh.to_vertex_handle(mesh.next_halfedge_handle(across)) == vr;
    }

    //! The edge vl-vr lies in the links of both ends when its two faces are (vl, vr, v0) and
    //! (vl, vr, v1): a tetrahedron, or a tetrahedral cap on a larger mesh. The shared-vertex test
    //! does not see this edge part of the link condition, and the collapse would leave two
    //! back-to-back faces (found by fuzzing).
    static bool closes_a_tetrahedron(const Mesh& mesh, VertexHandle v0, VertexHandle v1,
                                     VertexHandle vl, VertexHandle vr)
    {
        bool closes = false;
        for_each_outgoing(
            mesh, vl,
            [&](HalfedgeHandle g)
            {
                if (closes || mesh.to_vertex_handle(g) != vr)
                {
                    return;
                }
                const HalfedgeHandle back = mesh.opposite_halfedge_handle(g);
                if (!mesh.face_handle(g).is_valid() || !mesh.face_handle(back).is_valid())
                {
                    return;
                }
                const VertexHandle a = mesh.to_vertex_handle(mesh.next_halfedge_handle(g));
                const VertexHandle b = mesh.to_vertex_handle(mesh.next_halfedge_handle(back));
                closes = (a == v0 && b == v1) || (a == v1 && b == v0);
            });
        return closes;
    }

    void next_stamp()
    {
        if (++stamp_ == 0)
        {
            std::fill(mark_.begin(), mark_.end(), 0);
            stamp_ = 1;
        }
    }

    std::vector<std::uint32_t> mark_;
    std::uint32_t stamp_ = 0;
};

class TopologicalCollapse
{
public:
    //! Caches the status arrays: valid while no element is added or garbage collected.
    explicit TopologicalCollapse(Mesh& mesh)
        : mesh_(mesh),
          vertex_status_(mesh.property(mesh.vertex_status_pph()).data_vector().data()),
          edge_status_(mesh.property(mesh.edge_status_pph()).data_vector().data()),
          face_status_(mesh.property(mesh.face_status_pph()).data_vector().data()),
          halfedge_status_(mesh.has_halfedge_status()
                               ? mesh.property(mesh.halfedge_status_pph()).data_vector().data()
                               : nullptr)
    {
        border_.resize(mesh.n_vertices());
        for (std::size_t v = 0; v < border_.size(); ++v)
        {
            border_[v] = is_border_vertex(mesh, VertexHandle(static_cast<int>(v))) ? 1 : 0;
        }
    }

    [[nodiscard]] bool deleted(EdgeHandle e) const
    {
        return edge_status_[static_cast<std::size_t>(e.idx())].deleted();
    }

    //! Collapses h = (from -> to) into its to-vertex and removes the faces on both sides, with
    //! their edges from-vl and from-vr. \pre the link condition holds.
    void operator()(HalfedgeHandle h)
    {
        const HalfedgeHandle left = mesh_.next_halfedge_handle(h);
        const HalfedgeHandle right = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(h));
        collapse_edge(h);
        // Each side face is now a loop of two halfedges: remove it.
        if (mesh_.next_halfedge_handle(mesh_.next_halfedge_handle(left)) == left)
        {
            collapse_loop(mesh_.next_halfedge_handle(left));
        }
        if (mesh_.next_halfedge_handle(mesh_.next_halfedge_handle(right)) == right)
        {
            collapse_loop(right);
        }
    }

private:
    void set_deleted(EdgeHandle e, HalfedgeHandle h)
    {
        edge_status_[static_cast<std::size_t>(e.idx())].set_deleted(true);
        if (halfedge_status_ != nullptr)
        {
            halfedge_status_[static_cast<std::size_t>(h.idx())].set_deleted(true);
            halfedge_status_[static_cast<std::size_t>(mesh_.opposite_halfedge_handle(h).idx())]
                .set_deleted(true);
        }
    }

    // OpenMesh keeps a border halfedge as the outgoing halfedge of a border vertex. Only border
    // vertices can have one: a collapse keeps every vertex's border status, except that the kept
    // vertex takes over the removed one's, so a flag per vertex spares the walk around the others.
    void adjust_outgoing(VertexHandle v)
    {
        const HalfedgeHandle start = mesh_.halfedge_handle(v);
        if (border_[static_cast<std::size_t>(v.idx())] == 0 || !start.is_valid())
        {
            return;
        }
        HalfedgeHandle g = start;
        do
        {
            if (!mesh_.face_handle(g).is_valid())
            {
                mesh_.set_halfedge_handle(v, g);
                return;
            }
            g = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(g));
        } while (g != start);
    }

    // Removes the edge of h, merging its from-vertex into its to-vertex.
    void collapse_edge(HalfedgeHandle h)
    {
        const HalfedgeHandle hn = mesh_.next_halfedge_handle(h);
        const HalfedgeHandle hp = mesh_.prev_halfedge_handle(h);
        const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
        const HalfedgeHandle on = mesh_.next_halfedge_handle(o);
        const HalfedgeHandle op = mesh_.prev_halfedge_handle(o);
        const FaceHandle fh = mesh_.face_handle(h);
        const FaceHandle fo = mesh_.face_handle(o);
        const VertexHandle kept = mesh_.to_vertex_handle(h);
        const VertexHandle removed = mesh_.to_vertex_handle(o);

        // Every halfedge into the removed vertex now ends at the kept one.
        const HalfedgeHandle start = mesh_.halfedge_handle(removed);
        HalfedgeHandle g = start;
        do
        {
            mesh_.set_vertex_handle(mesh_.opposite_halfedge_handle(g), kept);
            g = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(g));
        } while (g != start);

        mesh_.set_next_halfedge_handle(hp, hn);
        mesh_.set_next_halfedge_handle(op, on);
        if (fh.is_valid())
        {
            mesh_.set_halfedge_handle(fh, hn);
        }
        if (fo.is_valid())
        {
            mesh_.set_halfedge_handle(fo, on);
        }
        if (mesh_.halfedge_handle(kept) == o)
        {
            mesh_.set_halfedge_handle(kept, hn);
        }
        border_[static_cast<std::size_t>(kept.idx())] |=
            border_[static_cast<std::size_t>(removed.idx())];
        adjust_outgoing(kept);
        mesh_.set_isolated(removed);
        vertex_status_[static_cast<std::size_t>(removed.idx())].set_deleted(true);
        set_deleted(mesh_.edge_handle(h), h);
    }

    // Removes a face that the edge collapse left with two halfedges, h and next(h): h's edge goes,
    // next(h) takes over the face on the other side of h.
    void collapse_loop(HalfedgeHandle h)
    {
        const HalfedgeHandle h1 = mesh_.next_halfedge_handle(h);
        const HalfedgeHandle o = mesh_.opposite_halfedge_handle(h);
        const HalfedgeHandle o1 = mesh_.opposite_halfedge_handle(h1);
        const VertexHandle v0 = mesh_.to_vertex_handle(h);
        const VertexHandle v1 = mesh_.to_vertex_handle(h1);
        const FaceHandle fh = mesh_.face_handle(h);
        const FaceHandle fo = mesh_.face_handle(o);

        mesh_.set_next_halfedge_handle(h1, mesh_.next_halfedge_handle(o));
        mesh_.set_next_halfedge_handle(mesh_.prev_halfedge_handle(o), h1);
        mesh_.set_face_handle(h1, fo);
        mesh_.set_halfedge_handle(v0, h1);
        adjust_outgoing(v0);
        mesh_.set_halfedge_handle(v1, o1);
        adjust_outgoing(v1);
        if (fo.is_valid() && mesh_.halfedge_handle(fo) == o)
        {
            mesh_.set_halfedge_handle(fo, h1);
        }
        if (fh.is_valid())
        {
            mesh_.set_halfedge_handle(fh, HalfedgeHandle());
            face_status_[static_cast<std::size_t>(fh.idx())].set_deleted(true);
        }
        set_deleted(mesh_.edge_handle(h), h);
    }

    Mesh& mesh_;
    OpenMesh::Attributes::StatusInfo* vertex_status_;
    OpenMesh::Attributes::StatusInfo* edge_status_;
    OpenMesh::Attributes::StatusInfo* face_status_;
    OpenMesh::Attributes::StatusInfo* halfedge_status_;
    std::vector<std::uint8_t> border_;
};

}  // namespace citylod::detail
