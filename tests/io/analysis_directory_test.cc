// The analysis directory (covgame/io/analysis_directory.h): analysis.json
// and loci.csv as written are read back exactly, and the Newton start of
// `covgame analyze --from-state` is read from each documented form.
#include "covgame/io/analysis_directory.h"

#include <gtest/gtest.h>

#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;
using testing::SharedRunDir;

// A converged analysis with values that need every digit (thirds, a
// negative zero, a huge and a tiny number), so a lossy writer shows.
AnalysisResult SyntheticAnalysis(const Scenario& scenario) {
  AnalysisResult result;
  result.start_description = "given state";
  result.newton.status = NewtonStatus::kConverged;
  result.newton.state = scenario.initial;
  result.newton.residual = 1.0 / 3.0 * 1e-12;
  result.newton.iterations = 2;
  result.newton.residual_history = {1e-3, 2.0 / 3.0 * 1e-7, result.newton.residual};
  result.evaluation = EvaluateGame(scenario.params, scenario.initial);
  NashClassification nash;
  nash.nash = NashClass::kNotNash;
  nash.pp_eigenvalues = Eigen::Vector3d(-1.0 / 3.0, 0.1, 1e300);
  nash.ss_eigenvalues = Eigen::Vector2d(-7e-300, 2.0 / 7.0);
  nash.pp_tolerance = 1e-8 * 1e300;
  nash.ss_tolerance = 1e-8 * 2.0 / 7.0;
  result.nash = nash;
  result.gamma = 1.0 / 3.0;
  using C = std::complex<double>;
  result.eigenvalues = Eigen::Vector2cd(C(-0.1, 0.3), C(-0.1, -0.3));
  result.stable = true;
  for (double gamma : {0.1, 1.0 / 3.0, 3.0}) {
    EigenvalueLociPoint point;
    point.gamma = gamma;
    point.eigenvalues = Eigen::Vector2cd(C(gamma / 7.0, -0.0), C(-gamma, 1.0 / gamma));
    result.scan.loci.push_back(point);
  }
  Bifurcation hopf;
  hopf.type = "hopf";
  hopf.gamma = 0.6555427407733768;
  hopf.omega = 0.3191679989598523;
  hopf.real_part = 1.3850032232198828e-13;
  hopf.unstable_below = 2;
  hopf.unstable_above = 0;
  hopf.direction = "stable_to_unstable_as_gamma_decreases";
  result.scan.bifurcations.push_back(hopf);
  return result;
}

Scenario ShortScenario() { return ParseScenario(testing::kShortScenario, "analysis_test.toml"); }

TEST(AnalysisDirectoryTest, ReadsBackWhatItWritesExactly) {
  const Scenario scenario = ShortScenario();
  const AnalysisResult written = SyntheticAnalysis(scenario);
  ScratchDir scratch;
  WriteAnalysisOutputs(scratch.path().string(), scenario, written);
  ASSERT_TRUE(IsAnalysisDir(scratch.path()));
  // No pre-simulation: no run directory next to the analysis.
  EXPECT_FALSE(fs::exists(scratch.path() / "trajectory.csv"));

  const AnalysisData read = LoadAnalysisDir(scratch.path());
  EXPECT_EQ(read.nash, "not_nash");
  EXPECT_EQ(read.gamma, written.gamma);
  EXPECT_EQ(read.pp_eigenvalues, written.nash->pp_eigenvalues);
  EXPECT_EQ(read.ss_eigenvalues, written.nash->ss_eigenvalues);
  ASSERT_EQ(read.loci.size(), written.scan.loci.size());
  for (std::size_t k = 0; k < read.loci.size(); ++k) {
    EXPECT_EQ(read.loci[k].gamma, written.scan.loci[k].gamma);
    EXPECT_EQ(read.loci[k].eigenvalues, written.scan.loci[k].eigenvalues) << "gamma " << k;
  }
  ASSERT_EQ(read.bifurcations.size(), 1u);
  const Bifurcation& b = read.bifurcations.front();
  const Bifurcation& expected = written.scan.bifurcations.front();
  EXPECT_EQ(b.type, expected.type);
  EXPECT_EQ(b.gamma, expected.gamma);
  EXPECT_EQ(b.omega, expected.omega);
  EXPECT_EQ(b.real_part, expected.real_part);
  EXPECT_EQ(b.unstable_below, expected.unstable_below);
  EXPECT_EQ(b.unstable_above, expected.unstable_above);
  EXPECT_EQ(b.direction, expected.direction);

  // The documented layout of analysis.json (docs/analysis.md).
  const nlohmann::json json = nlohmann::json::parse(ReadFile(scratch.path() / kAnalysisFileName));
  EXPECT_EQ(json["loci"], kLociFileName);
  EXPECT_EQ(json["gamma_range"], nlohmann::json::array({0.1, 3.0}));
  EXPECT_EQ(json["residual_history"].size(), 3u);
  EXPECT_EQ(json["equilibrium"]["agents"].size(), 3u);
}

TEST(AnalysisDirectoryTest, WithoutAnEquilibriumThereIsNothingToPlot) {
  const Scenario scenario = ShortScenario();
  AnalysisResult result;
  result.newton.status = NewtonStatus::kMaxIterations;
  result.newton.reason = "no convergence";
  result.newton.residual = std::numeric_limits<double>::infinity();
  ScratchDir scratch;
  WriteAnalysisOutputs(scratch.path().string(), scenario, result);
  EXPECT_FALSE(IsAnalysisDir(scratch.path()));  // no loci.csv
  const nlohmann::json json = nlohmann::json::parse(ReadFile(scratch.path() / kAnalysisFileName));
  EXPECT_TRUE(json["equilibrium"].is_null());
  EXPECT_TRUE(json["residual"].is_null());  // +inf
  EXPECT_FALSE(json.contains("gamma_range"));
  std::ofstream(scratch.path() / kLociFileName) << "gamma,index,re,im\n1,0,2,3\n";
  try {
    LoadAnalysisDir(scratch.path());
    ADD_FAILURE() << "expected RunDirError";
  } catch (const RunDirError& error) {
    EXPECT_NE(std::string(error.what()).find("no equilibrium"), std::string::npos) << error.what();
  }
}

TEST(AnalysisDirectoryTest, MalformedLociNameTheLine) {
  const Scenario scenario = ShortScenario();
  ScratchDir scratch;
  WriteAnalysisOutputs(scratch.path().string(), scenario, SyntheticAnalysis(scenario));
  std::ofstream(scratch.path() / kLociFileName) << "gamma,index,re,im\n1,0,2,3\n1,x,2,3\n";
  try {
    LoadAnalysisDir(scratch.path());
    ADD_FAILURE() << "expected RunDirError";
  } catch (const RunDirError& error) {
    EXPECT_NE(std::string(error.what()).find("loci.csv:3"), std::string::npos) << error.what();
  }
}

// The eigenvalue counts of a bifurcation are integers as written; a float
// (1e20 overflows int: converting it was undefined behaviour) or a
// negative number is a RunDirError. Found while writing
// tests/fuzz/fuzz_analysis_dir (UBSan: float-cast-overflow).
TEST(AnalysisDirectoryTest, BifurcationCountsMustBeNonNegativeIntegers) {
  const Scenario scenario = ShortScenario();
  for (const char* bad : {"1e20", "2.5", "-1"}) {
    SCOPED_TRACE(bad);
    ScratchDir scratch;
    WriteAnalysisOutputs(scratch.path().string(), scenario, SyntheticAnalysis(scenario));
    nlohmann::json json = nlohmann::json::parse(ReadFile(scratch.path() / kAnalysisFileName));
    json["bifurcations"][0]["unstable_below"] = nlohmann::json::parse(bad);
    std::ofstream(scratch.path() / kAnalysisFileName) << json.dump(2);
    try {
      LoadAnalysisDir(scratch.path());
      ADD_FAILURE() << "expected RunDirError";
    } catch (const RunDirError& error) {
      EXPECT_NE(std::string(error.what()).find("unstable_below"), std::string::npos)
          << error.what();
    }
  }
}

TEST(LoadStartStateTest, ReadsEveryDocumentedForm) {
  const Scenario scenario = ShortScenario();
  ScratchDir scratch;
  // An analysis.json: its equilibrium.
  const AnalysisResult analysis = SyntheticAnalysis(scenario);
  WriteAnalysisOutputs(scratch.path().string(), scenario, analysis);
  const GameState from_analysis = LoadStartState((scratch.path() / kAnalysisFileName).string());
  EXPECT_EQ(from_analysis.Flatten(), analysis.newton.state.Flatten());

  // A summary.json: its final state.
  const RunData run = LoadRunDir(SharedRunDir());
  const GameState from_summary = LoadStartState((SharedRunDir() / "summary.json").string());
  EXPECT_EQ(from_summary.Flatten(), run.states.back().Flatten());

  // {"p": ..., "s": ...}, entries as [x, y] or {"position": [x, y]}.
  const fs::path plain = scratch.path() / "state.json";
  std::ofstream(plain) << R"({"p": [[1, 2], {"position": [3.5, 4]}], "s": [[5, 6]]})";
  const GameState from_plain = LoadStartState(plain.string());
  ASSERT_EQ(from_plain.M(), 2);
  ASSERT_EQ(from_plain.N(), 1);
  EXPECT_EQ(from_plain.p[1], Vec2(3.5, 4.0));
  EXPECT_EQ(from_plain.s[0], Vec2(5.0, 6.0));
}

TEST(LoadStartStateTest, ErrorsStartWithThePath) {
  ScratchDir scratch;
  const fs::path missing = scratch.path() / "missing.json";
  const fs::path not_json = scratch.path() / "not.json";
  const fs::path wrong = scratch.path() / "wrong.json";
  std::ofstream(not_json) << "{";
  std::ofstream(wrong) << R"({"p": [[1, 2, 3]], "s": []})";
  for (const fs::path& file : {missing, not_json, wrong}) {
    SCOPED_TRACE(file.string());
    try {
      LoadStartState(file.string());
      ADD_FAILURE() << "expected RunDirError";
    } catch (const RunDirError& error) {
      EXPECT_EQ(std::string(error.what()).rfind(file.string() + ": ", 0), 0u) << error.what();
    }
  }
}

TEST(AnalysisDirectoryTest, DelayCsvsHoldEveryRootAndColumn) {
  auto root = [](double re, double im) {
    CharacteristicRoot r;
    r.lambda = {re, im};
    return r;
  };
  DelayScan scan;
  scan.loci.push_back({0.0, {root(-0.5, 0.25), root(-1.0, 0.0)}});
  scan.loci.push_back({0.5, {root(0.125, 0.75)}});
  EXPECT_EQ(DelayLociCsv(scan), "tau,root,re,im\n0,0,-0.5,0.25\n0,1,-1,0\n0.5,0,0.125,0.75\n");
  std::vector<DelayChartColumn> chart(3);
  chart[0].gamma = 1.0;
  chart[0].re_without_delay = 0.5;  // unstable without delay: critical 0
  chart[1].gamma = 2.0;
  chart[1].re_without_delay = -0.5;  // stable over the range: inf
  chart[2].gamma = 0.1 + 0.2;        // 0.30000000000000004: round-trip digits
  chart[2].re_without_delay = -0.25;
  chart[2].critical = DelayCrossing{0.1, 1.0 / 3.0, true};
  EXPECT_EQ(DelayChartCsv(chart),
            "gamma,re_without_delay,critical_tau,omega\n1,0.5,0,\n2,-0.5,inf,\n"
            "0.30000000000000004,-0.25,0.10000000000000001,0.33333333333333331\n");
}

}  // namespace
}  // namespace covgame
