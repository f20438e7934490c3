// One mesh reader fed arbitrary bytes through read_mesh_from_memory, the entry point that read_mesh
// shares after loading the file. Built once per format: CITYLOD_FUZZ_FORMAT names it.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "citylod/core/io.h"

#include "invariants.h"

#ifndef CITYLOD_FUZZ_FORMAT
#error "define CITYLOD_FUZZ_FORMAT to obj, ply, off or stl"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace citylod;
    constexpr std::string_view kName = "fuzz-input";
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    auto loaded = read_mesh_from_memory(bytes, MeshFormat::CITYLOD_FUZZ_FORMAT, kName);
    if (!loaded.ok())
    {
        fuzz::check_failure(loaded.status, kName);
        return 0;
    }
    fuzz::check_mesh(loaded->mesh, /*unit_normals=*/true, /*allow_isolated=*/false);
    if (loaded->mesh.n_faces() == 0)
    {
        fuzz::violated("a successful read returned no face");
    }
    return 0;
}
