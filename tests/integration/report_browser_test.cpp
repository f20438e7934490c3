// The run report in a real browser: headless Chromium (Debian's chromium) opens report.html from
// disk, the table lists every building of the manifest, and the three.js view draws a building's
// input and LODs (a screenshot of the canvas is not blank). `citylod render` is checked the same
// way. A missing browser fails these tests: they are the only check that the page works.

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "citylod/core/io.h"
#include "citylod/synth/building.h"

#include "cli_cities.h"
#include "cli_runner.h"

namespace citylod
{
namespace
{

using nlohmann::json;
using testing::quoted;
using testing::run_command;
using testing::TempDir;

// Headless Chromium with WebGL on the CPU (SwiftShader); root needs --no-sandbox.
std::string browser(const TempDir& scratch)
{
    std::string command =
        "chromium --headless=new --disable-gpu --use-angle=swiftshader "
        "--enable-unsafe-swiftshader --hide-scrollbars --no-first-run "
        "--virtual-time-budget=5000 --user-data-dir=" +
        quoted(scratch / "profile");
    if (::geteuid() == 0)
    {
        command += " --no-sandbox";
    }
    return command;
}

// Decodes an 8-bit RGB(A) PNG with the standard library only and prints "width height share
// colours": the share of pixels that differ from the background colour of the view (#f4f4f4)
// and the number of distinct colours.
constexpr const char* kPngStats = R"(import struct, sys, zlib
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
pos, idat, width = 8, b'', 0
while pos < len(data):
    length, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + length]
    if kind == b'IHDR':
        width, height, depth, colour = struct.unpack('>IIBB', body[:10])
        assert depth == 8 and colour in (2, 6), 'only 8-bit RGB/RGBA'
        bpp = 3 if colour == 2 else 4
    elif kind == b'IDAT':
        idat += body
    pos += 12 + length
raw, stride, rows, prev = zlib.decompress(idat), width * bpp, [], bytearray(width * bpp)
for y in range(height):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line)
    prev = line
pixels = [bytes(r[i:i + 3]) for r in rows for i in range(0, stride, bpp)]
other = sum(1 for p in pixels if max(abs(v - 244) for v in p) > 8)
print(width, height, other / len(pixels), len(set(pixels)))
)";

struct PngStats
{
    int width = 0;
    int height = 0;
    double drawn = 0.0;  // share of pixels that are not background
    int colours = 0;
};

PngStats png_stats(const std::filesystem::path& png, const TempDir& scratch)
{
    testing::write_text(scratch / "png_stats.py", kPngStats);
    const auto result =
        testing::shell("python3 " + quoted(scratch / "png_stats.py") + " " + quoted(png));
    PngStats stats;
    EXPECT_EQ(result.exit_code, 0) << result.out;
    std::istringstream(result.out) >> stats.width >> stats.height >> stats.drawn >> stats.colours;
    return stats;
}

// Three synthetic houses 40 m apart in one OBJ, split into buildings by components.
void write_report_city(const std::filesystem::path& path)
{
    const synth::Shape shapes[] = {synth::Shape::gable, synth::Shape::hip, synth::Shape::l_shape};
    testing::write_houses(path, 3, shapes, 0.05, 11);
}

class ReportInBrowser : public ::testing::Test
{
protected:
    void SetUp() override
    {
        ASSERT_EQ(testing::shell("command -v chromium").exit_code, 0)
            << "headless Chromium is needed for the report's browser test: install Debian's "
               "chromium (scripts/bootstrap.sh does)";
        write_report_city(dir_ / "city.obj");
        const auto result =
            run_command("run --input " + quoted(dir_ / "city.obj") + testing::kQuickRunFlags +
                            " --out " + quoted(dir_ / "out"),
                        dir_);
        ASSERT_EQ(result.exit_code, 0) << result.err;
        std::ifstream in(dir_ / "out/manifest.json");
        manifest_ = json::parse(in);
    }

    TempDir dir_;
    json manifest_;
};

TEST_F(ReportInBrowser, TableListsEveryBuildingAndTheViewLoads)
{
    const std::string url = "file://" + (dir_ / "out/report.html").string();
    const auto dom =
        testing::shell(browser(dir_) + " --dump-dom " + quoted(std::filesystem::path(url)));
    ASSERT_EQ(dom.exit_code, 0) << dom.out;
    std::set<std::string> listed;
    const std::regex cell(R"re(<td class="id" data-v="([^"]*)")re");
    for (auto it = std::sregex_iterator(dom.out.begin(), dom.out.end(), cell);
         it != std::sregex_iterator(); ++it)
    {
        EXPECT_TRUE(listed.insert((*it)[1].str()).second) << "listed twice: " << (*it)[1];
    }
    std::set<std::string> ids;
    for (const auto& building : manifest_["buildings"])
    {
        ids.insert(building["id"].get<std::string>());
    }
    EXPECT_EQ(listed, ids);
    ASSERT_EQ(ids.size(), 3U);
    // The viewer writes what it shows once three.js ran and WebGL drew the first building: its
    // input (the manifest's face count, not LOD 0's) left of its LODs.
    const json& building = manifest_["buildings"][0];
    const std::string first = building["id"].get<std::string>();
    const std::string input_faces = std::to_string(building["input"]["faces"].get<std::size_t>());
    const std::string lod0_faces = std::to_string(building["lods"][0]["faces"].get<std::size_t>());
    ASSERT_NE(input_faces, lod0_faces);
    EXPECT_NE(dom.out.find("<span id=\"view-info\">" + first +
                           " (left to right: input, then finest to coarsest LOD) input: " +
                           input_faces + " faces, LOD 0: " + lod0_faces + " faces"),
              std::string::npos)
        << dom.out.substr(std::min(dom.out.find("view-info"), dom.out.size()), 300);
}

TEST_F(ReportInBrowser, ViewDrawsANonBlankCanvas)
{
    const std::string url = "file://" + (dir_ / "out/report.html").string() + "#view-only";
    const auto shot = testing::shell(
        browser(dir_) + " --window-size=960,480 --screenshot=" + quoted(dir_ / "view.png") + " " +
        quoted(std::filesystem::path(url)));
    ASSERT_EQ(shot.exit_code, 0) << shot.out;
    const PngStats stats = png_stats(dir_ / "view.png", dir_);
    EXPECT_EQ(stats.width, 960);
    EXPECT_EQ(stats.height, 480);
    // Two LODs of a house fill a good part of the view; shading gives many colours.
    EXPECT_GT(stats.drawn, 0.05);
    EXPECT_LT(stats.drawn, 0.95);
    EXPECT_GT(stats.colours, 20);
}

TEST_F(ReportInBrowser, RenderCommandWritesAStillImage)
{
    const std::string lod = manifest_["buildings"][1]["lods"][0]["file"].get<std::string>();
    const auto result = run_command("render " + quoted(dir_ / "out" / lod) + " " +
                                        quoted(dir_ / "house.png") + " --width 640 --height 400",
                                    dir_);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const PngStats stats = png_stats(dir_ / "house.png", dir_);
    EXPECT_EQ(stats.width, 640);
    EXPECT_EQ(stats.height, 400);
    EXPECT_GT(stats.drawn, 0.05);
    EXPECT_GT(stats.colours, 20);

    const auto missing =
        run_command("render " + quoted(dir_ / "none.obj") + " " + quoted(dir_ / "none.png"), dir_);
    EXPECT_NE(missing.exit_code, 0);
    EXPECT_EQ(testing::line_count(missing.err), 1U) << missing.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "none.png"));
}

}  // namespace
}  // namespace citylod
