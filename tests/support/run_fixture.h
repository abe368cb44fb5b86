// Shared by the tests of run directories and of the figures drawn from them
// (tests/io, tests/render, tests/cli): a scratch directory, a short
// simulation of the paper's 3v3 scenario written with the real writer
// (WriteSimulationOutputs), so every reader is tested against the format
// `covgame simulate` produces, and small file and process helpers.
//
// gnuplot, ffmpeg and ffprobe are required by the figure tests
// (scripts/setup.sh installs them): a test that needs a missing one fails
// with a message saying what to install (Installed); nothing is skipped.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "covgame/common/threads.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "internal/subprocess.h"

namespace covgame::testing {

namespace fs = std::filesystem;

// The paper's 3v3 bifurcation setup (Section 5), gamma = 1, cut short:
// t = 0, 0.5, ..., 30 (61 samples).
inline constexpr const char* kShortScenario = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 1.0
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
[simulation]
t_end = 30.0
output_dt = 0.5
)";

// A fresh directory under the temp dir, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "covgame-test-XXXXXX").string();
    EXPECT_NE(mkdtemp(pattern.data()), nullptr);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Simulates `scenario_text` and writes DIR/trajectory.csv and DIR/summary.json.
inline void WriteRunDir(const fs::path& dir, const char* scenario_text = kShortScenario) {
  const Scenario scenario = ParseScenario(scenario_text, "run_fixture.toml");
  const SimulationResult result = Simulate(scenario.params, scenario.initial, scenario.simulation);
  ASSERT_NE(result.status, SimulationStatus::kFailed) << result.reason;
  const GameEvaluation final_evaluation = EvaluateGame(scenario.params, result.final_state);
  WriteSimulationOutputs(dir.string(), scenario, result, &final_evaluation);
}

// A run directory of kShortScenario shared by the tests of one executable:
// simulated once, removed at exit.
inline const fs::path& SharedRunDir() {
  static const ScratchDir dir;
  static const fs::path run = [] {
    const fs::path path = dir.path() / "run";
    WriteRunDir(path);
    return path;
  }();
  return run;
}

inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Width and height from the IHDR chunk of a PNG file ({-1, -1} if none).
inline std::array<int, 2> PngSize(const fs::path& path) {
  const std::string bytes = ReadFile(path);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return {-1, -1};
  }
  auto be32 = [&](size_t at) {
    return (static_cast<int>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<int>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<int>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<int>(static_cast<unsigned char>(bytes[at + 3]));
  };
  return {be32(16), be32(20)};
}

// Fails the calling test (ASSERT-style, via the returned result) when a
// program the figures need is not on PATH.
inline ::testing::AssertionResult Installed(const char* program, const char* debian_package) {
  if (!internal::FindProgram(program).empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << program << " not found on PATH: run scripts/setup.sh or `apt-get install "
         << debian_package << "`";
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs `command` through the shell, with stderr merged into stdout.
inline CommandResult RunShell(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// The lines of `text`, without their line ends.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `covgame ARGS` through the shell (ARGS must be shell-safe), with
// stdout and stderr captured apart through two files in `scratch`, which
// are removed again.
inline CliResult RunCli(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt";
  const fs::path err = scratch / "stderr.txt";
  const std::string command = std::string("'") + COVGAME_CLI_PATH + "' " + args + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFile(out);
  result.err = ReadFile(err);
  fs::remove(out);
  fs::remove(err);
  return result;
}

// A fixture for tests of the covgame command: scratch_, an empty directory
// named after the test (created before it, removed afterwards), Run to call
// the command there, and Write to put a file into it.
class CliScratchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = fs::temp_directory_path() / ("covgame_cli_" + std::string(info->test_suite_name()) +
                                            "_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  // Runs `covgame ARGS` through the shell; ARGS must be shell-safe.
  CliResult Run(const std::string& args) const { return RunCli(args, scratch_); }

  fs::path Write(const std::string& name, const std::string& text) const {
    const fs::path path = scratch_ / name;
    std::ofstream(path) << text;
    return path;
  }

  fs::path scratch_;
};

// `path` in single quotes, for a shell command line.
inline std::string Quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// A fixture whose test gets dir_, a scratch directory named after the test
// (created by the code under test, removed afterwards); it also restores the
// default thread count that the test may change.
class NamedScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("covgame_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    SetThreadCount(0);
  }
  fs::path dir_;
};

// The pixels of a PNG as rows of RGB bytes, decoded by ffmpeg (which the
// animation tests need anyway); empty when ffmpeg fails.
struct RgbImage {
  int width = 0, height = 0;
  std::string rgb;  // width * height * 3 bytes, top row first
  std::array<int, 3> At(int x, int y) const {
    const size_t at = (static_cast<size_t>(y) * static_cast<size_t>(width) + x) * 3;
    return {static_cast<unsigned char>(rgb[at]),
            static_cast<unsigned char>(rgb[at + 1]),
            static_cast<unsigned char>(rgb[at + 2])};
  }
};

inline RgbImage ReadRgb(const fs::path& png, const fs::path& scratch) {
  RgbImage image;
  const std::array<int, 2> size = PngSize(png);
  const fs::path raw = scratch / "pixels.rgb";
  const testing::CommandResult decoded = RunShell("ffmpeg -v error -y -i " + Quoted(png) +
                                                  " -f rawvideo -pix_fmt rgb24 " + Quoted(raw));
  if (decoded.exit_code != 0) return image;
  image.rgb = ReadFile(raw);
  if (image.rgb.size() != static_cast<size_t>(size[0]) * static_cast<size_t>(size[1]) * 3u)
    return RgbImage{};
  image.width = size[0];
  image.height = size[1];
  return image;
}

}  // namespace covgame::testing
