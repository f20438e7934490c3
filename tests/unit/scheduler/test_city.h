#pragma once
// A small in-memory City for the scheduler tests: synthetic buildings placed side by side in a
// few tiles, some of which can be made to fail on purpose; it counts loads and their overlap.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <stdexcept>
#include <thread>

#include "citylod/config/run_config.h"
#include "citylod/core/io.h"
#include "citylod/scheduler/run.h"
#include "citylod/synth/building.h"
#include "citylod/tiler/city.h"

#include "cli_runner.h"

namespace citylod::testing
{

enum class Sabotage
{
    none,
    load_error,  // load_building returns an error status
    throws,      // load_building throws
    nan_vertex,  // the mesh has a NaN point: the core refuses it
};

struct TestBuilding
{
    std::string id;
    std::string tile = "T0";
    synth::Shape shape = synth::Shape::gable;
    Sabotage sabotage = Sabotage::none;
    double edge_length_m = 1.0;
};

class TestCity : public tiler::City
{
public:
    // Building i stands 40 m east of building i-1, far from the CRS origin (RD-like numbers).
    TestCity(const std::filesystem::path& folder, std::vector<TestBuilding> specs,
             tiler::GeoReference georef = local_georeference(), bool with_ground = false)
        : georef_(std::move(georef)), with_ground_(with_ground)
    {
        std::sort(specs.begin(), specs.end(),
                  [](const TestBuilding& a, const TestBuilding& b) { return a.id < b.id; });
        std::map<std::string, std::vector<std::size_t>> by_tile;
        for (std::size_t i = 0; i < specs.size(); ++i)
        {
            synth::BuildingSpec spec;
            spec.shape = specs[i].shape;
            spec.edge_length_m = specs[i].edge_length_m;
            spec.noise_ratio = 0.1;
            spec.seed = 7 + i;
            Mesh mesh = synth::make_building(spec).noisy;
            const Vec3d shift(40.0 * static_cast<double>(i), 0.0, 0.0);
            for (auto v : mesh.vertices())
            {
                mesh.point(v) += shift;
            }
            set_mesh_origin(mesh, Vec3d(85000.0, 446000.0, 2.0));
            if (specs[i].sabotage == Sabotage::nan_vertex)
            {
                mesh.point(*mesh.vertices_begin())[0] = std::nan("");
            }
            tiler::BuildingRef ref;
            ref.id = specs[i].id;
            ref.owner_tile = specs[i].tile;
            ref.source_tiles = {specs[i].tile};
            ref.face_estimate = mesh.n_faces();
            const BoundingBox box = bounding_box(mesh);
            const Vec3d o = mesh_origin(mesh);
            ref.bbox = {box.min[0] + o[0], box.min[1] + o[1], box.min[2] + o[2],
                        box.max[0] + o[0], box.max[1] + o[1], box.max[2] + o[2]};
            ref.reference_point = {0.5 * (ref.bbox[0] + ref.bbox[3]),
                                   0.5 * (ref.bbox[1] + ref.bbox[4]), ref.bbox[2]};
            refs_.push_back(ref);
            meshes_.push_back(std::move(mesh));
            sabotage_.push_back(specs[i].sabotage);
            by_tile[specs[i].tile].push_back(i);
        }
        for (const auto& [name, members] : by_tile)
        {
            tiler::TileRef tile;
            tile.name = name;
            tile.mesh_path = folder / (name + ".ply");
            std::array<double, 6> box{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
            Mesh all;
            set_mesh_origin(all, Vec3d(85000.0, 446000.0, 2.0));
            for (std::size_t i : members)
            {
                for (std::size_t a = 0; a < 3; ++a)
                {
                    box[a] = std::min(box[a], refs_[i].bbox[a]);
                    box[a + 3] = std::max(box[a + 3], refs_[i].bbox[a + 3]);
                }
                tile.face_count += meshes_[i].n_faces();
                if (sabotage_[i] != Sabotage::nan_vertex)
                {
                    append(all, meshes_[i]);
                }
            }
            // The tile file only has to exist and change with its content (it is hashed).
            (void)write_mesh(all, tile.mesh_path);
            tile.bbox = box;
            tiles_.push_back(tile);
        }
        for (const auto& ref : refs_)
        {
            loads_of_[ref.id] = 0;
        }
    }

    static tiler::GeoReference local_georeference()
    {
        tiler::GeoReference georef;
        georef.local = true;
        return georef;
    }

    const tiler::GeoReference& georeference() const override { return georef_; }
    const std::vector<tiler::TileRef>& tiles() const override { return tiles_; }
    const std::vector<tiler::BuildingRef>& buildings() const override { return refs_; }
    const std::vector<std::string>& warnings() const override { return warnings_; }
    double weld_tolerance_m() const override { return 0.0; }

    Result<tiler::BuildingMesh> load_building(std::size_t index) const override
    {
        const int now = ++in_flight_;
        int seen = max_in_flight_.load();
        while (now > seen && !max_in_flight_.compare_exchange_weak(seen, now))
        {
        }
        ++loads_;
        ++loads_of_.at(refs_[index].id);
        // Widen the overlap of concurrent loads so the admission test sees it.
        std::this_thread::sleep_for(std::chrono::milliseconds(load_delay_ms));
        --in_flight_;
        switch (sabotage_[index])
        {
            case Sabotage::load_error:
                return Status::error(Errc::parse_error, "T0.ply: line 3: broken on purpose");
            case Sabotage::throws:
                throw std::runtime_error("thrown on purpose");
            default:
                break;
        }
        tiler::BuildingMesh building;
        building.mesh = meshes_[index];
        building.locked_vertices.assign(building.mesh.n_vertices(), 0);
        return building;
    }

    Result<tiler::BuildingMesh> load_remainder(std::size_t tile_index) const override
    {
        tiler::BuildingMesh remainder;
        set_mesh_origin(remainder.mesh, Vec3d(85000.0, 446000.0, 2.0));
        if (with_ground_)
        {
            synth::BuildingSpec spec;
            spec.shape = synth::Shape::plane;
            spec.edge_length_m = 2.0;
            spec.seed = 99 + tile_index;
            remainder.mesh = synth::make_building(spec).noisy;
            set_mesh_origin(remainder.mesh, Vec3d(85000.0, 446000.0, 1.0));
        }
        remainder.locked_vertices.assign(remainder.mesh.n_vertices(), 0);
        return remainder;
    }

    int loads() const { return loads_.load(); }
    int loads_of(const std::string& id) const
    {
        const auto found = loads_of_.find(id);
        return found == loads_of_.end() ? 0 : found->second.load();
    }
    int max_concurrent_loads() const { return max_in_flight_.load(); }
    int load_delay_ms = 0;

private:
    static void append(Mesh& to, const Mesh& from)
    {
        std::vector<VertexHandle> map(from.n_vertices());
        for (auto v : from.vertices())
        {
            map[static_cast<std::size_t>(v.idx())] =
                to.add_vertex(from.point(v) + mesh_origin(from) - mesh_origin(to));
        }
        for (auto f : from.faces())
        {
            std::vector<VertexHandle> corners;
            for (auto v : from.fv_range(f))
            {
                corners.push_back(map[static_cast<std::size_t>(v.idx())]);
            }
            to.add_face(corners);
        }
    }

    tiler::GeoReference georef_;
    bool with_ground_;
    std::vector<tiler::TileRef> tiles_;
    std::vector<tiler::BuildingRef> refs_;
    std::vector<Mesh> meshes_;
    std::vector<Sabotage> sabotage_;
    std::vector<std::string> warnings_;
    mutable std::atomic<int> loads_{0};
    mutable std::atomic<int> in_flight_{0};
    mutable std::atomic<int> max_in_flight_{0};
    // Keys are fixed at construction, so concurrent increments touch existing atomics only.
    mutable std::map<std::string, std::atomic<int>> loads_of_;
};

//! A run config for a TestCity (given to run_city directly, so no input path is read): output
//! into \p out, two LODs, a short filter so the tests stay fast.
inline config::RunConfig small_config(const std::filesystem::path& out, int threads = 2)
{
    config::RunConfig config;
    config.input.path = "unused";
    config.output.folder = out;
    config.threads = threads;
    config.lods = {{LodTarget::Kind::ratio, 0.3}, {LodTarget::Kind::automatic, 0.0}};
    config.simplify.filter.iterations = 3;
    return config;
}

inline scheduler::RunContext quiet_context()
{
    scheduler::RunContext context;
    context.tool_version = "test";
    context.progress = scheduler::ProgressMode::none;
    return context;
}

}  // namespace citylod::testing
