#pragma once
// Flat connectivity of a triangle mesh for the filter, built once per call and read by every sweep:
// face corners, vertex-to-face and face-to-face (vertex-sharing) adjacency in CSR form.
//
// Faces and vertices are renumbered internally into a spatial (Morton) order of the face centroids:
// meshes often list faces in an order unrelated to their position, and the sweeps read every
// neighbour's record, so without the renumbering nearly every neighbour read is a cache miss. All
// arrays below use the internal numbering; face_order / vertex_order map back to the mesh.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "citylod/core/mesh.h"

namespace citylod::detail
{

struct FilterTopology
{
    std::size_t n_faces = 0;
    std::size_t n_vertices = 0;
    std::vector<std::uint32_t> face_order;    // internal face -> mesh face index
    std::vector<std::uint32_t> vertex_order;  // internal vertex -> mesh vertex index
    std::vector<std::array<std::uint32_t, 3>>
        corners;  // per face, OpenMesh order (counter-clockwise)
    // Per face, bit k: edge corners[k] -> corners[(k+1)%3] is a border edge (counted twice in the
    // perimeter sum so that sum / weight is the mean edge length).
    std::vector<std::uint8_t> border_edges;
    std::vector<std::uint8_t> face_alive;  // 0 for deleted faces
    std::size_t edge_weight_sum = 0;       // 2 x the number of edges with a face

    // Faces of vertex v: vertex_faces[vertex_face_begin[v] .. vertex_face_begin[v+1]), ascending.
    std::vector<std::size_t> vertex_face_begin;
    std::vector<std::uint32_t> vertex_faces;

    // Faces sharing at least one vertex with face f, without f itself, each once (in the order of
    // f's corners, ascending inside a corner).
    std::vector<std::size_t> face_face_begin;
    std::vector<std::uint32_t> face_faces;

    std::vector<std::uint8_t> vertex_fixed;  // 1: the vertex does not move

    [[nodiscard]] std::span<const std::uint32_t> faces_of_vertex(std::size_t v) const
    {
        return {vertex_faces.data() + vertex_face_begin[v],
                vertex_faces.data() + vertex_face_begin[v + 1]};
    }
    [[nodiscard]] std::span<const std::uint32_t> neighbours_of_face(std::size_t f) const
    {
        return {face_faces.data() + face_face_begin[f], face_faces.data() + face_face_begin[f + 1]};
    }
};

// \pre mesh.n_faces() and mesh.n_vertices() fit in 32 bits (checked by the caller).
[[nodiscard]] FilterTopology build_filter_topology(const Mesh& mesh, bool fix_boundary);

}  // namespace citylod::detail
