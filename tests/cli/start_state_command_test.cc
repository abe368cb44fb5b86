// End-to-end tests of start states, per-member gains, speed limits and the
// importance density through the `covgame` executable: simulate and analyze
// with --from-state FILE [--at T] (summary.json, trajectory.csv, state
// JSON), --set agents.positions, random positions that replay exactly, and
// the one-line errors of every bad file, row and shape.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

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

// The paper's 3-vs-3 case at gamma = 3, cut short.
const char* const kScenario = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 3.0
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
[simulation]
t_end = 6.0
output_dt = 0.5
)";

class StartStateTest : public covgame::testing::CliScratchTest {
 protected:
  void SetUp() override {
    CliScratchTest::SetUp();
    scenario_ = Write("scenario.toml", kScenario);
  }

  // `covgame simulate SCENARIO --out DIR ARGS -q`, expected to succeed.
  fs::path Simulate(const std::string& dir, const std::string& args = "") const {
    const fs::path out = scratch_ / dir;
    const RunResult r =
        Run("simulate '" + scenario_.string() + "' --out '" + out.string() + "' -q " + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  // Fails with exit code 2 and one line "covgame: error: ..." holding `fragment`.
  void ExpectUserError(const std::string& args, const std::string& fragment) const {
    const RunResult r = Run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    const std::vector<std::string> lines = Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("covgame: error: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(fragment), std::string::npos) << lines[0];
  }

  fs::path scenario_;
};

json ReadJson(const fs::path& path) { return json::parse(ReadFile(path)); }

// The CSV rows of trajectory.csv after the header, as lists of fields.
std::vector<std::vector<std::string>> Rows(const fs::path& csv) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string> lines = Lines(ReadFile(csv));
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::vector<std::string> fields;
    std::istringstream in(lines[k]);
    for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// The state columns (after t, H, lyapunov_ratio) of a row.
std::vector<std::string> StateOf(const std::vector<std::string>& row) {
  return std::vector<std::string>(row.begin() + 3, row.end());
}

TEST_F(StartStateTest, SimulateContinuesFromASummaryAndFromATrajectoryRow) {
  const fs::path first = Simulate("first");
  const auto rows = Rows(first / "trajectory.csv");
  ASSERT_GE(rows.size(), 10u);

  // From summary.json: its final state, which is the last row.
  const fs::path from_summary =
      Simulate("second", "--from-state '" + (first / "summary.json").string() + "'");
  const auto second = Rows(from_summary / "trajectory.csv");
  EXPECT_EQ(StateOf(second.front()), StateOf(rows.back()));
  // The start is recorded as the scenario's initial positions (replayable).
  const json summary = ReadJson(from_summary / "summary.json");
  const json final_agents = ReadJson(first / "summary.json")["final"]["agents"];
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(summary["scenario"]["agents"]["positions"][i], final_agents[i]["position"]);
  }

  // From trajectory.csv: the last row, or the row at --at.
  const fs::path csv = first / "trajectory.csv";
  EXPECT_EQ(
      StateOf(Rows(Simulate("third", "--from-state '" + csv.string() + "'") / "trajectory.csv")
                  .front()),
      StateOf(rows.back()));
  const auto at =
      Rows(Simulate("fourth", "--from-state '" + csv.string() + "' --at 2.5") / "trajectory.csv");
  EXPECT_EQ(StateOf(at.front()), StateOf(rows[5]));  // t = 2.5

  // A state JSON.
  const fs::path state =
      Write("state.json",
            R"({"p": [[30, 20], [50, 40], [60, 15]], "s": [[90, 30], [40, 40], [70, 80]]})");
  const auto from_json =
      Rows(Simulate("fifth", "--from-state '" + state.string() + "'") / "trajectory.csv");
  EXPECT_EQ(from_json.front()[3], "30");
  EXPECT_EQ(from_json.front()[9], "90");
}

TEST_F(StartStateTest, BadStartStatesAreOneLineErrors) {
  const fs::path first = Simulate("first");
  const std::string sim =
      "simulate '" + scenario_.string() + "' --out '" + (scratch_ / "never").string() + "' -q ";
  const std::string csv = (first / "trajectory.csv").string();
  ExpectUserError(sim + "--from-state '" + csv + "' --at 2.25",
                  "no row at t = 2.25 (rows from t = 0 to 6; the nearest is t = 2");
  ExpectUserError(sim + "--at 1", "--at: selects a row of --from-state FILE");
  ExpectUserError(sim + "--from-state '" + (first / "summary.json").string() + "' --at 1",
                  "--at selects a row of a trajectory.csv");
  ExpectUserError(sim + "--from-state '" + (scratch_ / "missing.json").string() + "'",
                  "cannot open the file");
  const fs::path two = Write("two.json", R"({"p": [[30, 20], [50, 40]], "s": [[90, 30]]})");
  ExpectUserError(sim + "--from-state '" + two.string() + "'",
                  "has 2 agents and 1 adversaries; the scenario has 3 and 3");
  const fs::path outside =
      Write("outside.json",
            R"({"p": [[30, 20], [50, 40], [160, 15]], "s": [[90, 30], [40, 40], [70, 80]]})");
  ExpectUserError(sim + "--from-state '" + outside.string() + "'",
                  "the game is not defined at this state");
  const fs::path garbage = Write("garbage.json", "{not json");
  ExpectUserError(sim + "--from-state '" + garbage.string() + "'", "not valid JSON");
  const fs::path bad_csv = Write("bad.csv", "t,H,lyapunov_ratio,p1x\n0,1,2,3\n");
  ExpectUserError(sim + "--from-state '" + bad_csv.string() + "'", "header must be");
  const fs::path short_row =
      Write("short.csv", "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y\n0,1,0,1,1,2,2\n0.5,1,0,1,1\n");
  ExpectUserError(sim + "--from-state '" + short_row.string() + "'", "short.csv:3: 5 fields");
  EXPECT_FALSE(fs::exists(scratch_ / "never"));
}

TEST_F(StartStateTest, AnalyzeStartsNewtonFromATrajectoryRow) {
  const fs::path first = Simulate("first");
  const std::string csv = (first / "trajectory.csv").string();
  const RunResult r =
      Run("analyze '" + scenario_.string() + "' --out '" + (scratch_ / "analysis").string() +
          "' --gamma-points 4 --from-state '" + csv + "' --at 6");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("newton:      converged"), std::string::npos) << r.out;
  ExpectUserError("analyze '" + scenario_.string() + "' --out '" + (scratch_ / "never").string() +
                      "' --from-state '" + csv + "' --at 99",
                  "no row at t = 99");
}

// Random positions (count + seed) are written to summary.json's scenario,
// and giving those positions back with --set replays the run exactly.
TEST_F(StartStateTest, RandomPositionsReplayExactly) {
  std::string text = kScenario;
  const std::string from = "positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]";
  text.replace(text.find(from), from.size(), "count = 5\nseed = 11");
  scenario_ = Write("random.toml", text);
  const fs::path first = Simulate("first");
  const json positions = ReadJson(first / "summary.json")["scenario"]["agents"]["positions"];
  ASSERT_EQ(positions.size(), 5u);
  const fs::path replay = Simulate("replay", "--set 'agents.positions=" + positions.dump() + "'");
  EXPECT_EQ(ReadFile(first / "trajectory.csv"), ReadFile(replay / "trajectory.csv"));
  // The recorded positions are the run's first row (shortest round-trip text).
  const auto row = Rows(first / "trajectory.csv").front();
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(std::stod(row[3 + 2 * i]), positions[i][0].get<double>()) << i;
    EXPECT_EQ(std::stod(row[4 + 2 * i]), positions[i][1].get<double>()) << i;
  }
}

TEST_F(StartStateTest, AnalyzeNamesGainsAndSpeedLimit) {
  const RunResult r =
      Run("analyze '" + scenario_.string() + "' --out '" + (scratch_ / "analysis").string() +
          "' --gamma-points 4 --set 'agents.gain=[3, 2, 4]' --set agents.max_speed=0.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("gains:       per member; gamma = k_p / k_s is the common factor"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("speed limit: the speed limit is inactive at an equilibrium"),
            std::string::npos)
      << r.out;
  const json analysis = ReadJson(scratch_ / "analysis" / "analysis.json");
  EXPECT_EQ(analysis["gains"]["agents"], json::parse("[3.0, 2.0, 4.0]"));
  EXPECT_EQ(analysis["speed_limit"]["agents"], 0.5);
  EXPECT_TRUE(analysis["speed_limit"]["adversaries"].is_null());
  // and the run directory of its pre-simulation replays those gains.
  const json summary = ReadJson(scratch_ / "analysis" / "summary.json");
  EXPECT_EQ(summary["scenario"]["agents"]["gain"], json::parse("[3.0, 2.0, 4.0]"));
  EXPECT_EQ(summary["scenario"]["agents"]["max_speed"], 0.5);
}

// With full covariances the state files describe their game: summary.json's
// "final" and analysis.json's "equilibrium" list each Sigma_j, --from-state
// takes them back in that game, and refuses them in another with one line
// naming the file and the adversary.
TEST_F(StartStateTest, StatesWithCovariancesStartOnlyTheirOwnGame) {
  std::string text = kScenario;
  const std::string from = "sigma = 20.0";
  text.replace(text.find(from),
               from.size(),
               "covariance = [[[1600, 0], [0, 100]], [[475, 649.519052838329], "
               "[649.519052838329, 1225]], [[400, 0], [0, 400]]]");
  scenario_ = Write("anisotropic.toml", text);
  const fs::path first = Simulate("first");
  const json expected = json::parse("[[475.0, 649.519052838329], [649.519052838329, 1225.0]]");
  EXPECT_EQ(ReadJson(first / "summary.json")["final"]["adversaries"][1]["covariance"], expected);
  const fs::path summary = first / "summary.json";
  const RunResult r =
      Run("analyze '" + scenario_.string() + "' --out '" + (scratch_ / "analysis").string() +
          "' --gamma-points 4 -q --from-state '" + summary.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path analysis = scratch_ / "analysis" / "analysis.json";
  EXPECT_EQ(ReadJson(analysis)["equilibrium"]["adversaries"][1]["covariance"], expected);
  Simulate("second", "--from-state '" + analysis.string() + "'");

  const std::string sim = "simulate '" + scenario_.string() + "' --out '" +
                          (scratch_ / "never").string() +
                          "' -q --set 'adversaries.covariance=[[900, 0], [0, 400]]' ";
  ExpectUserError(sim + "--from-state '" + summary.string() + "'",
                  "--from-state " + summary.string() +
                      ": final.adversaries[0].covariance [[1600, 0], [0, 100]] is not the "
                      "scenario's covariance of adversary 1, [[900, 0], [0, 400]]");
  ExpectUserError(sim + "--from-state '" + analysis.string() + "'",
                  analysis.string() + ": equilibrium.adversaries[0].covariance");
  EXPECT_FALSE(fs::exists(scratch_ / "never"));
}

}  // namespace
