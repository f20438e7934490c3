// The georeference sidecar path of the tiler (tiler/georef.h) on an arbitrary ContextCapture / DJI
// Terra metadata.xml: the bytes are written to metadata.xml in a scratch folder whose sidecars
// resolve_georeference then reads (XML through GDAL, the CRS through OSR).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "citylod/tiler/georef.h"

#include "invariants.h"

namespace
{

std::filesystem::path g_folder;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/)
{
    // One folder per process, so parallel fuzzing jobs do not read each other's file.
    g_folder = std::filesystem::temp_directory_path() /
               ("citylod-fuzz-georef-" + std::to_string(getpid()));
    std::filesystem::create_directories(g_folder);
    // libFuzzer ends a run by exit(); fork mode starts a process per job, so without this every
    // job left its folder in the temporary directory.
    std::atexit(
        []
        {
            std::error_code ignored;
            std::filesystem::remove_all(g_folder, ignored);
        });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace citylod;
    const std::filesystem::path file = g_folder / "metadata.xml";
    std::FILE* out = std::fopen(file.c_str(), "wb");
    if (out == nullptr || std::fwrite(data, 1, size, out) != size || std::fclose(out) != 0)
    {
        fuzz::violated("cannot write " + file.string());
    }
    tiler::CityInputSpec spec;
    spec.input = g_folder / "Data";
    auto resolved = tiler::resolve_georeference(spec, {g_folder});
    if (!resolved.ok())
    {
        if (resolved.status.detail.find('\n') != std::string::npos)
        {
            fuzz::violated("error message spans several lines: " + resolved.status.detail);
        }
        if (resolved.status.detail.rfind(file.string() + ": ", 0) != 0)
        {
            fuzz::violated("error does not name the sidecar: " + resolved.status.detail);
        }
        return 0;
    }
    const tiler::GeoReference& georef = *resolved;
    for (double value : georef.origin)
    {
        if (!std::isfinite(value))
        {
            fuzz::violated("the origin is not finite");
        }
    }
    if (georef.local || georef.crs.empty())
    {
        fuzz::violated("a resolved sidecar georeference has no CRS");
    }
    if (!georef.enu && georef.crs_wkt.empty())
    {
        fuzz::violated("a resolved projected CRS has no WKT");
    }
    return 0;
}
