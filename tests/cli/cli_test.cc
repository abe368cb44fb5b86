// End-to-end tests of the `covgame` executable (src/cli): output formats,
// exit codes, one-line errors, --help, SIGINT handling, and the commands
// that draw a run directory (plot, view, animate).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "covgame/render/gnuplot.h"
#include "support/run_fixture.h"

namespace {

namespace fs = std::filesystem;

// Values that the CLI writes and then copies are compared after a JSON round
// trip, which is exact for doubles; arithmetic identities (velocity = gain *
// (centroid - position)) hold to rounding of numbers of size ~150.
constexpr double kRoundTrip = 0.0;
constexpr double kRounding = 1e-9;

using RunResult = covgame::testing::CliResult;
using covgame::testing::Lines;
using covgame::testing::ReadFile;

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  return fields;
}

std::string Example(const std::string& name) {
  return std::string(COVGAME_SOURCE_DIR) + "/examples/" + name;
}

// A scratch directory per test, removed afterwards.
class CliTest : public covgame::testing::CliScratchTest {
 protected:
  fs::path WriteScenario(const std::string& name, const std::string& text) const {
    return Write(name, text);
  }
};

::testing::AssertionResult IsOneErrorLine(const RunResult& result) {
  const std::vector<std::string> lines = Lines(result.err);
  if (lines.size() != 1) {
    return ::testing::AssertionFailure() << lines.size() << " stderr lines: " << result.err;
  }
  if (lines[0].rfind("covgame: error: ", 0) != 0) {
    return ::testing::AssertionFailure() << "no 'covgame: error: ' prefix: " << lines[0];
  }
  return ::testing::AssertionSuccess();
}

void ExpectPoint(const nlohmann::json& value) {
  ASSERT_TRUE(value.is_array());
  ASSERT_EQ(value.size(), 2u);
  EXPECT_TRUE(value[0].is_number());
  EXPECT_TRUE(value[1].is_number());
}

// Checks the EvalToJson layout and the identities that tie its fields
// together: u^p_i = k_p (c^p_i - p_i), u^s_j = k_s (c^s_j - s_j).
void ExpectEvalJson(
    const nlohmann::json& eval, std::size_t M, std::size_t N, double k_p, double k_s) {
  ASSERT_TRUE(eval.is_object());
  ASSERT_TRUE(eval.contains("H"));
  EXPECT_TRUE(eval["H"].is_number());
  EXPECT_GT(eval["H"].get<double>(), 0.0);
  ASSERT_TRUE(eval.contains("lyapunov_ratio"));
  EXPECT_TRUE(eval["lyapunov_ratio"].is_number() || eval["lyapunov_ratio"].is_null());
  ASSERT_TRUE(eval["agents"].is_array());
  ASSERT_TRUE(eval["adversaries"].is_array());
  ASSERT_EQ(eval["agents"].size(), M);
  ASSERT_EQ(eval["adversaries"].size(), N);
  double total_mass = 0.0;
  for (const auto& agent : eval["agents"]) {
    for (const char* key : {"position", "centroid", "velocity"}) {
      SCOPED_TRACE(key);
      ExpectPoint(agent[key]);
    }
    ASSERT_TRUE(agent["mass"].is_number());
    EXPECT_GE(agent["mass"].get<double>(), 0.0);
    total_mass += agent["mass"].get<double>();
    for (int axis = 0; axis < 2; ++axis) {
      const double expected =
          k_p * (agent["centroid"][axis].get<double>() - agent["position"][axis].get<double>());
      EXPECT_NEAR(
          agent["velocity"][axis].get<double>(), expected, kRounding * (1.0 + std::abs(expected)));
    }
  }
  // The masses add up to the density's integral over the domain, which is at
  // most N (each Gaussian integrates to 1 over the plane) and positive.
  EXPECT_GT(total_mass, 0.0);
  EXPECT_LE(total_mass, static_cast<double>(N) * (1.0 + kRounding));
  for (const auto& adversary : eval["adversaries"]) {
    for (const char* key : {"position", "centroid", "velocity"}) {
      SCOPED_TRACE(key);
      ExpectPoint(adversary[key]);
    }
    ASSERT_TRUE(adversary["weighted_mass"].is_number());
    EXPECT_GT(adversary["weighted_mass"].get<double>(), 0.0);
    for (int axis = 0; axis < 2; ++axis) {
      const double expected = k_s * (adversary["centroid"][axis].get<double>() -
                                     adversary["position"][axis].get<double>());
      EXPECT_NEAR(adversary["velocity"][axis].get<double>(),
                  expected,
                  kRounding * (1.0 + std::abs(expected)));
    }
  }
}

TEST_F(CliTest, EvalPrintsJsonForTheInitialState) {
  const RunResult result = Run("eval '" + Example("paper_3v3_gamma3.toml") + "'");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err, "");
  const nlohmann::json eval = nlohmann::json::parse(result.out);
  ExpectEvalJson(eval, 3, 3, /*k_p=*/3.0, /*k_s=*/1.0);
  // Positions are echoed exactly.
  EXPECT_NEAR(eval["agents"][1]["position"][0].get<double>(), 45.0, kRoundTrip);
  EXPECT_NEAR(eval["adversaries"][2]["position"][1].get<double>(), 89.0, kRoundTrip);
}

TEST_F(CliTest, EvalAppliesSetOverrides) {
  const RunResult result = Run("eval '" + Example("paper_3v3_gamma3.toml") +
                               "' --set agents.gain=1 --set adversaries.gain=2");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ExpectEvalJson(nlohmann::json::parse(result.out), 3, 3, /*k_p=*/1.0, /*k_s=*/2.0);
}

TEST_F(CliTest, EvalOneAdversary) {
  const RunResult result = Run("eval '" + Example("paper_3v1_sigma60.toml") + "'");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ExpectEvalJson(nlohmann::json::parse(result.out), 3, 1, 3.0, 1.0);
}

// analyze end to end: the equilibrium is polished (residual at Newton's
// level), the Hopf crossing is reported, and the directory is also a run
// directory that plot and view accept.
TEST_F(CliTest, AnalyzeWritesAnalysisLociAndARunDirectory) {
  const fs::path out_dir = scratch_ / "analyze";
  const RunResult result =
      Run("analyze '" + Example("paper_3v3_gamma3.toml") + "' --out '" + out_dir.string() + "'");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json analysis = nlohmann::json::parse(ReadFile(out_dir / "analysis.json"));
  EXPECT_LT(analysis["residual"].get<double>(), 1e-9);
  EXPECT_TRUE(analysis["nash"] == "local_nash" || analysis["nash"] == "not_nash" ||
              analysis["nash"] == "degenerate");
  ASSERT_FALSE(analysis["bifurcations"].empty());
  EXPECT_TRUE(fs::exists(out_dir / "loci.csv"));
  EXPECT_TRUE(fs::exists(out_dir / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(out_dir / "summary.json"));
  const RunResult view = Run("view '" + out_dir.string() + "'");
  EXPECT_EQ(view.exit_code, 0) << view.err;
  EXPECT_TRUE(fs::exists(out_dir / "viewer.html"));
}

// reduced prints the closed forms; epsilon_c is the paper's ~1.37.
TEST_F(CliTest, ReducedPrintsClosedForms) {
  const RunResult result = Run("reduced --interval -1 1 --sigma 0.5");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json j = nlohmann::json::parse(result.out);
  EXPECT_NEAR(j["epsilon"].get<double>(), 2.0, 1e-15);
  EXPECT_NEAR(j["epsilon_c"].get<double>(), 1.37, 0.005);
  const double mu2 = j["mu"]["2"].get<double>(), mu4 = j["mu"]["4"].get<double>();
  EXPECT_NEAR(j["gamma_hopf"].get<double>(), mu4 / mu2 - 1.0, 1e-14);
  const RunResult bad = Run("reduced --interval 1 -1 --sigma 0.5");
  EXPECT_EQ(bad.exit_code, 2);
}

// reduced --tau-p: the closed-form crossing delays; on either side of the
// critical delay (0.168 at gamma = 2 here) the delayed simulation converges
// or settles on a cycle.
TEST_F(CliTest, ReducedReportsTheCriticalDelay) {
  const RunResult result = Run("reduced --interval 0 100 --sigma 20 --gamma 2 --tau-p 0.1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json delay = nlohmann::json::parse(result.out)["delay"];
  const double critical = delay["critical_delay"].get<double>();
  EXPECT_NEAR(critical, 0.1676, 1e-4);
  EXPECT_EQ(delay["stable"], true);
  const RunResult below =
      Run("reduced --interval 0 100 --sigma 20 --gamma 2 --tau-s 0.14 --simulate-from 49 50");
  ASSERT_EQ(below.exit_code, 0) << below.err;
  EXPECT_EQ(nlohmann::json::parse(below.out)["simulation"]["status"], "converged");
  const RunResult above =
      Run("reduced --interval 0 100 --sigma 20 --gamma 2 --tau-s 0.2 --simulate-from 49 50");
  ASSERT_EQ(above.exit_code, 0) << above.err;
  EXPECT_EQ(nlohmann::json::parse(above.out)["simulation"]["status"], "periodic");
  for (const char* bad : {"--tau-p -1", "--tau-s nan", "--crossings 0"}) {
    const RunResult rejected =
        Run(std::string("reduced --interval 0 100 --sigma 20 --gamma 2 ") + bad);
    EXPECT_EQ(rejected.exit_code, 2) << bad;
    EXPECT_EQ(std::count(rejected.err.begin(), rejected.err.end(), '\n'), 1) << rejected.err;
  }
}

// analyze --delay-range writes the tau loci and finds the 3-vs-3 critical
// delay at gamma = 3 (docs/delay.md: 0.6823).
TEST_F(CliTest, AnalyzeDelayRangeWritesTheLoci) {
  const fs::path out_dir = scratch_ / "analyze_delay";
  const RunResult result =
      Run("analyze '" + Example("paper_3v3_gamma3.toml") + "' --out '" + out_dir.string() +
          "' --gamma-points 10 --delay-range 0:1 --delay-points 5");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("destabilising crossing at tau = 0.68225"), std::string::npos)
      << result.out;
  const std::string loci = ReadFile(out_dir / "delay_loci.csv");
  EXPECT_EQ(loci.rfind("tau,root,re,im\n", 0), 0u);
  const RunResult bad = Run("analyze '" + Example("paper_3v3_gamma3.toml") + "' --out '" +
                            out_dir.string() + "' --delay-range 1:0");
  EXPECT_EQ(bad.exit_code, 2);
}

TEST_F(CliTest, VersionPrintsTheProjectVersion) {
  const RunResult result = Run("--version");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out.rfind("covgame ", 0), 0u) << result.out;
  EXPECT_NE(result.out.find('.'), std::string::npos) << result.out;
}

// --simulate-from uses the cycle detector of a reduced sweep: below gamma_H
// (1.39 here) the run settles on a cycle and reports `periodic` with its
// period, as a sweep row of the same run would.
TEST_F(CliTest, ReducedSimulateFromDetectsTheCycle) {
  const RunResult result =
      Run("reduced --interval 0 100 --sigma 20 --gamma 0.5 --simulate-from 45 55");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json simulation = nlohmann::json::parse(result.out)["simulation"];
  EXPECT_EQ(simulation["status"], "periodic") << simulation.dump();
  ASSERT_TRUE(simulation.contains("period")) << simulation.dump();
  EXPECT_GT(simulation["period"].get<double>(), 0.0);
  // Above gamma_H the same start converges to the midpoint.
  const RunResult stable =
      Run("reduced --interval 0 100 --sigma 20 --gamma 2 --simulate-from 45 55");
  ASSERT_EQ(stable.exit_code, 0) << stable.err;
  EXPECT_EQ(nlohmann::json::parse(stable.out)["simulation"]["status"], "converged");
}

TEST_F(CliTest, SimulateWritesTrajectoryAndSummary) {
  const fs::path out_dir = scratch_ / "run" / "nested";
  const RunResult result =
      Run("simulate '" + Example("paper_3v3_gamma3.toml") + "' --out '" + out_dir.string() +
          "' --quiet --set simulation.t_end=5 --set simulation.output_dt=0.5");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, "");  // --quiet

  const std::vector<std::string> rows = Lines(ReadFile(out_dir / "trajectory.csv"));
  ASSERT_GT(rows.size(), 2u);
  EXPECT_EQ(rows[0], "t,H,lyapunov_ratio,p1x,p1y,p2x,p2y,p3x,p3y,s1x,s1y,s2x,s2y,s3x,s3y");
  double previous_t = -1.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> fields = SplitCsv(rows[k]);
    ASSERT_EQ(fields.size(), 15u) << rows[k];
    const double t = std::stod(fields[0]);
    EXPECT_GT(t, previous_t) << rows[k];
    previous_t = t;
  }
  // The first sample is the initial state.
  const std::vector<std::string> first = SplitCsv(rows[1]);
  EXPECT_EQ(std::stod(first[0]), 0.0);
  EXPECT_EQ(std::stod(first[3]), 33.0);
  EXPECT_EQ(std::stod(first[14]), 89.0);

  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out_dir / "summary.json"));
  const std::set<std::string> statuses = {
      "converged", "periodic", "t_end", "failed", "interrupted"};
  ASSERT_TRUE(summary["status"].is_string());
  EXPECT_TRUE(statuses.count(summary["status"].get<std::string>()) > 0) << summary["status"];
  EXPECT_NE(summary["status"], "interrupted");
  EXPECT_TRUE(summary["reason"].is_string());
  EXPECT_TRUE(summary["t_final"].is_number());
  EXPECT_LE(summary["t_final"].get<double>(), 5.0 * (1.0 + kRounding));
  EXPECT_NEAR(summary["t_final"].get<double>(), previous_t, kRounding * 5.0);
  EXPECT_GT(summary["field_evaluations"].get<long>(), 0);
  ExpectEvalJson(summary["final"], 3, 3, 3.0, 1.0);
  EXPECT_EQ(summary["scenario"]["simulation"]["t_end"].get<double>(), 5.0);
  EXPECT_EQ(summary["scenario"]["agents"]["gain"].get<double>(), 3.0);
  EXPECT_EQ(summary["scenario"]["adversaries"]["sigma"].size(), 3u);

  // No temporaries left behind.
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
  }
}

// The README's main command shows what the paper claims for gamma = 3: the
// run converges (status converged before t_end), not a run cut at t_end.
TEST_F(CliTest, MainExampleConvergesAsShipped) {
  const fs::path out_dir = scratch_ / "main";
  const RunResult result = Run("simulate '" + Example("paper_3v3_gamma3.toml") + "' --out '" +
                               out_dir.string() + "' --quiet");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out_dir / "summary.json"));
  EXPECT_EQ(summary["status"], "converged") << summary["reason"];
  EXPECT_LT(summary["t_final"].get<double>(),
            summary["scenario"]["simulation"]["t_end"].get<double>());
}

TEST_F(CliTest, SimulatePrintsHumanSummary) {
  const RunResult result = Run("simulate '" + Example("paper_3v3_gamma3.toml") + "' --out '" +
                               (scratch_ / "out").string() + "' --set simulation.t_end=1");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* field : {"status:", "t_final:", "final H:", "steps:", "wall time:"}) {
    EXPECT_NE(result.out.find(field), std::string::npos) << field << " in\n" << result.out;
  }
  // The outputs line names every file the run wrote.
  const std::size_t outputs = result.out.find("outputs:");
  ASSERT_NE(outputs, std::string::npos) << result.out;
  const std::string outputs_line =
      result.out.substr(outputs, result.out.find('\n', outputs) - outputs);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(scratch_ / "out")) {
    ++files;
    EXPECT_NE(outputs_line.find(entry.path().filename().string()), std::string::npos)
        << entry.path().filename() << " in\n"
        << outputs_line;
  }
  EXPECT_EQ(files, 3);
}

TEST_F(CliTest, BadScenarioExitsWithTwoAndWritesNothing) {
  const fs::path bad = WriteScenario(
      "bad.toml", ReadFile(Example("paper_3v3_gamma3.toml")).replace(0, 0, "[solver]\nx = 1\n"));
  const fs::path out_dir = scratch_ / "out";
  for (const std::string command : {"eval", "simulate"}) {
    SCOPED_TRACE(command);
    const RunResult result =
        Run(command + " '" + bad.string() + "'" +
            (command == "simulate" ? " --out '" + out_dir.string() + "'" : ""));
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_TRUE(IsOneErrorLine(result));
    EXPECT_NE(result.err.find("bad.toml"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("solver"), std::string::npos) << result.err;
    EXPECT_EQ(result.out, "");
    EXPECT_FALSE(fs::exists(out_dir));
  }
}

TEST_F(CliTest, MalformedTomlExitsWithTwo) {
  const fs::path bad = WriteScenario("broken.toml", "[domain]\nvertices = [[0, 0], [1,");
  const RunResult result = Run("eval '" + bad.string() + "'");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(IsOneErrorLine(result));
  EXPECT_NE(result.err.find("line 2"), std::string::npos) << result.err;
}

TEST_F(CliTest, MissingFileExitsWithTwo) {
  const RunResult result = Run("eval '" + (scratch_ / "missing.toml").string() + "'");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(IsOneErrorLine(result));
  EXPECT_NE(result.err.find("missing.toml"), std::string::npos) << result.err;
}

TEST_F(CliTest, BadSetExitsWithTwo) {
  for (const std::string set :
       {"agents.speed=1", "adversaries.sigma=sixty", "agents.gain", "adversaries.sigma=-5"}) {
    SCOPED_TRACE(set);
    const RunResult result = Run("eval '" + Example("paper_3v3_gamma3.toml") + "' --set " + set);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_TRUE(IsOneErrorLine(result));
    EXPECT_NE(result.err.find("--set"), std::string::npos) << result.err;
  }
}

TEST_F(CliTest, UnwritableOutputExitsWithTwo) {
  const fs::path file = WriteScenario("a_file", "not a directory");
  const RunResult result = Run("simulate '" + Example("paper_3v3_gamma3.toml") + "' --out '" +
                               (file / "sub").string() + "' --quiet --set simulation.t_end=1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(IsOneErrorLine(result));
}

TEST_F(CliTest, FailedWriteLeavesNoPartialOutput) {
  // A directory in the way of summary.json makes its rename fail after
  // trajectory.csv is in place; the writer must then remove trajectory.csv
  // and both temporaries.
  const fs::path out_dir = scratch_ / "blocked";
  fs::create_directories(out_dir / "summary.json");
  const RunResult result = Run("simulate '" + Example("paper_3v3_gamma3.toml") + "' --out '" +
                               out_dir.string() + "' --quiet --set simulation.t_end=1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(IsOneErrorLine(result));
  EXPECT_NE(result.err.find("summary.json"), std::string::npos) << result.err;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    left.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(left, std::vector<std::string>{"summary.json"});
}

TEST_F(CliTest, UsageErrorsExitWithTwo) {
  const std::vector<std::string> usage_errors = {
      "",
      "bogus",
      "simulate '" + Example("paper_3v3_gamma3.toml") + "'",  // no --out
      "eval",
      "eval --frobnicate x"};
  for (const std::string& args : usage_errors) {
    SCOPED_TRACE(args);
    const RunResult result = Run(args);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_TRUE(IsOneErrorLine(result));
  }
}

TEST_F(CliTest, HelpWorksForEveryCommand) {
  const RunResult top = Run("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("eval"), std::string::npos);
  EXPECT_NE(top.out.find("simulate"), std::string::npos);
  for (const std::string command : {"eval", "simulate"}) {
    SCOPED_TRACE(command);
    const RunResult result = Run(command + " --help");
    EXPECT_EQ(result.exit_code, 0) << result.err;
    EXPECT_NE(result.out.find("Example"), std::string::npos) << result.out;
    EXPECT_NE(result.out.find("covgame " + command + " "), std::string::npos) << result.out;
    EXPECT_NE(result.out.find("--set"), std::string::npos) << result.out;
  }
}

TEST_F(CliTest, SigintWritesOutputsAndExits130) {
  const fs::path out_dir = scratch_ / "interrupted";
  const std::string scenario = Example("paper_3v3_gamma1.toml");
  const std::string out_arg = out_dir.string();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Long enough that it cannot finish before the signal.
    std::freopen("/dev/null", "w", stdout);
    execl(COVGAME_CLI_PATH,
          COVGAME_CLI_PATH,
          "simulate",
          scenario.c_str(),
          "--out",
          out_arg.c_str(),
          "--quiet",
          "--set",
          "simulation.t_end=1e7",
          "--set",
          "simulation.output_dt=100",  // 10^5 samples, below kMaxOutputSamples
          "--set",
          "simulation.converge_tol=0",
          "--no-detect-cycles",  // the gamma = 1 cycle would end the run at t ~ 400
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(kill(child, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out_dir / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_GT(Lines(ReadFile(out_dir / "trajectory.csv")).size(), 1u);
}

// Ctrl-C during an analysis stops its pre-simulation (or Newton) at the next
// poll: exit status 130, one line on stderr, and no analysis directory.
TEST_F(CliTest, SigintStopsAnalyzeAndWritesNothing) {
  const fs::path out_dir = scratch_ / "analysis";
  const fs::path err_file = scratch_ / "analyze.err";
  const std::string scenario = Example("paper_3v3_gamma1.toml");
  const std::string out_arg = out_dir.string();
  const std::string err_arg = err_file.string();
  const auto started = std::chrono::steady_clock::now();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err_arg.c_str(), "w", stderr);
    // Just above the Hopf point (gamma_H ~ 1.146) the spiral into the
    // equilibrium is slow: the pre-simulation to t = 10^5 takes far longer
    // than the signal's delay (about 2.5 s to t = 3000).
    execl(COVGAME_CLI_PATH,
          COVGAME_CLI_PATH,
          "analyze",
          scenario.c_str(),
          "--out",
          out_arg.c_str(),
          "--set",
          "agents.gain=1.15",
          "--set",
          "simulation.t_end=1e5",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(child, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // The pre-simulation polls after every step (ms each): well within 10 s
  // of the signal even under a sanitizer, far below the uninterrupted run.
  EXPECT_LT(seconds, 10.0);
  const std::string err = ReadFile(err_file);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_TRUE(!fs::exists(out_dir) || fs::is_empty(out_dir)) << out_dir;
}

// ---------------------------------------------------------------------------
// plot, view and animate on a run directory written by the library's writer
// (support/run_fixture.h).

// Every regular file under `dir`, as paths relative to it.
std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(dir, error);
       it != fs::recursive_directory_iterator();
       ++it) {
    if (it->is_regular_file()) files.push_back(fs::relative(it->path(), dir).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(CommandsTest, PlotViewAnimateFromARunDir) {
  using covgame::testing::Installed;
  using covgame::testing::Quoted;
  using covgame::testing::RunShell;
  const fs::path cli = COVGAME_CLI_PATH;
  ASSERT_TRUE(fs::exists(cli)) << "covgame executable not built: " << cli;
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));

  covgame::testing::ScratchDir scratch;
  const fs::path run = scratch.path() / "run";
  fs::copy(covgame::testing::SharedRunDir(), run);

  const covgame::testing::CommandResult view = RunShell(Quoted(cli) + " view " + Quoted(run));
  ASSERT_EQ(view.exit_code, 0) << view.output;
  ASSERT_TRUE(fs::exists(run / "viewer.html"));
  EXPECT_GT(fs::file_size(run / "viewer.html"), 30u * 1024u);

  const covgame::testing::CommandResult plot = RunShell(Quoted(cli) + " plot " + Quoted(run));
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  for (const char* name : {"trajectories", "distance", "payoff", "lyapunov_ratio"}) {
    SCOPED_TRACE(name);
    const fs::path png = run / "figures" / (std::string(name) + ".png");
    const fs::path svg = run / "figures" / (std::string(name) + ".svg");
    ASSERT_TRUE(fs::exists(png));
    ASSERT_TRUE(fs::exists(svg));
    ASSERT_TRUE(fs::exists(run / "figures" / (std::string(name) + ".gp")));
    EXPECT_EQ(covgame::testing::PngSize(png),
              (std::array<int, 2>{covgame::kFigureWidthPx, covgame::kFigureHeightPx}));
    EXPECT_GT(fs::file_size(png), 15u * 1024u);  // a blank 1050x780 PNG is ~5 KB
    EXPECT_GT(fs::file_size(svg), 5u * 1024u);
    EXPECT_NE(plot.output.find(png.string()), std::string::npos)
        << "plot should print the paths it wrote";
  }
  // No staging directory is left behind.
  for (const auto& entry : fs::directory_iterator(run)) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }

  const covgame::testing::CommandResult animate =
      RunShell(Quoted(cli) + " animate " + Quoted(run) + " --fps 5 --duration 1 --gif -q");
  ASSERT_EQ(animate.exit_code, 0) << animate.output;
  ASSERT_TRUE(fs::exists(run / "animation.mp4"));
  ASSERT_TRUE(fs::exists(run / "animation.gif"));
  EXPECT_GT(fs::file_size(run / "animation.mp4"), 10u * 1024u);
  EXPECT_EQ(ReadFile(run / "animation.gif").substr(0, 4), "GIF8");
}

// A user mistake in the run directory is one line on stderr naming the file,
// exit status 2, and nothing written.
TEST(CommandsTest, BadRunDirIsOneLineExitTwoAndNoOutput) {
  using covgame::testing::Quoted;
  using covgame::testing::RunShell;
  using covgame::testing::SharedRunDir;
  const fs::path cli = COVGAME_CLI_PATH;
  ASSERT_TRUE(fs::exists(cli)) << "covgame executable not built: " << cli;
  covgame::testing::ScratchDir scratch;

  auto expect_user_error = [&](const fs::path& run, const std::string& names) {
    for (const char* command : {"plot", "animate", "view"}) {
      SCOPED_TRACE(std::string(command) + " " + run.string());
      const std::vector<std::string> before = FilesUnder(scratch.path());
      const covgame::testing::CommandResult reported =
          RunShell(Quoted(cli) + " " + command + " " + Quoted(run));
      EXPECT_EQ(reported.exit_code, 2) << reported.output;
      EXPECT_NE(reported.output.find(names), std::string::npos) << reported.output;
      EXPECT_EQ(std::count(reported.output.begin(), reported.output.end(), '\n'), 1)
          << reported.output;
      EXPECT_EQ(reported.output.rfind("covgame: error: ", 0), 0u) << reported.output;
      EXPECT_EQ(FilesUnder(scratch.path()), before) << "a failed " << command << " wrote files";
    }
  };

  expect_user_error(scratch.path() / "nope", "not a directory");

  const fs::path no_csv = scratch.path() / "no_csv";
  fs::create_directories(no_csv);
  fs::copy_file(SharedRunDir() / "summary.json", no_csv / "summary.json");
  expect_user_error(no_csv, (no_csv / "trajectory.csv").string());

  const fs::path bad_csv = scratch.path() / "bad_csv";
  fs::create_directories(bad_csv);
  fs::copy_file(SharedRunDir() / "summary.json", bad_csv / "summary.json");
  {
    std::ofstream csv(bad_csv / "trajectory.csv");
    csv << ReadFile(SharedRunDir() / "trajectory.csv").substr(0, 2000) << "\n1.5,abc\n";
  }
  expect_user_error(bad_csv, (bad_csv / "trajectory.csv").string() + ":");

  const fs::path bad_json = scratch.path() / "bad_json";
  fs::create_directories(bad_json);
  fs::copy_file(SharedRunDir() / "trajectory.csv", bad_json / "trajectory.csv");
  {
    std::ofstream json_file(bad_json / "summary.json");
    json_file << "{\"scenario\": ";
  }
  expect_user_error(bad_json, (bad_json / "summary.json").string());

  const covgame::testing::CommandResult bad_fps =
      RunShell(Quoted(cli) + " animate " + Quoted(SharedRunDir()) + " --fps 0");
  EXPECT_EQ(bad_fps.exit_code, 2) << bad_fps.output;
  EXPECT_NE(bad_fps.output.find("--fps"), std::string::npos) << bad_fps.output;
}

}  // namespace
