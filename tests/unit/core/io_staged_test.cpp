// StagedFiles: the outputs of one command appear together or not at all.

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "citylod/core/io.h"

#include "io_test_util.h"

namespace citylod
{
namespace
{

Mesh staged_test_triangle()
{
    Mesh mesh;
    const auto a = mesh.add_vertex({0.0, 0.0, 0.0});
    const auto b = mesh.add_vertex({1.0, 0.0, 0.0});
    const auto c = mesh.add_vertex({0.0, 1.0, 0.0});
    mesh.add_face(a, b, c);
    return mesh;
}

TEST(StagedFiles, NothingAppearsBeforeCommitAndEverythingAfter)
{
    const io_test::ScratchDir dir;
    dir.write("b.json", "old");
    StagedFiles files;
    ASSERT_TRUE(files.write_mesh(staged_test_triangle(), dir / "a.obj").ok());
    ASSERT_TRUE(files.write(dir / "b.json", "new").ok());
    EXPECT_EQ(files.size(), 2U);
    EXPECT_FALSE(std::filesystem::exists(dir / "a.obj"));
    EXPECT_EQ(io_test::read_all(dir / "b.json"), "old");
    EXPECT_EQ(dir.entries().size(), 3U) << "two temporary files next to their destinations";

    ASSERT_TRUE(files.commit().ok());
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.obj", "b.json"}));
    EXPECT_EQ(io_test::read_all(dir / "b.json"), "new");
    const auto read = read_mesh(dir / "a.obj");
    ASSERT_TRUE(read.ok()) << read.status.detail;
    EXPECT_EQ(read->mesh.n_faces(), 1U);
}

TEST(StagedFiles, AFailedWriteRemovesEveryTemporaryAndTouchesNoDestination)
{
    const io_test::ScratchDir dir;
    dir.write("a.obj", "old");
    dir.write("file.txt", "not a folder");
    StagedFiles files;
    ASSERT_TRUE(files.write_mesh(staged_test_triangle(), dir / "a.obj").ok());
    const std::filesystem::path blocked = dir / "file.txt" / "report.json";
    const Status status = files.write(blocked, "{}");
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_EQ(status.detail.rfind(blocked.string() + ": ", 0), 0U) << status.detail;
    EXPECT_EQ(files.size(), 0U);
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.obj", "file.txt"}));
    EXPECT_EQ(io_test::read_all(dir / "a.obj"), "old");
}

TEST(StagedFiles, DestroyingAnUncommittedBatchLeavesNothing)
{
    const io_test::ScratchDir dir;
    {
        StagedFiles files;
        ASSERT_TRUE(files.write(dir / "a.json", "x").ok());
        ASSERT_TRUE(files.write(dir / "b.json", "y").ok());
    }
    EXPECT_TRUE(dir.entries().empty());
}

TEST(StagedFiles, AFolderInTheWayFailsTheCommitBeforeAnyRename)
{
    const io_test::ScratchDir dir;
    std::filesystem::create_directory(dir / "taken.obj");
    StagedFiles files;
    ASSERT_TRUE(files.write(dir / "first.json", "x").ok());
    ASSERT_TRUE(files.write_mesh(staged_test_triangle(), dir / "taken.obj").ok());
    const Status status = files.commit();
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_EQ(status.detail.rfind((dir / "taken.obj").string() + ": ", 0), 0U) << status.detail;
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"taken.obj"});
    EXPECT_TRUE(std::filesystem::is_empty(dir / "taken.obj"));
}

TEST(StagedFiles, TheSameDestinationTwiceIsAnError)
{
    const io_test::ScratchDir dir;
    StagedFiles files;
    ASSERT_TRUE(files.write(dir / "out.obj", "x").ok());
    const Status status = files.write(dir.path() / "." / "out.obj", "y");
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_NE(status.detail.find("written twice"), std::string::npos) << status.detail;
    EXPECT_TRUE(dir.entries().empty());
}

TEST(StagedFiles, AMeshWithBadOptionsDiscardsTheBatch)
{
    const io_test::ScratchDir dir;
    StagedFiles files;
    ASSERT_TRUE(files.write(dir / "a.json", "x").ok());
    const std::vector<std::int32_t> region(5, 0);  // the mesh has one face
    const Status status =
        files.write_mesh(staged_test_triangle(), dir / "m.ply", {.face_region = region});
    EXPECT_EQ(status.code, Errc::bad_params);
    EXPECT_TRUE(dir.entries().empty());
}

TEST(StagedFiles, ARenameFailingHalfWayPutsBackWhatWasRenamedBeforeIt)
{
    const io_test::ScratchDir dir;
    dir.write("a.json", "old a");
    std::filesystem::create_directory(dir / "sub");
    StagedFiles files;
    ASSERT_TRUE(files.write(dir / "a.json", "new a").ok());
    ASSERT_TRUE(files.write(dir / "c.json", "new c").ok());
    ASSERT_TRUE(files.write(dir / "sub" / "b.json", "new b").ok());
    // The last file's temporary goes away with its folder: its rename fails after the others'.
    std::filesystem::remove_all(dir / "sub");
    const Status status = files.commit();
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_EQ(status.detail.rfind((dir / "sub" / "b.json").string() + ": ", 0), 0U)
        << status.detail;
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.json"})
        << "c.json is gone again, and no temporary or kept copy is left";
    EXPECT_EQ(io_test::read_all(dir / "a.json"), "old a");
}

TEST(StagedFiles, ACommitLeavesNoKeptCopyOfTheFilesItReplaced)
{
    const io_test::ScratchDir dir;
    dir.write("a.json", "old a");
    StagedFiles files;
    ASSERT_TRUE(files.write(dir / "a.json", "new a").ok());
    ASSERT_TRUE(files.commit().ok());
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.json"});
    EXPECT_EQ(io_test::read_all(dir / "a.json"), "new a");
}

TEST(StagedFiles, FoldersMadeForAnUncommittedBatchGoWithIt)
{
    const io_test::ScratchDir dir;
    std::filesystem::create_directory(dir / "existing");
    {
        StagedFiles files;
        ASSERT_TRUE(files.create_folders(dir / "out" / "buildings").ok());
        ASSERT_TRUE(files.create_folders(dir / "existing" / "remainders").ok());
        EXPECT_TRUE(std::filesystem::is_directory(dir / "out" / "buildings"));
        ASSERT_TRUE(files.write(dir / "out" / "buildings" / "a.obj", "x").ok());
    }
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"existing"})
        << "the batch's own folders are removed, a folder that was there stays";
    EXPECT_TRUE(std::filesystem::is_empty(dir / "existing"));
}

TEST(StagedFiles, ACommittedBatchKeepsItsFoldersAndAFolderInUseIsNeverRemoved)
{
    const io_test::ScratchDir dir;
    {
        StagedFiles files;
        ASSERT_TRUE(files.create_folders(dir / "out" / "buildings").ok());
        ASSERT_TRUE(files.write(dir / "out" / "buildings" / "a.obj", "x").ok());
        ASSERT_TRUE(files.commit().ok());
    }
    EXPECT_EQ(io_test::read_all(dir / "out" / "buildings" / "a.obj"), "x");
    {
        StagedFiles files;
        ASSERT_TRUE(files.create_folders(dir / "other").ok());
        dir.write("other/someone-elses.txt", "y");  // written while the batch was open
    }
    EXPECT_EQ(io_test::read_all(dir / "other" / "someone-elses.txt"), "y");
}

TEST(StagedFiles, AFolderThatCannotBeMadeNamesItself)
{
    const io_test::ScratchDir dir;
    dir.write("file.txt", "not a folder");
    StagedFiles files;
    const std::filesystem::path blocked = dir / "file.txt" / "buildings";
    const Status status = files.create_folders(blocked);
    EXPECT_EQ(status.code, Errc::io_error);
    EXPECT_EQ(status.detail.rfind(blocked.string() + ": ", 0), 0U) << status.detail;
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"file.txt"});
}

}  // namespace
}  // namespace citylod
