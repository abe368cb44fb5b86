// The run directory (covgame/io/run_directory.h): what the writer writes,
// the reader reads back exactly, and the reader rejects what the writer
// never writes, naming the file.
#include "covgame/io/run_directory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;
using testing::SharedRunDir;

std::vector<TrajectorySample> SamplesWithRatios(const std::vector<double>& ratios) {
  std::vector<TrajectorySample> samples(ratios.size());
  for (std::size_t k = 0; k < ratios.size(); ++k) {
    samples[k].t = static_cast<double>(k);
    samples[k].lyapunov_ratio = ratios[k];
  }
  return samples;
}

// The message of the RunDirError that LoadRunDir(dir) throws, or "" when it
// does not throw.
std::string LoadError(const fs::path& dir) {
  try {
    LoadRunDir(dir);
  } catch (const RunDirError& error) {
    return error.what();
  }
  return "";
}

// A copy of the shared run directory whose summary.json is `edit` applied
// to the original.
fs::path EditedRunDir(const ScratchDir& scratch, void (*edit)(nlohmann::json&)) {
  const fs::path run = scratch.path() / "edited";
  fs::create_directories(run);
  fs::copy_file(SharedRunDir() / "trajectory.csv", run / "trajectory.csv");
  nlohmann::json summary = nlohmann::json::parse(ReadFile(SharedRunDir() / "summary.json"));
  edit(summary);
  std::ofstream(run / "summary.json") << summary.dump(2) << "\n";
  return run;
}

TEST(LyapunovRatioMaxTail, IsTheSupOverTheLastTenthOfTheSamples) {
  std::vector<double> ratios(100, 1.0);
  ratios[50] = 9.0;  // before the tail (samples 90..99): ignored
  ratios[89] = 8.0;  // just before the tail: ignored
  ratios[95] = 3.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(ratios)), 3.0);
  ratios[90] = 4.0;  // first tail sample
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(ratios)), 4.0);
}

TEST(LyapunovRatioMaxTail, RoundsTheTailUpAndKeepsInfinity) {
  // 5 samples: ceil(0.5) = 1 sample, the last.
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios({7.0, 7.0, 7.0, 7.0, 2.0})), 2.0);
  // 11 samples: ceil(1.1) = 2.
  std::vector<double> eleven(11, 0.5);
  eleven[9] = 6.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(eleven)), 6.0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios({1.0, inf})), inf);
  // 30 samples: exactly 3 (0.1 * 30 rounds above 3 in floating point).
  std::vector<double> thirty(30, 0.5);
  thirty[26] = 6.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(thirty)), 0.5);
  EXPECT_TRUE(std::isnan(LyapunovRatioMaxTail({})));
}

TEST(LoadRunDirTest, ReadsWhatSimulateWrites) {
  const RunData run = LoadRunDir(SharedRunDir());
  EXPECT_EQ(run.M(), 3);
  EXPECT_EQ(run.N(), 3);
  EXPECT_EQ(run.size(), 61);  // t = 0, 0.5, ..., 30
  EXPECT_DOUBLE_EQ(run.t.front(), 0.0);
  EXPECT_DOUBLE_EQ(run.t.back(), 30.0);
  EXPECT_EQ(run.params.k_p, 1.0);
  EXPECT_EQ(run.params.k_s, 1.0);
  ASSERT_EQ(run.params.sigma.size(), 3u);
  EXPECT_EQ(run.params.sigma[1], 20.0);
  EXPECT_DOUBLE_EQ(run.params.domain.area(), 150.0 * 150.0);
  EXPECT_FALSE(run.status.empty());
  // The first row is the initial state, exactly (numbers round-trip).
  EXPECT_EQ(run.states.front().p[1], Vec2(45.0, 35.0));
  EXPECT_EQ(run.states.front().s[2], Vec2(69.0, 89.0));
  // H in the CSV is the payoff at that state.
  const GameEvaluation at_start = EvaluateGame(run.params, run.states.front());
  EXPECT_NEAR(run.H.front(), at_start.H, 1e-12 * at_start.H);
}

// Writing and reading back gives the run in memory bit for bit: every
// number of trajectory.csv and summary.json round-trips.
TEST(LoadRunDirTest, RoundTripIsExact) {
  const Scenario scenario = ParseScenario(testing::kShortScenario, "round_trip.toml");
  const SimulationResult result = Simulate(scenario.params, scenario.initial, scenario.simulation);
  ScratchDir scratch;
  const std::optional<GameEvaluation> final_evaluation = FinalEvaluation(scenario.params, result);
  ASSERT_TRUE(final_evaluation.has_value());
  WriteSimulationOutputs(scratch.path().string(), scenario, result, &*final_evaluation);
  const RunData read = LoadRunDir(scratch.path());
  const RunData memory = MakeRunData(scenario, result);
  EXPECT_EQ(read.status, memory.status);
  EXPECT_EQ(read.reason, memory.reason);
  EXPECT_EQ(read.t, memory.t);
  EXPECT_EQ(read.H, memory.H);
  EXPECT_EQ(read.lyapunov_ratio, memory.lyapunov_ratio);
  ASSERT_EQ(read.states.size(), memory.states.size());
  for (std::size_t k = 0; k < read.states.size(); ++k) {
    EXPECT_EQ(read.states[k].Flatten(), memory.states[k].Flatten()) << "sample " << k;
  }
  EXPECT_EQ(read.params.k_p, memory.params.k_p);
  EXPECT_EQ(read.params.k_s, memory.params.k_s);
  EXPECT_EQ(read.params.sigma, memory.params.sigma);
  EXPECT_EQ(read.params.domain.vertices(), memory.params.domain.vertices());
}

TEST(LoadRunDirTest, ErrorsNameTheFileAndTheProblem) {
  ScratchDir scratch;
  EXPECT_NE(LoadError(scratch.path() / "missing").find("not a directory"), std::string::npos);

  const fs::path run = scratch.path() / "run";
  fs::create_directories(run);
  fs::copy_file(SharedRunDir() / "summary.json", run / "summary.json");
  std::ofstream(run / "trajectory.csv") << "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y\n0,1,2,3,4\n";
  EXPECT_NE(LoadError(run).find("trajectory.csv:2"), std::string::npos) << LoadError(run);

  // One agent and one adversary, but summary.json describes 3 + 3.
  std::ofstream(run / "trajectory.csv") << "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y\n0,1,inf,3,4,5,6\n";
  EXPECT_NE(LoadError(run).find("summary.json"), std::string::npos) << LoadError(run);

  // A header the writer does not write (columns reordered).
  std::ofstream(run / "trajectory.csv") << "t,lyapunov_ratio,H,p1x,p1y,s1x,s1y\n0,1,2,3,4,5,6\n";
  EXPECT_NE(LoadError(run).find("trajectory.csv: header must be"), std::string::npos)
      << LoadError(run);
}

// A number beyond the double range in summary.json is a RunDirError, not the
// JSON library's out_of_range (found by tests/fuzz/fuzz_run_dir).
TEST(LoadRunDirTest, NumberOverflowInSummaryIsARunDirError) {
  ScratchDir scratch;
  const fs::path run = scratch.path() / "run";
  fs::create_directories(run);
  fs::copy_file(SharedRunDir() / "trajectory.csv", run / "trajectory.csv");
  std::ofstream(run / "summary.json") << R"({"status": "converged", "t_final": 1e999})";
  EXPECT_NE(LoadError(run).find("summary.json: invalid JSON"), std::string::npos) << LoadError(run);
}

// The reader takes exactly the keys the writer writes: the gains under
// scenario.agents / scenario.adversaries and one sigma per adversary.
TEST(LoadRunDirTest, RejectsKeysTheWriterDoesNotWrite) {
  ScratchDir scratch;
  const fs::path gain_elsewhere = EditedRunDir(scratch, [](nlohmann::json& summary) {
    summary["k_p"] = summary["scenario"]["agents"]["gain"];
    summary["scenario"]["agents"].erase("gain");
  });
  EXPECT_NE(LoadError(gain_elsewhere).find("scenario.agents.gain"), std::string::npos)
      << LoadError(gain_elsewhere);

  // A gain the writer never writes (found by tests/fuzz/fuzz_run_dir).
  ScratchDir scratch_gain;
  const fs::path negative_gain = EditedRunDir(scratch_gain, [](nlohmann::json& summary) {
    summary["scenario"]["adversaries"]["gain"] = -1.0;
  });
  EXPECT_NE(LoadError(negative_gain).find("must be > 0"), std::string::npos)
      << LoadError(negative_gain);

  ScratchDir scratch2;
  const fs::path scalar_sigma = EditedRunDir(scratch2, [](nlohmann::json& summary) {
    summary["scenario"]["adversaries"]["sigma"] = 20.0;
  });
  EXPECT_NE(LoadError(scalar_sigma).find("scenario.adversaries.sigma"), std::string::npos)
      << LoadError(scalar_sigma);

  ScratchDir scratch3;
  const fs::path one_sigma = EditedRunDir(scratch3, [](nlohmann::json& summary) {
    summary["scenario"]["adversaries"]["sigma"] = {20.0};
  });
  EXPECT_NE(LoadError(one_sigma).find("has 1 values but trajectory.csv has 3"), std::string::npos)
      << LoadError(one_sigma);
}

// EvalJson and SummaryJson are the documented objects; summary.json's
// "final" is the EvalJson object.
TEST(RunDirectoryWriterTest, SummaryHoldsTheEvalObjectAndTheScenario) {
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(SharedRunDir() / "summary.json"));
  const RunData run = LoadRunDir(SharedRunDir());
  const GameEvaluation last = EvaluateGame(run.params, run.states.back());
  EXPECT_EQ(summary["final"], nlohmann::json::parse(EvalJson(run.states.back(), last)));
  EXPECT_EQ(summary["samples"], 61);
  EXPECT_EQ(summary["scenario"]["adversaries"]["sigma"].size(), 3u);
  EXPECT_EQ(summary["scenario"]["source"], "run_fixture.toml");
}

TEST(RunDirectoryWriterTest, TrajectoryCsvChecksTheStateSize) {
  std::vector<TrajectorySample> samples(1);
  samples[0].x = Eigen::VectorXd::Zero(6);
  EXPECT_THROW(TrajectoryCsv(samples, 1, 1), std::invalid_argument);
  EXPECT_EQ(TrajectoryCsv({}, 1, 2), "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y,s2x,s2y\n");
}

}  // namespace
}  // namespace covgame
