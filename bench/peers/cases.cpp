#include "cases.h"

#include <algorithm>
#include <stdexcept>

#include "citylod/core/io.h"

namespace citylod::peers
{
namespace
{

BenchCase building_case(synth::Shape shape, double noise, const CaseOptions& options)
{
    synth::BuildingSpec spec;
    spec.shape = shape;
    spec.edge_length_m = options.edge_length_m;
    spec.noise_ratio = noise;
    spec.seed = options.seed;
    synth::SyntheticBuilding building = synth::make_building(spec);
    BenchCase bench_case;
    bench_case.name = synth::to_string(shape);
    bench_case.noise = noise;
    bench_case.input = std::move(building.noisy);
    bench_case.truth = std::move(building.clean);
    bench_case.planes = std::move(building.planes);
    const std::size_t planes = std::max<std::size_t>(bench_case.planes.size(), 4);
    bench_case.budgets = {{"2x planes", 2 * planes}, {"4x planes", 4 * planes}};
    return bench_case;
}

}  // namespace

std::vector<BenchCase> synthetic_cases(const CaseOptions& options)
{
    std::vector<BenchCase> cases;
    for (const auto& name : options.shapes)
    {
        synth::Shape shape{};
        if (!synth::shape_from_string(name, shape))
        {
            throw std::invalid_argument("unknown shape " + name);
        }
        for (const double noise : options.noise_levels)
        {
            cases.push_back(building_case(shape, noise, options));
        }
    }
    return cases;
}

BenchCase torus_case(std::uint64_t seed)
{
    // Table 3: the torus has 2,686 vertices, noise 30% of the mean edge, simplified to 50.
    synth::BuildingSpec spec;
    spec.shape = synth::Shape::torus;
    spec.noise_ratio = 0.3;
    spec.seed = seed;
    synth::SyntheticBuilding building = synth::make_building(spec);
    BenchCase bench_case;
    bench_case.name = "torus";
    bench_case.noise = 0.3;
    bench_case.input = std::move(building.noisy);
    bench_case.truth = std::move(building.clean);
    bench_case.budgets = {{"50 vertices", 50}, {"100 vertices", 100}};
    return bench_case;
}

std::vector<BenchCase> real_cases(const std::filesystem::path& dir)
{
    std::vector<BenchCase> cases;
    if (dir.empty() || !std::filesystem::is_directory(dir))
    {
        return cases;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    {
        if (entry.is_regular_file() && format_from_path(entry.path()) != MeshFormat::unknown)
        {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files)
    {
        auto loaded = read_mesh(file);
        if (!loaded)
        {
            continue;
        }
        BenchCase bench_case;
        bench_case.name = file.stem().string();
        bench_case.input = std::move(loaded->mesh);
        const std::size_t vertices = bench_case.input.n_vertices();
        for (const double share : {0.20, 0.05, 0.01})
        {
            bench_case.budgets.emplace_back(
                std::to_string(static_cast<int>(share * 100 + 0.5)) + "% vertices",
                std::max<std::size_t>(
                    8, static_cast<std::size_t>(share * static_cast<double>(vertices))));
        }
        cases.push_back(std::move(bench_case));
    }
    return cases;
}

std::vector<std::pair<std::string, std::size_t>> curve_budgets(std::size_t planes,
                                                               std::size_t vertices)
{
    std::vector<std::pair<std::string, std::size_t>> budgets;
    const std::size_t base = std::max<std::size_t>(planes, 4);
    for (const std::size_t factor : {1U, 2U, 4U, 8U, 16U, 32U})
    {
        if (factor * base < vertices)
        {
            budgets.emplace_back(std::to_string(factor) + "x planes", factor * base);
        }
    }
    return budgets;
}

}  // namespace citylod::peers
