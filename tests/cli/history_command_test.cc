// End-to-end tests of `covgame simulate --history FILE [--at T]` through the
// `covgame` executable: a delayed run continued from an earlier run's
// output agrees with the run straight through, summary.json records the
// history, and every bad history is a one-line error with exit code 2 that
// writes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using RunResult = covgame::testing::CliResult;
using covgame::testing::Lines;
using covgame::testing::ReadFile;

// The paper's 3-vs-3 case at gamma = 3 with both delays, cut short.
const char* const kScenario = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 3.0
delay = 0.5
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
delay = 0.3
[simulation]
t_end = 3.0
output_dt = 0.1
rtol = 1e-10
atol = 1e-10
)";

class HistoryCommandTest : public covgame::testing::CliScratchTest {
 protected:
  void SetUp() override {
    CliScratchTest::SetUp();
    scenario_ = Write("scenario.toml", kScenario);
  }

  std::string SimulateArgs(const std::string& dir, const std::string& args) const {
    return "simulate '" + scenario_.string() + "' --out '" + (scratch_ / dir).string() +
           "' -q --no-detect-cycles " + args;
  }

  // `covgame simulate SCENARIO --out DIR -q ARGS`, expected to succeed.
  fs::path Simulate(const std::string& dir, const std::string& args = "") const {
    const RunResult r = Run(SimulateArgs(dir, args));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return scratch_ / dir;
  }

  // `covgame simulate ... ARGS` fails with exit code 2, one line
  // "covgame: error: ..." holding `fragment`, and no output directory.
  void ExpectUserError(const std::string& args, const std::string& fragment) const {
    const fs::path out = scratch_ / "refused";
    const RunResult r = Run(SimulateArgs("refused", args));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("covgame: error: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(fragment), std::string::npos) << lines[0];
    EXPECT_FALSE(fs::exists(out)) << args;
  }

  fs::path scenario_;
};

json ReadJson(const fs::path& path) { return json::parse(ReadFile(path)); }

std::vector<double> FinalPositions(const json& summary) {
  std::vector<double> x;
  for (const char* team : {"agents", "adversaries"}) {
    for (const json& member : summary["final"][team]) {
      x.push_back(member["position"][0].get<double>());
      x.push_back(member["position"][1].get<double>());
    }
  }
  return x;
}

double MaxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double difference = 0.0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    difference = std::max(difference, std::abs(a[k] - b[k]));
  }
  return difference;
}

TEST_F(HistoryCommandTest, ContinuedRunAgreesWithTheRunStraightThrough) {
  // To 6 at once, against to 3 and then 3 more from the first run's
  // directory (its path.csv, points within the default path tolerance,
  // 1e-5 of the diameter, of the solution). Measured difference 3.6e-7
  // from the path; from trajectory.csv (samples 0.1 apart) 1.2e-5, within
  // the history's bound h^3 M3 / 12 + h^4 M4 / 384 = 2.7e-4 for M3 ~ 3.2,
  // M4 ~ 2.4 (delayed_game_test.cc), which the run does not amplify here.
  const fs::path straight = Simulate("straight", "--set simulation.t_end=6");
  const fs::path first = Simulate("first");
  const fs::path from_dir = Simulate("from_dir", "--history '" + first.string() + "'");
  const fs::path from_samples =
      Simulate("from_samples", "--history '" + (first / "trajectory.csv").string() + "'");
  const std::vector<double> expected = FinalPositions(ReadJson(straight / "summary.json"));
  const json summary = ReadJson(from_dir / "summary.json");
  EXPECT_LT(MaxDifference(FinalPositions(summary), expected), 1e-5);
  EXPECT_LT(MaxDifference(FinalPositions(ReadJson(from_samples / "summary.json")), expected),
            2.7e-4);
  // The record: the file read and its time at the new run's t = 0; the
  // start positions are the first run's final ones.
  const json& history = summary["scenario"]["simulation"]["history"];
  EXPECT_EQ(fs::path(history["file"].get<std::string>()).filename(), "path.csv");
  EXPECT_EQ(history["t0"].get<double>(), 3.0);
  const json first_summary = ReadJson(first / "summary.json");
  json first_final = json::array();
  for (const json& agent : first_summary["final"]["agents"])
    first_final.push_back(agent["position"]);
  EXPECT_EQ(summary["scenario"]["agents"]["positions"], first_final);
  // A run without a history records none.
  EXPECT_FALSE(ReadJson(straight / "summary.json")["scenario"]["simulation"].contains("history"));
}

TEST_F(HistoryCommandTest, AtPicksTheStartTime) {
  // --at 2: the new run starts at the file's t = 2; run for 1 more, it ends
  // where the first run was at 3 (measured 2.9e-6 apart).
  const fs::path first = Simulate("first");
  const fs::path later =
      Simulate("later", "--history '" + first.string() + "' --at 2 --set simulation.t_end=1");
  EXPECT_LT(MaxDifference(FinalPositions(ReadJson(later / "summary.json")),
                          FinalPositions(ReadJson(first / "summary.json"))),
            1e-5);
  EXPECT_EQ(ReadJson(later / "summary.json")["scenario"]["simulation"]["history"]["t0"], 2.0);
}

TEST_F(HistoryCommandTest, RunWithoutAPathGivesItsSamples) {
  // path_tolerance 0: path.csv has only its header, so the directory's
  // history is its trajectory.csv.
  const fs::path first = Simulate("first", "--set simulation.path_tolerance=0");
  const fs::path next = Simulate("next", "--history '" + first.string() + "'");
  const json history = ReadJson(next / "summary.json")["scenario"]["simulation"]["history"];
  EXPECT_EQ(fs::path(history["file"].get<std::string>()).filename(), "trajectory.csv");
}

TEST_F(HistoryCommandTest, WithoutDelaysOnlyTheStateIsUsedWithAWarning) {
  const fs::path first = Simulate("first");
  const RunResult r = Run(SimulateArgs(
      "ode", "--set agents.delay=0 --set adversaries.delay=0 --history '" + first.string() + "'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("covgame: warning: --history"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no delays"), std::string::npos) << r.err;
}

TEST_F(HistoryCommandTest, BadHistoriesAreOneLineErrors) {
  const fs::path first = Simulate("first");
  const std::string csv = (first / "trajectory.csv").string();
  // Does not reach back tau_max = 0.5 from --at 0.2.
  ExpectUserError("--history '" + csv + "' --at 0.2", "needs [t0 - 0.5, t0]");
  ExpectUserError("--history '" + csv + "' --at 7", "trajectory.csv: history: the samples cover");
  // Both start flags.
  ExpectUserError("--history '" + csv + "' --from-state '" + csv + "'",
                  "--history and --from-state");
  // A scenario with two adversaries.
  std::string two = kScenario;
  two.replace(two.find("[45.0, 33.0], "), std::string("[45.0, 33.0], ").size(), "");
  const fs::path two_scenario = Write("two.toml", two);
  const RunResult r = Run("simulate '" + two_scenario.string() + "' --out '" +
                          (scratch_ / "refused").string() + "' --history '" + csv + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("trajectory.csv has 3 agents and 3 adversaries; the scenario has 3 and 2"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(scratch_ / "refused"));
  // Rows edited: a NaN, a repeated time, a missing field.
  std::vector<std::string> lines = Lines(ReadFile(csv));
  const auto with_row = [&](const std::string& name, std::size_t row, const std::string& text) {
    std::vector<std::string> edited = lines;
    edited[row] = text;
    std::string joined;
    for (const std::string& line : edited) joined += line + "\n";
    return Write(name, joined).string();
  };
  std::string nan_row = lines[5];
  nan_row.replace(nan_row.rfind(','), std::string::npos, ",nan");
  ExpectUserError("--history '" + with_row("nan.csv", 5, nan_row) + "'",
                  "nan.csv: history: sample 5 (t = 0.4): a state value is not finite");
  ExpectUserError("--history '" + with_row("repeat.csv", 5, lines[4]) + "'",
                  "repeat.csv: history: sample 5 (t = 0.3): times must increase strictly");
  std::string short_row = lines[5];
  short_row.erase(short_row.rfind(','));
  ExpectUserError("--history '" + with_row("short.csv", 5, short_row) + "'",
                  "short.csv:6: 14 fields, header has 15");
  ExpectUserError("--history '" + (scratch_ / "missing").string() + "'", "missing");
}

}  // namespace
