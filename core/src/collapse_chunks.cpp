// The collapse of a large mesh in chunks.
//
// A greedy collapse on a mesh of a million faces is sequential and visits its edges in cost order,
// i.e. all over hundreds of megabytes: one core works, mostly waiting for memory. Most of its
// collapses are nearly free (the filtered noise of planar regions) and far apart, so they need not
// wait for each other. The mesh is cut into chunks of consecutive faces along a Morton curve
// through their centroids (the cut depends on the mesh only, never on the thread count); each
// chunk is copied into a small mesh of its own and collapses, in parallel, its edges whose
// quadric error stays below a small bound. The chunk's seam (vertices with faces in another chunk)
// and every neighbour of the seam are locked, and no edge flip may touch the seam: the faces
// around the seam then never change, so the chunks join again into the mesh they were cut from,
// and no two chunks can make the same edge. The joined mesh, with the quadrics the chunks
// accumulated and the faces' first normals, goes through the ordinary collapse.

#include "detail/collapse_chunks.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <iterator>
#include <mutex>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/collapse_engine.h"
#include "detail/morton_order.h"

namespace citylod::detail
{
namespace
{

constexpr std::size_t kMinChunks = 4;
constexpr std::uint32_t kNoVertex = 0xFFFFFFFFU;

// Chunk index per face (-1: deleted), faces of a chunk consecutive along the Morton curve.
std::vector<std::int32_t> cut_into_chunks(const Mesh& mesh, std::size_t chunk_faces,
                                          std::vector<std::vector<FaceHandle>>& chunks)
{
    const std::vector<std::uint32_t> order = morton_face_order(mesh);
    const auto live = static_cast<std::size_t>(std::count_if(
        order.begin(), order.end(),
        [&](std::uint32_t f) { return !mesh.status(FaceHandle(static_cast<int>(f))).deleted(); }));
    const std::size_t count =
        std::max<std::size_t>(1, (live + chunk_faces / 2) / std::max<std::size_t>(1, chunk_faces));
    chunks.assign(count, {});
    std::vector<std::int32_t> chunk_of(mesh.n_faces(), -1);
    for (std::size_t k = 0; k < live; ++k)  // the deleted faces come last
    {
        const std::size_t c = k * count / live;
        chunks[c].emplace_back(static_cast<int>(order[k]));
        chunk_of[order[k]] = static_cast<std::int32_t>(c);
    }
    return chunk_of;
}

// The caller's progress seen from the chunks' threads: one report at a time, as the share of the
// \p expected collapses made so far; a cancellation stops every chunk at its next report.
class SharedProgress
{
public:
    SharedProgress(const Progress* caller, std::size_t expected)
        : caller_(caller), expected_(std::max<std::size_t>(1, expected))
    {
        if (caller_ == nullptr)
        {
            return;
        }
        forward_.every_n_collapses = caller_->every_n_collapses;
        forward_.report = [this](std::string_view stage, double)
        {
            if (stop_.load())
            {
                return false;
            }
            const std::lock_guard<std::mutex> lock(mutex_);
            made_ += forward_.every_n_collapses;
            const double fraction =
                std::min(1.0, static_cast<double>(made_) / static_cast<double>(expected_));
            if (!caller_->notify(stage, fraction))
            {
                stop_.store(true);
            }
            return !stop_.load();
        };
    }
    SharedProgress(const SharedProgress&) = delete;
    SharedProgress& operator=(const SharedProgress&) = delete;

    [[nodiscard]] const Progress* for_chunks() const
    {
        return caller_ != nullptr ? &forward_ : nullptr;
    }
    [[nodiscard]] bool cancelled() const { return stop_.load(); }

private:
    const Progress* caller_;
    std::size_t expected_;
    Progress forward_;
    std::mutex mutex_;
    std::size_t made_ = 0;
    std::atomic<bool> stop_{false};
};

// The counters of an earlier phase added to those of \p into.
void add_counts(const CollapseReport& phase, CollapseReport& into)
{
    into.collapses += phase.collapses;
    into.blocking_flips += phase.blocking_flips;
    into.evaluations += phase.evaluations;
    into.heap_pops += phase.heap_pops;
    into.max_error_m = std::max(into.max_error_m, phase.max_error_m);
    into.rejected.locked += phase.rejected.locked;
    into.rejected.topology += phase.rejected.topology;
    into.rejected.region += phase.rejected.region;
    into.rejected.error += phase.rejected.error;
    into.rejected.flip += phase.rejected.flip;
    into.rejected.quality += phase.rejected.quality;
}

// A chunk while it collapses, then only what the join needs.
struct Chunk
{
    Mesh mesh;
    Structure structure;                       // face regions of mesh; the planes of the whole mesh
    std::vector<std::uint32_t> global_vertex;  // per vertex of mesh
    std::vector<Vec3d> reference_normals;      // per face of mesh
    bool built = true;
    CollapseReport report;
    // After the collapse, compact and the mesh freed (its arrays keep their input size until
    // then: together a copy of the whole mesh). Faces in mesh order, each three indices into the
    // vertices, which come in the order the faces first use them.
    std::vector<std::array<std::uint32_t, 3>> faces;
    std::vector<std::int32_t> face_region;
    std::vector<Vec3d> face_reference_normal;
    std::vector<std::uint32_t> vertex_global;
    std::vector<Vec3d> vertex_point;
    std::vector<Quadric> vertex_quadric;
};

// What the cut leaves shared between chunks, per vertex of the whole mesh.
struct Seam
{
    std::vector<std::uint8_t> seam;    // faces in more than one chunk
    std::vector<std::uint8_t> locked;  // seam, the neighbours of the seam, and the caller's locks
    // Per outgoing halfedge of a seam vertex: which of the vertex's fans (runs of faces of one
    // chunk around it) its face belongs to. A chunk may hold two fans of one vertex; each becomes
    // a vertex of its own in the chunk's mesh, so that mesh stays a manifold.
    std::vector<std::int32_t> fan;
};

Seam find_seam(const Mesh& mesh, std::span<const std::int32_t> chunk_of,
               std::span<const std::uint8_t> locked_vertices)
{
    Seam seam;
    seam.seam.assign(mesh.n_vertices(), 0);
    std::vector<std::int32_t> owner(mesh.n_vertices(), -1);
    for (auto f : mesh.faces())
    {
        const std::int32_t c = chunk_of[static_cast<std::size_t>(f.idx())];
        for (auto v : mesh.fv_range(f))
        {
            std::int32_t& o = owner[static_cast<std::size_t>(v.idx())];
            if (o < 0)
            {
                o = c;
            }
            else if (o != c)
            {
                seam.seam[static_cast<std::size_t>(v.idx())] = 1;
            }
        }
    }
    seam.locked.assign(mesh.n_vertices(), 0);
    for (std::size_t v = 0; v < locked_vertices.size(); ++v)
    {
        seam.locked[v] = locked_vertices[v] != 0 ? 1 : 0;
    }
    seam.fan.assign(mesh.n_halfedges(), 0);
    std::vector<HalfedgeHandle> ring;
    for (auto v : mesh.vertices())
    {
        if (seam.seam[static_cast<std::size_t>(v.idx())] == 0)
        {
            continue;
        }
        seam.locked[static_cast<std::size_t>(v.idx())] = 1;
        ring.clear();
        for_each_outgoing(
            mesh, v,
            [&](HalfedgeHandle h)
            {
                ring.push_back(h);
                seam.locked[static_cast<std::size_t>(mesh.to_vertex_handle(h).idx())] = 1;
            });
        const auto chunk_at = [&](std::size_t k)
        {
            const FaceHandle f = mesh.face_handle(ring[k % ring.size()]);
            return f.is_valid() ? chunk_of[static_cast<std::size_t>(f.idx())] : -1;
        };
        // Start where the chunk changes (a seam vertex has faces of two chunks at least), so no
        // fan wraps around the start.
        std::size_t start = 0;
        while (start < ring.size() && chunk_at(start + ring.size() - 1) == chunk_at(start))
        {
            ++start;
        }
        std::int32_t fan = 0;
        for (std::size_t k = 0; k < ring.size(); ++k)
        {
            if (k > 0 && chunk_at(start + k) != chunk_at(start + k - 1))
            {
                ++fan;
            }
            seam.fan[static_cast<std::size_t>(ring[(start + k) % ring.size()].idx())] = fan;
        }
    }
    return seam;
}

// Copies the faces of one chunk into chunk.mesh, each seam fan a vertex of its own. \p local:
// per vertex of mesh, its vertex in the chunk that owns it (written for vertices off the seam
// only, which belong to one chunk: chunks built in parallel write different entries).
void build_chunk(const Mesh& mesh, std::span<const FaceHandle> faces, const Seam& seam,
                 const Structure& structure, std::span<const int> face_region,
                 const EngineStart& whole, std::span<std::uint32_t> local, Chunk& chunk)
{
    std::unordered_map<std::uint64_t, std::uint32_t> local_fan;  // (vertex of mesh, fan) -> chunk
    chunk.structure.regions = structure.regions;
    chunk.structure.face_region.reserve(faces.size());
    chunk.reference_normals.reserve(faces.size());
    chunk.mesh.reserve(faces.size() / 2 + 64, faces.size() * 3 / 2 + 64, faces.size());
    const auto vertex_for = [&](HalfedgeHandle outgoing) -> VertexHandle
    {
        const VertexHandle v = mesh.from_vertex_handle(outgoing);
        const auto vi = static_cast<std::uint32_t>(v.idx());
        std::uint32_t* slot = &local[vi];
        if (seam.seam[vi] != 0)
        {
            const std::uint64_t key =
                (static_cast<std::uint64_t>(vi) << 32U) |
                static_cast<std::uint32_t>(seam.fan[static_cast<std::size_t>(outgoing.idx())]);
            slot = &local_fan.try_emplace(key, kNoVertex).first->second;
        }
        if (*slot == kNoVertex)
        {
            *slot = static_cast<std::uint32_t>(chunk.mesh.n_vertices());
            chunk.mesh.add_vertex(mesh.point(v));
            chunk.global_vertex.push_back(vi);
        }
        return VertexHandle(static_cast<int>(*slot));
    };
    for (const FaceHandle f : faces)
    {
        const HalfedgeHandle h0 = mesh.halfedge_handle(f);
        const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
        const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
        const FaceHandle added =
            chunk.mesh.add_face(vertex_for(h0), vertex_for(h1), vertex_for(h2));
        if (!added.is_valid())
        {
            chunk.built = false;
            return;
        }
        chunk.structure.face_region.push_back(face_region[static_cast<std::size_t>(f.idx())]);
        chunk.reference_normals.push_back(
            whole.reference_normals[static_cast<std::size_t>(f.idx())]);
    }
}

// Collapses one chunk's mesh, its seam and the seam's neighbours locked, down to its share of
// \p floor_vertices of the \p live_vertices, with \p params' bound.
void collapse_chunk(Chunk& chunk, const Seam& seam, const EngineStart& whole,
                    const CollapseParams& params, std::size_t floor_vertices,
                    std::size_t live_vertices, const Progress* progress)
{
    const std::size_t n = chunk.mesh.n_vertices();
    EngineStart start;
    start.quadrics.reserve(n);
    std::vector<std::uint8_t> locked(n, 0);
    start.frozen.assign(n, 0);
    std::size_t locked_count = 0;
    for (std::size_t v = 0; v < n; ++v)
    {
        const std::uint32_t g = chunk.global_vertex[v];
        start.quadrics.push_back(whole.quadrics[g]);
        locked[v] = seam.locked[g];
        start.frozen[v] = seam.seam[g];
        // The engine locks the border itself under lock_boundary: those stay too.
        const bool stays =
            locked[v] != 0 ||
            (params.lock_boundary && chunk.mesh.is_boundary(VertexHandle(static_cast<int>(v))));
        locked_count += stays ? 1U : 0U;
    }
    start.reference_normals = chunk.reference_normals;
    start.mean_edge_m = whole.mean_edge_m;
    start.chunk = true;
    CollapseParams own = params;
    own.target_vertices = locked_count + (floor_vertices * n + live_vertices - 1) /
                                             std::max<std::size_t>(1, live_vertices);
    CollapseEngine engine(chunk.mesh, chunk.structure, own, locked, progress, std::move(start));
    chunk.report = engine.run({});
    const std::vector<Quadric> quadrics = engine.take_quadrics();

    std::vector<std::uint32_t> compact_of(n, kNoVertex);
    for (auto f : chunk.mesh.faces())
    {
        const HalfedgeHandle h0 = chunk.mesh.halfedge_handle(f);
        const HalfedgeHandle h1 = chunk.mesh.next_halfedge_handle(h0);
        const VertexHandle corners[3] = {chunk.mesh.from_vertex_handle(h0),
                                         chunk.mesh.to_vertex_handle(h0),
                                         chunk.mesh.to_vertex_handle(h1)};
        std::array<std::uint32_t, 3> face{};
        for (std::size_t k = 0; k < 3; ++k)
        {
            const auto v = static_cast<std::size_t>(corners[k].idx());
            if (compact_of[v] == kNoVertex)
            {
                compact_of[v] = static_cast<std::uint32_t>(chunk.vertex_global.size());
                chunk.vertex_global.push_back(chunk.global_vertex[v]);
                chunk.vertex_point.push_back(chunk.mesh.point(corners[k]));
                chunk.vertex_quadric.push_back(quadrics[v]);
            }
            face[k] = compact_of[v];
        }
        chunk.faces.push_back(face);
        const auto fi = static_cast<std::size_t>(f.idx());
        chunk.face_region.push_back(chunk.structure.face_region[fi]);
        chunk.face_reference_normal.push_back(chunk.reference_normals[fi]);
    }
    chunk.mesh = Mesh();
    chunk.structure = Structure();
    chunk.global_vertex = {};
    chunk.reference_normals = {};
}

}  // namespace

bool collapses_in_chunks(const Mesh& mesh, const CollapseParams& params)
{
    return params.chunk_faces > 0 && params.chunk_max_error_ratio > 0.0 &&
           mesh.n_faces() >= kMinChunks * params.chunk_faces;
}

std::optional<CollapseReport> collapse_in_chunks(Mesh& mesh, const Structure& structure,
                                                 const CollapseParams& params,
                                                 std::span<const std::uint8_t> locked_vertices,
                                                 std::span<const std::size_t> snapshot_vertices,
                                                 const Progress* progress, bool& cancelled)
{
    // Once on the whole mesh: the degenerate faces repaired, the quadrics of eq. (10) (border
    // quadrics from the real borders only, not from the cuts) and the first face normals.
    CollapseReport whole_report;
    std::vector<int> face_region;
    EngineStart whole;
    {
        CollapseEngine engine(mesh, structure, params, locked_vertices);
        whole = engine.prepare();
        whole_report = engine.report();
        face_region = engine.face_regions();
    }
    // The vertex count the chunks together must not go below: the finest target in force.
    std::size_t floor_vertices = whole_report.target_vertices;
    if (params.target_faces > 0)
    {
        floor_vertices = std::max(floor_vertices, params.target_faces / 2);
    }
    for (const std::size_t lod : snapshot_vertices)
    {
        floor_vertices = std::max(floor_vertices, lod);
    }
    std::vector<std::vector<FaceHandle>> chunk_faces;
    const std::vector<std::int32_t> chunk_of =
        cut_into_chunks(mesh, params.chunk_faces, chunk_faces);
    // lock_boundary needs no entry here: each chunk's engine locks its mesh's border (the real one
    // and the seam), and the joined one the real border.
    const Seam seam = find_seam(mesh, chunk_of, locked_vertices);
    const auto live_vertices =
        static_cast<std::size_t>(std::distance(mesh.vertices().begin(), mesh.vertices().end()));
    const std::size_t expected_collapses = live_vertices - std::min(live_vertices, floor_vertices);

    CollapseParams chunk_params = params;
    chunk_params.target_faces = 0;
    chunk_params.target_ratio = 0.0;
    chunk_params.max_error_m = params.chunk_max_error_ratio * whole.mean_edge_m;
    if (params.max_error_m > 0.0)
    {
        chunk_params.max_error_m = std::min(chunk_params.max_error_m, params.max_error_m);
    }
    std::vector<Chunk> chunks(chunk_faces.size());
    std::vector<std::uint32_t> local(mesh.n_vertices(), kNoVertex);
    SharedProgress shared_progress(progress, expected_collapses);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t c = range.begin(); c != range.end(); ++c)
                          {
                              build_chunk(mesh, chunk_faces[c], seam, structure, face_region, whole,
                                          local, chunks[c]);
                              if (chunks[c].built)
                              {
                                  collapse_chunk(chunks[c], seam, whole, chunk_params,
                                                 floor_vertices, live_vertices,
                                                 shared_progress.for_chunks());
                              }
                          }
                      });
    if (shared_progress.cancelled())
    {
        cancelled = true;
        return whole_report;
    }
    if (std::any_of(chunks.begin(), chunks.end(), [](const Chunk& c) { return !c.built; }))
    {
        return std::nullopt;
    }
    // Joined in chunk order, vertices in the order the faces first use them.
    Mesh joined;
    set_mesh_origin(joined, mesh_origin(mesh));
    Structure joined_structure;
    joined_structure.regions = structure.regions;
    EngineStart next;
    next.mean_edge_m = whole.mean_edge_m;
    std::vector<std::uint8_t> joined_locks;
    std::vector<std::int32_t> joined_of_seam(mesh.n_vertices(), -1);
    CollapseReport report = whole_report;
    for (Chunk& chunk : chunks)
    {
        std::vector<VertexHandle> joined_of(chunk.vertex_global.size());
        for (std::size_t k = 0; k < joined_of.size(); ++k)
        {
            const std::uint32_t g = chunk.vertex_global[k];
            std::int32_t* shared = seam.seam[g] != 0 ? &joined_of_seam[g] : nullptr;
            if (shared != nullptr && *shared >= 0)
            {
                joined_of[k] = VertexHandle(*shared);
                continue;
            }
            joined_of[k] = joined.add_vertex(chunk.vertex_point[k]);
            next.quadrics.push_back(chunk.vertex_quadric[k]);
            joined_locks.push_back(!locked_vertices.empty() && locked_vertices[g] != 0 ? 1 : 0);
            if (shared != nullptr)
            {
                *shared = joined_of[k].idx();
            }
        }
        for (std::size_t f = 0; f < chunk.faces.size(); ++f)
        {
            const auto& [a, b, c] = chunk.faces[f];
            if (!joined.add_face(joined_of[a], joined_of[b], joined_of[c]).is_valid())
            {
                return std::nullopt;
            }
        }
        joined_structure.face_region.insert(joined_structure.face_region.end(),
                                            chunk.face_region.begin(), chunk.face_region.end());
        next.reference_normals.insert(next.reference_normals.end(),
                                      chunk.face_reference_normal.begin(),
                                      chunk.face_reference_normal.end());
        add_counts(chunk.report, report);
        chunk = Chunk();
    }
    // A vertex without a face is in no chunk; the whole collapse keeps it, and so does the join.
    for (auto v : mesh.vertices())
    {
        if (mesh.is_isolated(v))
        {
            const auto g = static_cast<std::size_t>(v.idx());
            joined.add_vertex(mesh.point(v));
            next.quadrics.push_back(whole.quadrics[g]);
            joined_locks.push_back(!locked_vertices.empty() && locked_vertices[g] != 0 ? 1 : 0);
        }
    }
    next.max_error_m = report.max_error_m;

    // The greedy collapse on what the chunks left, to the caller's targets: a ratio is one of the
    // input's vertices.
    CollapseParams rest = params;
    rest.target_vertices = whole_report.target_vertices;
    rest.target_ratio = 0.0;
    if (joined_locks.end() == std::find(joined_locks.begin(), joined_locks.end(), 1))
    {
        joined_locks.clear();
    }
    // The joined collapse reports on the rest of the caller's bar.
    const double chunks_share =
        std::min(1.0, static_cast<double>(report.collapses) /
                          static_cast<double>(std::max<std::size_t>(1, expected_collapses)));
    Progress rest_progress;
    if (progress != nullptr)
    {
        rest_progress.every_n_collapses = progress->every_n_collapses;
        rest_progress.report = [&](std::string_view stage, double fraction)
        { return progress->notify(stage, chunks_share + (1.0 - chunks_share) * fraction); };
    }
    CollapseEngine engine(joined, joined_structure, rest, joined_locks,
                          progress != nullptr ? &rest_progress : nullptr, std::move(next));
    CollapseReport last = engine.run(snapshot_vertices);
    cancelled = engine.cancelled();
    last.vertices_in = report.vertices_in;
    last.faces_in = report.faces_in;
    last.target_vertices = report.target_vertices;
    last.locked_vertices = report.locked_vertices;
    last.degenerate_faces_repaired += report.degenerate_faces_repaired;
    last.chunks = chunks.size();
    last.chunk_collapses = report.collapses;
    add_counts(report, last);
    mesh = std::move(joined);
    return last;
}

}  // namespace citylod::detail
