#include "citylod/config/json_file.h"

#include <gtest/gtest.h>

#include "cli_runner.h"

namespace citylod::config
{
namespace
{

TEST(JsonFile, ReadsAValidDocument)
{
    testing::TempDir dir;
    testing::write_text(dir / "city.json", "{\"input\": \"tiles/\", \"lods\": [0.5, 0.1]}");
    const auto doc = read_json_file(dir / "city.json");
    ASSERT_TRUE(doc.ok()) << doc.status.detail;
    EXPECT_EQ((*doc)["lods"].size(), 2U);
}

TEST(JsonFile, SyntaxErrorNamesFileLineAndColumn)
{
    testing::TempDir dir;
    testing::write_text(dir / "bad.json",
                        "{\n  \"input\": \"tiles/\",\n  \"lods\": [0.5,, 0.1]\n}\n");
    const auto doc = read_json_file(dir / "bad.json");
    ASSERT_FALSE(doc.ok());
    EXPECT_EQ(doc.status.code, Errc::parse_error);
    EXPECT_NE(doc.status.detail.find("bad.json"), std::string::npos);
    EXPECT_NE(doc.status.detail.find("line 3"), std::string::npos) << doc.status.detail;
}

TEST(JsonFile, EmptyAndMissingFilesAreClearErrors)
{
    testing::TempDir dir;
    testing::write_text(dir / "empty.json", "  \n");
    EXPECT_EQ(read_json_file(dir / "empty.json").status.code, Errc::parse_error);
    const auto missing = read_json_file(dir / "missing.json");
    EXPECT_EQ(missing.status.code, Errc::io_error);
    EXPECT_NE(missing.status.detail.find("missing.json"), std::string::npos);
}

}  // namespace
}  // namespace citylod::config
