// Mesh I/O throughput on a ~1.5M-triangle noisy terrain grid at UTM coordinates, generated on the
// fly: OBJ read (parse + weld + clean-up + topology repair + OpenMesh build), OBJ and binary PLY
// write, binary PLY read. Reported as triangles per second.

#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "citylod/core/io.h"

namespace
{

constexpr std::uint32_t kSide = 867;  // vertices per grid side: 2 * 866^2 = 1,499,912 triangles
constexpr double kTriangles = 2.0 * (kSide - 1) * (kSide - 1);

void append_fixed(std::string& out, double value)
{
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, 4);
    out.append(buffer, result.ptr);
}

void append_int(std::string& out, std::uint32_t value)
{
    char buffer[16];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

// Deterministic noise in [-0.5, 0.5) from the grid position.
double noise(std::uint32_t i, std::uint32_t j)
{
    std::uint64_t h = (static_cast<std::uint64_t>(i) << 32U) ^ j;
    h ^= h >> 33U;
    h *= 0xFF51AFD7ED558CCDULL;
    h ^= h >> 33U;
    return static_cast<double>(h >> 11U) / 9007199254740992.0 - 0.5;
}

// The grid's files, written once per process into a scratch folder removed at exit.
struct GridFiles
{
    std::filesystem::path dir;
    std::filesystem::path obj;
    std::filesystem::path ply;

    GridFiles()
    {
        dir = std::filesystem::temp_directory_path() / "citylod_bench_io";
        std::filesystem::create_directories(dir);
        obj = dir / "grid.obj";
        ply = dir / "grid.ply";
        std::string text;
        text.reserve(static_cast<std::size_t>(kTriangles) * 48);
        for (std::uint32_t j = 0; j < kSide; ++j)
        {
            for (std::uint32_t i = 0; i < kSide; ++i)
            {
                text += "v ";
                append_fixed(text, 391000.0 + 0.5 * i + 0.05 * noise(i, j));
                text += ' ';
                append_fixed(text, 5812000.0 + 0.5 * j + 0.05 * noise(j, i));
                text += ' ';
                append_fixed(text, 40.0 + 2.0 * std::sin(0.01 * i) * std::cos(0.013 * j) +
                                       0.1 * noise(i + 7, j));
                text += '\n';
            }
        }
        for (std::uint32_t j = 0; j + 1 < kSide; ++j)
        {
            for (std::uint32_t i = 0; i + 1 < kSide; ++i)
            {
                const std::uint32_t a = j * kSide + i + 1;
                text += "f ";
                append_int(text, a);
                text += ' ';
                append_int(text, a + 1);
                text += ' ';
                append_int(text, a + kSide + 1);
                text += "\nf ";
                append_int(text, a);
                text += ' ';
                append_int(text, a + kSide + 1);
                text += ' ';
                append_int(text, a + kSide);
                text += '\n';
            }
        }
        if (!citylod::write_file_atomic(obj, text).ok())
        {
            obj.clear();
            return;
        }
        const auto loaded = citylod::read_mesh(obj);
        if (!loaded || !citylod::write_mesh(loaded->mesh, ply).ok())
        {
            ply.clear();
        }
    }
    ~GridFiles()
    {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    GridFiles(const GridFiles&) = delete;
    GridFiles& operator=(const GridFiles&) = delete;
};

const GridFiles& grid()
{
    static const GridFiles files;
    return files;
}

void report_rate(benchmark::State& state)
{
    state.counters["triangles_per_second"] =
        benchmark::Counter(kTriangles, benchmark::Counter::kIsIterationInvariantRate);
}

void read_file(benchmark::State& state, const std::filesystem::path& path)
{
    if (path.empty())
    {
        state.SkipWithError("could not write the grid file");
        return;
    }
    for (auto _ : state)
    {
        auto loaded = citylod::read_mesh(path);
        if (!loaded)
        {
            state.SkipWithError(loaded.status.detail.c_str());
            return;
        }
        benchmark::DoNotOptimize(loaded->mesh.n_faces());
    }
    report_rate(state);
}

void write_file(benchmark::State& state, const char* name, const citylod::WriteOptions& options)
{
    const auto loaded = citylod::read_mesh(grid().obj);
    if (!loaded)
    {
        state.SkipWithError(loaded.status.detail.c_str());
        return;
    }
    const std::filesystem::path path = grid().dir / name;
    for (auto _ : state)
    {
        const citylod::Status status = citylod::write_mesh(loaded->mesh, path, options);
        if (!status)
        {
            state.SkipWithError(status.detail.c_str());
            return;
        }
    }
    report_rate(state);
}

void BM_ReadObj(benchmark::State& state)
{
    read_file(state, grid().obj);
}
void BM_ReadPlyBinary(benchmark::State& state)
{
    read_file(state, grid().ply);
}
void BM_WriteObj(benchmark::State& state)
{
    write_file(state, "out.obj", {});
}
void BM_WritePlyBinary(benchmark::State& state)
{
    write_file(state, "out.ply", {});
}

BENCHMARK(BM_ReadObj)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_WritePlyBinary)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
