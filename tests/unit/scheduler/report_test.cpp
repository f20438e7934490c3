// The HTML run report: every manifest building in the table, self-contained, escaped, honest about
// missing values, clear errors on a bad manifest.
#include <regex>

#include <gtest/gtest.h>

#include "citylod/core/io.h"
#include "citylod/scheduler/run_report.h"

#include "output_test_support.h"

namespace citylod::scheduler
{
namespace
{

using nlohmann::json;

json lod(const std::string& file, int vertices, int faces, double hausdorff)
{
    return {
        {"file", file},
        {"vertices", vertices},
        {"faces", faces},
        {"error", {{"mean", hausdorff / 10}, {"rms", hausdorff / 5}, {"hausdorff", hausdorff}}}};
}

json sample_manifest()
{
    json manifest;
    manifest["run_id"] = "3f2a";
    manifest["crs"] = {{"input", "EPSG:7415"}, {"epsg", 7415}};
    manifest["timing"] = {{"total_s", 12.5}, {"hash_s", 0.5}};
    manifest["buildings"] = json::array();
    manifest["buildings"].push_back({{"id", "b1"},
                                     {"status", "ok"},
                                     {"error", nullptr},
                                     {"input", {{"vertices", 5000}, {"faces", 10000}}},
                                     {"lods",
                                      {lod("buildings/b1_lod0.obj", 1000, 2000, 0.05),
                                       lod("buildings/b1_lod1.obj", 20, 36, 0.2)}},
                                     {"timing", {{"total_s", 1.25}, {"load_s", 0.25}}}});
    manifest["buildings"].push_back({{"id", "b2 <main> & \"co\""},
                                     {"status", "ok"},
                                     {"input", {{"faces", 4000}}},
                                     {"lods",
                                      {lod("buildings/b2_lod0.obj", 400, 800, 0.04),
                                       lod("buildings/b2_lod1.obj", 16, 28, 0.4)}}});
    manifest["buildings"].push_back({{"id", "b3"},
                                     {"status", "failed"},
                                     {"error", "segment: no face left"},
                                     {"lods", json::array()}});
    return manifest;
}

std::size_t occurrences(const std::string& text, const std::string& what)
{
    std::size_t count = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    {
        ++count;
    }
    return count;
}

TEST(RunReport, TableListsEveryBuildingAndTheSummaryAddsUp)
{
    Result<std::string> html = render_run_report(sample_manifest().dump());
    ASSERT_TRUE(html.ok()) << html.status.detail;
    // One body row per building, the failed one marked.
    const std::size_t body = html->find("<tbody>");
    const std::size_t end = html->find("</tbody>");
    ASSERT_LT(body, end);
    const std::string rows = html->substr(body, end - body);
    EXPECT_EQ(occurrences(rows, "<tr"), 3u);
    EXPECT_EQ(occurrences(rows, "<tr class=\"failed\">"), 1u);
    EXPECT_NE(html->find("data-v=\"b1\""), std::string::npos);
    EXPECT_NE(html->find("data-v=\"b3\""), std::string::npos);
    EXPECT_NE(html->find("segment: no face left"), std::string::npos);
    EXPECT_NE(html->find("3 (2 ok, 1 failed)"), std::string::npos);
    // faces in 14000 over faces out 36 + 28 = 64.
    EXPECT_NE(html->find(">14000<"), std::string::npos);
    EXPECT_NE(html->find(">64<"), std::string::npos);
    EXPECT_NE(html->find("218.8x"), std::string::npos);
    EXPECT_NE(html->find("<svg"), std::string::npos) << "histogram and error curves";
    EXPECT_NE(html->find("12.5"), std::string::npos) << "run wall time";
    EXPECT_NE(html->find("data-v=\"1.25\""), std::string::npos) << "total_s, not total_s + load_s";
    EXPECT_NE(html->find("<td>EPSG:7415</td>"), std::string::npos);
    const std::size_t null_at = html->find("null");
    EXPECT_EQ(null_at, std::string::npos)
        << "a null error is no message: " << html->substr(std::min(null_at, html->size()), 80);
}

TEST(RunReport, IsSelfContainedAndEscapesText)
{
    Result<std::string> html = render_run_report(sample_manifest().dump());
    ASSERT_TRUE(html.ok());
    EXPECT_EQ(html->find(" src="), std::string::npos);
    EXPECT_EQ(html->find("<link"), std::string::npos);
    EXPECT_EQ(html->find("href="), std::string::npos);
    // The only URL is the SVG namespace, which browsers never fetch.
    const std::regex url("https?://[^\" ]+");
    for (auto it = std::sregex_iterator(html->begin(), html->end(), url);
         it != std::sregex_iterator(); ++it)
    {
        EXPECT_EQ(it->str(), "http://www.w3.org/2000/svg");
    }
    EXPECT_EQ(html->find("<main>"), std::string::npos);
    EXPECT_NE(html->find("b2 &lt;main&gt; &amp; &quot;co&quot;"), std::string::npos);
}

TEST(RunReport, MissingValuesAreShownAsDashesNotInvented)
{
    json manifest;
    manifest["buildings"] = json::array(
        {{{"id", "only"}, {"status", "ok"}, {"lods", json::array({{{"vertices", 10}}})}}});
    Result<std::string> html = render_run_report(manifest.dump());
    ASSERT_TRUE(html.ok()) << html.status.detail;
    EXPECT_NE(html->find("no measured error"), std::string::npos);
    EXPECT_NE(html->find("&ndash;"), std::string::npos);
    EXPECT_EQ(html->find("nan"), std::string::npos);
    EXPECT_EQ(html->find("inf"), std::string::npos);
}

TEST(RunReport, BadManifestsAreNamedErrors)
{
    Result<std::string> html = render_run_report("{not json");
    EXPECT_EQ(html.status.code, Errc::parse_error);
    html = render_run_report(R"({"builds": []})");
    EXPECT_EQ(html.status.code, Errc::parse_error);
    EXPECT_NE(html.status.detail.find("/buildings"), std::string::npos) << html.status.detail;
    html = render_run_report(R"({"buildings": [1]})");
    EXPECT_NE(html.status.detail.find("/buildings/0"), std::string::npos) << html.status.detail;

    const auto dir = testing::temp_dir("report_bad");
    const Status status = write_run_report(dir / "report.html", "[]");
    EXPECT_EQ(status.code, Errc::parse_error);
    EXPECT_NE(status.detail.find("report.html"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir / "report.html"));
    testing::cleanup(dir);
}

TEST(RunReport, DrawsTopViewsFromTheLodFiles)
{
    const auto dir = testing::temp_dir("report_views");
    synth::BuildingSpec spec;
    spec.shape = synth::Shape::hip;
    spec.edge_length_m = 2.0;
    const synth::SyntheticBuilding house = synth::make_building(spec);
    std::filesystem::create_directories(dir / "buildings");
    ASSERT_TRUE(write_mesh(house.clean, dir / "buildings" / "b1_lod1.obj").ok());
    json manifest = sample_manifest();
    RunReportOptions options;
    options.manifest_dir = dir;
    ASSERT_TRUE(write_run_report(dir / "report.html", manifest.dump(), options).ok());
    const std::string html = testing::read_text(dir / "report.html");
    // b1's coarsest LOD exists and is drawn (its upward faces); b2's file is missing: a dash.
    EXPECT_GT(occurrences(html, "<polygon"), house.clean.n_faces() / 4);
    EXPECT_LE(occurrences(html, "<polygon"), house.clean.n_faces());
    EXPECT_NE(html.find("top view"), std::string::npos);
    testing::cleanup(dir);
}

// A city's page is written to its file in pieces (it is too big to build whole): the pieces make
// the bytes of the page rendered in memory, and a folder that cannot take the file leaves nothing.
TEST(RunReport, ALargeReportIsWrittenInPiecesWithTheSameBytes)
{
    const auto dir = testing::temp_dir("report_pieces");
    json manifest = sample_manifest();
    const json building = manifest["buildings"][0];
    constexpr std::size_t kBuildings = 1500;
    for (std::size_t i = manifest["buildings"].size(); i < kBuildings; ++i)
    {
        json copy = building;
        copy["id"] = "c" + std::to_string(i);
        manifest["buildings"].push_back(std::move(copy));
    }
    const std::string text = manifest.dump();
    Result<std::string> html = render_run_report(text);
    ASSERT_TRUE(html.ok()) << html.status.detail;
    const std::size_t body = html->find("<tbody>");
    const std::size_t end = html->find("</tbody>");
    ASSERT_LT(body, end);
    // Rows well past the writer's first 1 MiB piece: the file is made of more than one.
    EXPECT_GT(end, (std::size_t{1} << 20) + (std::size_t{64} << 10)) << end;
    EXPECT_EQ(occurrences(html->substr(body, end - body), "<tr"), kBuildings);

    ASSERT_TRUE(write_run_report(dir / "report.html", text).ok());
    EXPECT_EQ(testing::read_text(dir / "report.html"), *html);

    const Status missing = write_run_report(dir / "no_such_folder" / "report.html", text);
    EXPECT_EQ(missing.code, Errc::io_error);
    EXPECT_NE(missing.detail.find("no_such_folder"), std::string::npos) << missing.detail;
    EXPECT_FALSE(std::filesystem::exists(dir / "no_such_folder"));
    testing::cleanup(dir);
}

}  // namespace
}  // namespace citylod::scheduler
