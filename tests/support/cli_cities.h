#pragma once
// Small city inputs the CLI tests run `citylod run` on.

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_runner.h"

namespace citylod::testing
{

//! The source tree: the schemas in docs/ and tests/data/schemas the outputs are checked against.
inline const std::filesystem::path kSourceDir = CITYLOD_SOURCE_DIR;

//! The bundled sample city: 4 tiles of 3DBAG buildings with footprints (data/sample/SOURCES.md).
inline const std::filesystem::path kSampleCity = kSourceDir / "data/sample/city";

//! Flags of a `citylod run` of the sample city by its footprints into \p out, writing \p formats
//! (comma-separated), on \p threads threads, without progress.
inline std::string sample_city_run_flags(const std::filesystem::path& out, int threads,
                                         const std::string& formats)
{
    return "run --input " + quoted(kSampleCity) + " --footprints " +
           quoted(kSampleCity / "footprints.gpkg") + " --out " + quoted(out) + " --formats " +
           formats + " --progress none --threads " + std::to_string(threads);
}

//! A JSON file the CLI wrote (manifest, report JSON, plan), parsed.
inline nlohmann::json read_json(const std::filesystem::path& path)
{
    return nlohmann::json::parse(read_text(path));
}

//! \p houses noisy synthetic houses 40 m apart in one mesh file, one building per connected
//! component: house i has shape shapes[i % size] and seed first_seed + i.
inline void write_houses(const std::filesystem::path& path, int houses,
                         std::span<const synth::Shape> shapes, double noise_ratio,
                         std::uint64_t first_seed)
{
    Mesh city;
    for (int i = 0; i < houses; ++i)
    {
        synth::BuildingSpec spec;
        spec.shape = shapes[static_cast<std::size_t>(i) % shapes.size()];
        spec.edge_length_m = 1.0;
        spec.noise_ratio = noise_ratio;
        spec.seed = first_seed + static_cast<std::uint64_t>(i);
        const Mesh house = synth::make_building(spec).noisy;
        std::vector<VertexHandle> map(house.n_vertices());
        for (auto v : house.vertices())
        {
            map[static_cast<std::size_t>(v.idx())] =
                city.add_vertex(house.point(v) + Vec3d(40.0 * static_cast<double>(i), 0.0, 0.0));
        }
        for (auto f : house.faces())
        {
            std::vector<VertexHandle> corners;
            for (auto v : house.fv_range(f))
            {
                corners.push_back(map[static_cast<std::size_t>(v.idx())]);
            }
            city.add_face(corners);
        }
    }
    ASSERT_TRUE(write_mesh(city, path).ok());
}

//! \p houses houses as write_houses makes them with noise ratio 0.1, cycling gable, flat, hip and
//! L-shape: the city of the run, resume and crash tests.
inline void write_mixed_houses(const std::filesystem::path& path, int houses,
                               std::uint64_t first_seed)
{
    const synth::Shape shapes[] = {synth::Shape::gable, synth::Shape::flat, synth::Shape::hip,
                                   synth::Shape::l_shape};
    write_houses(path, houses, shapes, 0.1, first_seed);
}

//! Flags of a quick `citylod run` on these cities: local coordinates, two LODs, no progress.
inline constexpr const char* kQuickRunFlags = " --allow-local --lods 0.3,auto --progress none";

//! Flags of a one-LOD, one-thread run; buildings this small would otherwise be taken as clutter by
//! the derived area threshold.
inline constexpr const char* kSmallBuildingRunFlags =
    " --allow-local --lods auto --threads 1 --progress none"
    " --set /split/min_component_area_m2=1";

//! Two closed square pyramids 50 m apart in one OBJ: two buildings by connected components, small
//! enough that a run takes well under a second.
inline void write_pyramids(const std::filesystem::path& path)
{
    std::string text;
    for (int k = 0; k < 2; ++k)
    {
        const std::string x0 = std::to_string(50 * k);
        const std::string x1 = std::to_string(50 * k + 15);
        text += "v " + x0 + " 0 0\nv " + x1 + " 0 0\nv " + x1 + " 15 0\nv " + x0 + " 15 0\n";
        text += "v " + std::to_string(50 * k + 7) + ".5 7.5 8\n";
        const int b = 5 * k;
        for (const auto& face : {std::array{1, 2, 5}, std::array{2, 3, 5}, std::array{3, 4, 5},
                                 std::array{4, 1, 5}, std::array{1, 4, 3}, std::array{1, 3, 2}})
        {
            text += "f " + std::to_string(face[0] + b) + " " + std::to_string(face[1] + b) + " " +
                    std::to_string(face[2] + b) + "\n";
        }
    }
    write_text(path, text);
}

}  // namespace citylod::testing
