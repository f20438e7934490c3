// The same tiled export gives the same bytes whatever order its tiles are found or listed in.
// (1 vs 2 threads: RunCli.ConfigFileAndFlagsGiveTheSameRunForAnyThreadCount and the scheduler's
// unit tests.)

#include <algorithm>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_cities.h"
#include "cli_runner.h"
#include "output_tree.h"

namespace citylod
{
namespace
{

using testing::output_files;
using testing::quoted;
using testing::run_command;
using testing::TempDir;

using testing::kSampleCity;

std::vector<std::string> tile_folders(const std::filesystem::path& city)
{
    std::vector<std::string> tiles;
    for (const auto& item : std::filesystem::directory_iterator(city))
    {
        if (item.is_directory())
        {
            tiles.push_back(item.path().filename().string());
        }
    }
    return tiles;
}

// A copy of the sample export whose tile folders are created in \p order. On tmpfs a folder lists
// its entries by creation, so the copies list their tiles in different orders.
void copy_city(const std::filesystem::path& to, const std::vector<std::string>& order)
{
    std::filesystem::create_directories(to);
    for (const auto& item : std::filesystem::directory_iterator(kSampleCity))
    {
        if (!item.is_directory())
        {
            std::filesystem::copy(item.path(), to / item.path().filename());
        }
    }
    for (const std::string& tile : order)
    {
        std::filesystem::copy(kSampleCity / tile, to / tile,
                              std::filesystem::copy_options::recursive);
    }
}

std::string run_city(const std::filesystem::path& city, const std::filesystem::path& out,
                     const std::string& extra, const TempDir& scratch)
{
    const auto result = run_command("run --input " + quoted(city) + " --footprints " +
                                        quoted(city / "footprints.gpkg") + " --out " + quoted(out) +
                                        " --lods 0.3,auto --threads 2" + " --progress none" + extra,
                                    scratch);
    return result.exit_code == 0 ? std::string()
                                 : result.err + " (exit " + std::to_string(result.exit_code) + ")";
}

TEST(TileOrder, TilesFoundInAnotherOrderGiveTheSameBytes)
{
    if (!std::filesystem::exists(kSampleCity / "footprints.gpkg"))
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    // /dev/shm is tmpfs, where the listing order follows the creation order (ext4 lists by hash).
    std::error_code error;
    const bool tmpfs = std::filesystem::is_directory("/dev/shm", error);
    const std::filesystem::path inputs =
        tmpfs ? std::filesystem::path("/dev/shm") / dir.path().filename() : dir / "inputs";
    struct Cleanup
    {
        std::filesystem::path path;
        ~Cleanup()
        {
            std::error_code ignored;
            std::filesystem::remove_all(path, ignored);
        }
    } cleanup{inputs};

    std::vector<std::string> order = tile_folders(kSampleCity);
    ASSERT_GE(order.size(), 3U);
    std::sort(order.begin(), order.end());
    copy_city(inputs / "a/city", order);
    std::reverse(order.begin(), order.end());
    copy_city(inputs / "b/city", order);
    if (tile_folders(inputs / "a/city") == tile_folders(inputs / "b/city"))
    {
        GTEST_SKIP() << "this file system lists both copies' tiles in the same order";
    }
    ASSERT_EQ(run_city(inputs / "a/city", dir / "a", "", dir), "");
    ASSERT_EQ(run_city(inputs / "b/city", dir / "b", "", dir), "");
    const auto a = output_files(dir / "a");
    ASSERT_GT(a.size(), order.size());
    EXPECT_EQ(testing::differing_files(a, output_files(dir / "b")), "");
}

// A tile selection is a set: the order it is written in changes nothing.
TEST(TileOrder, ShuffledTileSelectionGivesTheSameBytes)
{
    if (!std::filesystem::exists(kSampleCity / "footprints.gpkg"))
    {
        GTEST_SKIP() << "no sample city in data/sample/city";
    }
    TempDir dir;
    std::vector<std::string> tiles = tile_folders(kSampleCity);
    std::sort(tiles.begin(), tiles.end());
    tiles.pop_back();  // a real selection, not the whole city
    std::vector<std::string> shuffled = tiles;
    std::mt19937 random(5);
    while (shuffled == tiles)
    {
        std::shuffle(shuffled.begin(), shuffled.end(), random);
    }
    const auto list = [](const std::vector<std::string>& names)
    {
        std::string text;
        for (const std::string& name : names)
        {
            text += (text.empty() ? "" : ",") + name;
        }
        return " --tiles " + text;
    };
    ASSERT_EQ(run_city(kSampleCity, dir / "sorted", list(tiles), dir), "");
    ASSERT_EQ(run_city(kSampleCity, dir / "shuffled", list(shuffled), dir), "");
    const auto sorted = output_files(dir / "sorted");
    ASSERT_GT(sorted.size(), tiles.size());
    EXPECT_EQ(testing::differing_files(sorted, output_files(dir / "shuffled")), "");
}

}  // namespace
}  // namespace citylod
