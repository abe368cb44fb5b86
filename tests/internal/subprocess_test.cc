// External programs and scratch files (internal/subprocess.h,
// internal/scratch_files.h).
#include "internal/subprocess.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "internal/scratch_files.h"

namespace covgame::internal {
namespace {

namespace fs = std::filesystem;

TEST(SubprocessTest, RunsInTheDirectoryAndCapturesOutputAndExitCode) {
  const fs::path sh = FindProgram("sh");
  ASSERT_FALSE(sh.empty());
  TemporaryDirectory dir("covgame-subprocess-test-");
  std::vector<std::string> lines;
  const ProcessResult result = RunProcess({sh.string(), "-c", "pwd; echo oops >&2; exit 3"},
                                          dir.path(),
                                          [&](const std::string& line) { lines.push_back(line); });
  EXPECT_EQ(result.exit_code, 3);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(fs::canonical(lines[0]), fs::canonical(dir.path()));
  EXPECT_EQ(lines[1], "oops");
  EXPECT_EQ(result.output, lines[0] + "\noops\n");
}

TEST(SubprocessTest, AProgramThatCannotRunExitsWith127) {
  EXPECT_EQ(RunProcess({"/nonexistent-covgame-program"}, fs::current_path()).exit_code, 127);
  EXPECT_TRUE(FindProgram("nonexistent-covgame-program").empty());
  EXPECT_TRUE(FindProgram("/nonexistent-covgame-program").empty());
}

TEST(SubprocessTest, OutputTailJoinsTheLastNonEmptyLines) {
  EXPECT_EQ(OutputTail("a\n\nb\nc\nd\ne\n"), "b | c | d | e");
  EXPECT_EQ(OutputTail("only", 2), "only");
  EXPECT_EQ(OutputTail(""), "");
}

TEST(ScratchFilesTest, TemporaryDirectoryIsRemovedWithItsContents) {
  fs::path path;
  {
    TemporaryDirectory dir("covgame-scratch-test-");
    path = dir.path();
    ASSERT_TRUE(fs::is_directory(path));
    WriteTextFile(path / "file.txt", "text");
    EXPECT_TRUE(fs::exists(path / "file.txt"));
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(ScratchFilesTest, TemporarySiblingIsHiddenNextToTheTarget) {
  const fs::path sibling = TemporarySibling(fs::path("out") / "movie.mp4");
  EXPECT_EQ(sibling.parent_path(), fs::path("out"));
  EXPECT_EQ(sibling.filename().string(), ".movie.mp4.tmp" + std::to_string(getpid()));
  EXPECT_THROW(WriteTextFile("/nonexistent-covgame-dir/file", "x"), std::runtime_error);
}

}  // namespace
}  // namespace covgame::internal
