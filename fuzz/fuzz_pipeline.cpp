// The whole core on a small fuzzed mesh: read -> filter -> segment -> collapse to a small target.
// The input layout (option bytes, then the file) is tests/support/fuzz_pipeline_case.h, shared
// with the unit test that replays the regression fixtures.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <tbb/global_control.h>

#include "citylod/core/io.h"
#include "citylod/core/simplify.h"

#include "fuzz_pipeline_case.h"
#include "invariants.h"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/)
{
    // One worker: the stages are deterministic for any thread count, and a fuzzing job should not
    // compete with the machine's other work for cores.
    static const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace citylod;
    constexpr std::string_view kName = "fuzz-input";
    testing::PipelineCase input;
    if (!testing::decode_pipeline_case({reinterpret_cast<const char*>(data), size}, input))
    {
        return 0;
    }
    auto loaded = read_mesh_from_memory(input.file, input.format, kName, input.read);
    if (!loaded.ok())
    {
        fuzz::check_failure(loaded.status, kName);
        return 0;
    }
    Mesh& mesh = loaded->mesh;
    if (mesh.n_faces() > testing::kPipelineMaxFaces)
    {
        return 0;
    }
    auto report = simplify(mesh, input.simplify);
    if (!report.ok())
    {
        // The stages report data problems without a file name (the caller adds it).
        if (report.status.detail.find('\n') != std::string::npos)
        {
            fuzz::violated("stage error spans several lines: " + report.status.detail);
        }
        return 0;
    }
    fuzz::check_mesh(mesh, /*unit_normals=*/false, /*allow_isolated=*/false);
    for (auto f : mesh.faces())
    {
        if (!(mesh.calc_face_area(f) > 0.0))
        {
            fuzz::violated("output face " + std::to_string(f.idx()) + " has no area");
        }
    }
    if (report->collapse.vertices_out != mesh.n_vertices() ||
        report->collapse.faces_out != mesh.n_faces())
    {
        fuzz::violated("the collapse report does not match the mesh");
    }
    return 0;
}
