// Tests of the atomic set writer (io/atomic_write.h) under injected faults:
// a rename that fails with EIO, a process killed between two renames, a
// SIGINT arriving during the write, and leftovers of killed writers. In each
// case a reader sees the previous set or the new one, whole.
#include "covgame/io/atomic_write.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/atomic_write_hooks.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

using FileSet = std::vector<std::pair<std::string, std::string>>;

// The three files of a run directory.
const FileSet kOld = {{"trajectory.csv", "old trajectory\n"},
                      {"path.csv", "old path\n"},
                      {"summary.json", "{\"old\": 1}\n"}};
const FileSet kNew = {{"trajectory.csv", "new trajectory\n"},
                      {"path.csv", "new path\n"},
                      {"summary.json", "{\"new\": 2}\n"}};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

// Whether `dir` holds exactly the files of `set`, with their contents.
::testing::AssertionResult HoldsExactly(const fs::path& dir, const FileSet& set) {
  std::set<std::string> expected;
  for (const auto& [name, contents] : set) {
    expected.insert(name);
    if (ReadFile(dir / name) != contents) {
      return ::testing::AssertionFailure() << name << " holds '" << ReadFile(dir / name) << "'";
    }
  }
  const std::set<std::string> listing = Listing(dir);
  if (listing != expected) {
    std::string names;
    for (const std::string& name : listing) names += name + " ";
    return ::testing::AssertionFailure() << "directory holds " << names;
  }
  return ::testing::AssertionSuccess();
}

class AtomicWriteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("covgame_atomic_write_test_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    WriteFilesAtomically(dir_.string(), kOld);
  }
  void TearDown() override {
    internal::SetRenameFunctionForTesting(nullptr);
    fs::remove_all(dir_);
  }

  // Runs WriteFilesAtomically(dir_, kNew) in a child process whose rename
  // number `call` (1-based) first runs `before`; returns the wait status.
  int WriteInChild(int call, void (*before)()) const {
    const pid_t child = fork();
    if (child == 0) {
      int calls = 0;
      internal::SetRenameFunctionForTesting([&](const char* from, const char* to) {
        if (++calls == call) before();
        return ::rename(from, to);
      });
      try {
        WriteFilesAtomically(dir_.string(), kNew);
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    return status;
  }

  fs::path dir_;
};

TEST_F(AtomicWriteTest, FailedRenameRestoresThePreviousSet) {
  for (int failing = 1; failing <= static_cast<int>(kNew.size()); ++failing) {
    SCOPED_TRACE(failing);
    int calls = 0;
    internal::SetRenameFunctionForTesting([&](const char* from, const char* to) {
      if (++calls == failing) {
        errno = EIO;
        return -1;
      }
      return ::rename(from, to);
    });
    EXPECT_THROW(WriteFilesAtomically(dir_.string(), kNew), OutputError);
    // Before the rollback, an EIO on the second rename left the new
    // trajectory beside the old summary (or deleted the old trajectory).
    EXPECT_TRUE(HoldsExactly(dir_, kOld));
  }
}

TEST_F(AtomicWriteTest, KillBetweenRenamesLosesNothing) {
  for (int killed_at = 1; killed_at <= static_cast<int>(kNew.size()); ++killed_at) {
    SCOPED_TRACE(killed_at);
    const int status = WriteInChild(killed_at, [] { ::kill(::getpid(), SIGKILL); });
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    // The killed writer leaves a journal; the reader's recovery puts the
    // previous pair back.
    RecoverInterruptedWrites(dir_.string());
    EXPECT_TRUE(HoldsExactly(dir_, kOld));
  }
  // And the next write goes through.
  WriteFilesAtomically(dir_.string(), kNew);
  EXPECT_TRUE(HoldsExactly(dir_, kNew));
}

TEST_F(AtomicWriteTest, SigintDuringTheWriteIsDeliveredAfterIt) {
  const int status = WriteInChild(1, [] { ::raise(SIGINT); });
  // The child still dies of the SIGINT (default disposition), but only after
  // the whole new set is in place.
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_TRUE(HoldsExactly(dir_, kNew));
}

TEST_F(AtomicWriteTest, LeftoversOfDeadWritersAreRemoved) {
  // A pid that is certainly dead: a child that has been reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child);
  std::ofstream(dir_ / (".trajectory.csv." + dead + ".covgame-tmp")) << "partial";
  std::ofstream(dir_ / (".plot.png." + dead + ".covgame-tmp")) << "partial";
  std::ofstream(dir_ / (".summary.json." + dead + ".covgame-old")) << "old";
  // One of a live writer (the test's parent process) stays.
  const std::string live = ".x." + std::to_string(getppid()) + ".covgame-tmp";
  std::ofstream(dir_ / live) << "in progress";
  WriteFilesAtomically(dir_.string(), kNew);
  FileSet expected = kNew;
  expected.emplace_back(live, "in progress");
  EXPECT_TRUE(HoldsExactly(dir_, expected));
}

TEST_F(AtomicWriteTest, CheckOutputDirectoryCreatesNothing) {
  const fs::path file = dir_ / "summary.json";
  EXPECT_THROW(CheckOutputDirectory((file / "sub").string()), OutputError);
  EXPECT_NO_THROW(CheckOutputDirectory((dir_ / "new" / "deeper").string()));
  EXPECT_FALSE(fs::exists(dir_ / "new"));
}

}  // namespace
}  // namespace covgame
