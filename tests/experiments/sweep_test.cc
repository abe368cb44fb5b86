// Tests of sweeps (sweep.h): the grid/list expansion, seeded random teams,
// thread-count independence, and resume after a kill.
#include "covgame/experiments/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/run_directory.h"
#include "support/paper_cases.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

const std::string& kExamples = testing::kExamplesDir;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

class SweepDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("covgame_sweep_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    SetThreadCount(0);
  }
  fs::path dir_;
};

TEST_F(SweepDirTest, ResultsIndependentOfThreadCount) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  SweepOptions options;
  SetThreadCount(1);
  const SweepSummary one = RunSweep(spec, (dir_ / "t1").string(), options);
  SetThreadCount(2);
  const SweepSummary two = RunSweep(spec, (dir_ / "t2").string(), options);
  EXPECT_TRUE(one.sorted);
  EXPECT_TRUE(two.sorted);
  EXPECT_EQ(one.completed, 12);
  const std::string a = ReadFile(dir_ / "t1" / "results.csv");
  const std::string b = ReadFile(dir_ / "t2" / "results.csv");
  EXPECT_EQ(a, b);
  // Header + 12 rows, every row a finished run.
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 13);
  EXPECT_EQ(a.find(",failed,"), std::string::npos) << a;
}

TEST_F(SweepDirTest, ResumeAfterKillMidLineNeitherRedoesNorLosesRows) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  SweepOptions options;
  SetThreadCount(2);
  RunSweep(spec, (dir_ / "full").string(), options);
  const std::string full = ReadFile(dir_ / "full" / "results.csv");

  // A killed sweep: the header, rows 7, 2, 10 (completion order) and half of
  // row 5 without its newline.
  std::vector<std::string> lines;
  std::istringstream in(full);
  for (std::string line; std::getline(in, line);) lines.push_back(line + "\n");
  ASSERT_EQ(lines.size(), 13u);
  const std::string killed = lines[0] + lines[1 + 7] + lines[1 + 2] + lines[1 + 10] +
                             lines[1 + 5].substr(0, lines[1 + 5].size() / 2);
  fs::create_directories(dir_ / "killed");
  WriteFile(dir_ / "killed" / "results.csv", killed);

  // Without --resume the existing file is refused.
  EXPECT_THROW(RunSweep(spec, (dir_ / "killed").string(), options), OutputError);

  options.resume = true;
  const SweepSummary resumed = RunSweep(spec, (dir_ / "killed").string(), options);
  EXPECT_EQ(resumed.skipped, 3);
  EXPECT_EQ(resumed.completed, 9);  // 12 - 3: row 5 (truncated) is redone
  EXPECT_TRUE(resumed.sorted);
  EXPECT_EQ(ReadFile(dir_ / "killed" / "results.csv"), full);

  // Resuming a complete sweep runs nothing and keeps the file.
  const SweepSummary again = RunSweep(spec, (dir_ / "killed").string(), options);
  EXPECT_EQ(again.completed, 0);
  EXPECT_EQ(ReadFile(dir_ / "killed" / "results.csv"), full);
}

TEST_F(SweepDirTest, ResumeRefusesAFileFromAChangedSweep) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  SweepOptions options;
  RunSweep(spec, dir_.string(), options);
  std::string changed_text = testing::kSmallSweepText;
  changed_text.replace(changed_text.find("[1.0, 2.0, 3.0]"), 15, "[1.0, 2.5, 3.0]");
  const SweepSpec changed = ParseSweep(changed_text, "test.toml", kExamples);
  options.resume = true;
  EXPECT_THROW(RunSweep(changed, dir_.string(), options), ScenarioError);
}

TEST_F(SweepDirTest, CancelledSweepKeepsOnlyFinishedRows) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  SweepOptions options;
  SetThreadCount(1);
  int polls = 0;
  // Cancel after a few polls: some runs finish, the rest are not recorded.
  options.cancel = [&polls] { return ++polls > 200; };
  const SweepSummary partial = RunSweep(spec, dir_.string(), options);
  EXPECT_FALSE(partial.sorted);
  EXPECT_LT(partial.completed, 12);
  const std::string text = ReadFile(dir_ / "results.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + partial.completed);
  EXPECT_EQ(text.find("interrupted"), std::string::npos);
}

// Task analyze on the paper's 3v3 base (fixed positions), sigma = 20, at
// three gains. The equilibrium x* solves C(x) = X, which does not involve
// k_p or k_s, so every run that finds the same x* must report the same Nash
// class and the same Hopf gamma whatever its own gain; and a run that
// converged at gamma must have a stable equilibrium there, i.e. lie on the
// stable side of the (first) Hopf crossing.
TEST_F(SweepDirTest, AnalyzeTaskFillsNashAndHopfColumnsConsistently) {
  const char* text = R"(
base = "paper_3v3_gamma3.toml"
task = "analyze"
[set]
simulation.t_end = 60.0
[grid]
agents.gain = [0.5, 3.0, 6.0]
)";
  const SweepSpec spec = ParseSweep(text, "test.toml", kExamples);
  ASSERT_EQ(spec.task, SweepTask::kAnalyze);
  std::vector<SweepRunResult> rows;
  for (int i = 0; i < spec.size(); ++i) rows.push_back(*RunSweepRun(spec, i));
  for (const SweepRunResult& row : rows) {
    SCOPED_TRACE("run " + std::to_string(row.index) + " status " + row.status + " " + row.reason);
    ASSERT_FALSE(row.nash_class.empty());
    EXPECT_TRUE(row.nash_class == "local_nash" || row.nash_class == "not_nash" ||
                row.nash_class == "degenerate");
    ASSERT_TRUE(row.hopf_gamma.has_value());
  }
  // Relative agreement of the gamma-independent columns between runs: the
  // Hopf gamma is located to kBifurcationGammaTolerance (1e-10 absolute) at
  // equilibria that agree to Newton's 1e-10 residual; 1e-6 leaves margin for
  // the conditioning of the crossing.
  constexpr double kSameEquilibrium = 1e-6;
  for (const SweepRunResult& row : rows) {
    EXPECT_EQ(row.nash_class, rows[0].nash_class);
    EXPECT_NEAR(*row.hopf_gamma, *rows[0].hopf_gamma, kSameEquilibrium * *rows[0].hopf_gamma);
  }
  // gamma = 6 lies on the stable side (gamma > gamma_H): it neither cycles
  // nor fails. (By t = 60 it has not reached converge_tol = 1e-9, so its
  // status is t_end; measured.)
  EXPECT_LT(*rows[2].hopf_gamma, 6.0);
  EXPECT_NE(rows[2].status, "periodic");
  EXPECT_NE(rows[2].status, "failed");
  // gamma = 0.5 lies on the unstable side: it cannot have converged.
  EXPECT_NE(rows[0].status, "converged");

  // Thread-count independence and the sweep copy, as for simulate.
  SweepOptions options;
  SetThreadCount(1);
  RunSweep(spec, (dir_ / "t1").string(), options);
  SetThreadCount(2);
  RunSweep(spec, (dir_ / "t2").string(), options);
  EXPECT_EQ(ReadFile(dir_ / "t1" / "results.csv"), ReadFile(dir_ / "t2" / "results.csv"));
  const SweepSpec copy = LoadSweep((dir_ / "t1" / "sweep.toml").string());
  EXPECT_EQ(copy.keys, spec.keys);
  EXPECT_EQ(copy.values, spec.values);
  EXPECT_EQ(copy.task, SweepTask::kAnalyze);
  EXPECT_EQ(copy.fixed, spec.fixed);
}

// The sweep integrates with SimulationOptions::sample_payoff = false, which
// skips the payoff of every output sample. Its rows must equal what
// Simulate() with the payoff gives: a periodic run (H_min/H_max come from the
// recomputed orbit), a converged one and one that ends at t_end.
TEST(SweepRunTest, RowsEqualThoseOfSimulate) {
  const SweepSpec spec = ParseSweep(R"(
base = "paper_3v3_gamma1.toml"
[set]
simulation.converge_tol = 1e-6
[[runs]]
agents.gain = 1.0
adversaries.sigma = 20.0
[[runs]]
agents.gain = 3.0
adversaries.sigma = 20.0
[[runs]]
agents.gain = 2.0
adversaries.sigma = 12.0
)",
                                    "test.toml",
                                    kExamples);
  std::set<std::string> statuses;
  for (int i = 0; i < spec.size(); ++i) {
    const SweepRunResult row = *RunSweepRun(spec, i);
    const Scenario scenario = BuildRunScenario(spec, i);
    SimulationOptions options = scenario.simulation;
    options.detect_cycles = true;
    const SimulationResult run = Simulate(scenario.params, scenario.initial, options);
    SCOPED_TRACE("run " + std::to_string(i) + " " + row.status);
    statuses.insert(row.status);
    EXPECT_EQ(row.status, ToString(run.status));
    EXPECT_EQ(row.t_final, run.t_final);
    EXPECT_EQ(row.field_evaluations, run.field_evaluations);
    EXPECT_EQ(*row.final_H, run.samples.back().H);
    ASSERT_EQ(row.period.has_value(), run.cycle.has_value());
    if (run.cycle) {
      EXPECT_EQ(*row.period, run.cycle->period);
      EXPECT_EQ(*row.amplitude_max, run.cycle->amplitude.maxCoeff());
      EXPECT_EQ(*row.H_min, run.cycle->H_min);
      EXPECT_EQ(*row.H_max, run.cycle->H_max);
    }
  }
  EXPECT_EQ(statuses, (std::set<std::string>{"periodic", "converged", "t_end"}));
}

// keep_runs = true: each run also writes its run directory, DIR/runs/<index>
// zero-padded, holding the same simulation as the row (same end time,
// evaluations and final H), readable by LoadRunDir (so plot, animate and
// view open it); without it there is no runs/ directory. Both the rows and
// the kept runs are those of the plain simulation of the run's scenario.
TEST_F(SweepDirTest, KeepRunsWritesEveryRunDirectory) {
  const char* text = R"(
base = "paper_3v3_gamma1.toml"
keep_runs = true
[set]
simulation.t_end = 30.0
[grid]
agents.gain = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0]
)";
  const SweepSpec spec = ParseSweep(text, "keep.toml", kExamples);
  ASSERT_TRUE(spec.keep_runs);
  SweepOptions options;
  SetThreadCount(2);
  ASSERT_TRUE(RunSweep(spec, (dir_ / "kept").string(), options).sorted);
  EXPECT_EQ(SweepRunDirectory("d", spec, 3), (fs::path("d") / "runs" / "03").string());
  const std::string results = ReadFile(dir_ / "kept" / "results.csv");
  for (int i = 0; i < spec.size(); ++i) {
    SCOPED_TRACE("run " + std::to_string(i));
    const fs::path run_dir = SweepRunDirectory((dir_ / "kept").string(), spec, i);
    for (const char* name : {"trajectory.csv", "path.csv", "summary.json"}) {
      EXPECT_TRUE(fs::exists(run_dir / name)) << run_dir / name;
    }
    const RunData data = LoadRunDir(run_dir);
    const SweepRunResult row = *RunSweepRun(spec, i);
    EXPECT_EQ(data.t.back(), row.t_final);
    EXPECT_EQ(data.H.back(), *row.final_H);
    EXPECT_FALSE(data.path_t.empty());
    EXPECT_DOUBLE_EQ(data.params.k_p, 1.0 + i);
    // The row in results.csv is the row of the run that was kept.
    EXPECT_NE(results.find("\n" + SweepCsvRow(spec, row)), std::string::npos);
  }
  // Without keep_runs, nothing but the results.
  SweepSpec plain = spec;
  plain.keep_runs = false;
  ASSERT_TRUE(RunSweep(plain, (dir_ / "plain").string(), options).sorted);
  EXPECT_FALSE(fs::exists(dir_ / "plain" / "runs"));
  EXPECT_EQ(ReadFile(dir_ / "plain" / "results.csv"), results);
}

// ------------------------------------------------------ task = "reduced" --

// The 1-D game on [-1, 1]: at epsilon = 2 the Hopf threshold is
// gamma_H = mu4/mu2 - 1 = 0.8303 (docs/bifurcation.md, AUTO-07p agrees to
// 1e-9) and the bifurcation is supercritical (l1 < 0): stable cycles for
// gamma < gamma_H, a stable midpoint above. At epsilon = 1 < epsilon_c the
// midpoint is a local Nash equilibrium, stable for every gamma.
const char* kReducedText = R"(
task = "reduced"
[set]
simulation.t_end = 400.0
[grid]
epsilon = [1.0, 2.0, 3.0]
gamma = [0.3, 0.6, 1.2, 2.0]
)";

// AUTO-07p's Hopf point of the 1-D game at epsilon = 2 (docs/bifurcation.md),
// located to about 1e-9.
constexpr double kHopfGammaAtEpsilon2 = 0.8303134639;
constexpr double kAutoAccuracy = 2e-9;
// Two evaluations of one closed form through different call paths.
constexpr double kSameClosedForm = 1e-14;

TEST_F(SweepDirTest, ReducedRunsMatchTheClosedFormRegimes) {
  const SweepSpec spec = ParseSweep(kReducedText, "reduced.toml", kExamples);
  std::vector<SweepRunResult> rows;
  for (int i = 0; i < spec.size(); ++i) rows.push_back(*RunSweepRun(spec, i));
  const double eps_c = EpsilonCritical();
  for (const SweepRunResult& row : rows) {
    const ReducedRun run = BuildReducedRun(spec, row.index);
    // The Hopf threshold gamma_H = mu4/mu2 - 1 from the truncated moments
    // directly, not through AnalyzeReducedGame (which the run itself calls).
    const double gamma_hopf =
        TruncatedNormalMoment(4, run.epsilon()) / TruncatedNormalMoment(2, run.epsilon()) - 1.0;
    SCOPED_TRACE("epsilon " + std::to_string(run.epsilon()) + " gamma " +
                 std::to_string(run.gamma()) + ": " + row.status + " " + row.reason);
    EXPECT_TRUE(row.reason.empty());
    EXPECT_GT(row.field_evaluations, 0);
    ASSERT_TRUE(row.final_H.has_value());
    if (run.epsilon() < eps_c) {
      // Below epsilon_c: local Nash, no Hopf point, converges for every gamma.
      EXPECT_EQ(row.nash_class, "local_nash");
      EXPECT_FALSE(row.hopf_gamma.has_value());
      EXPECT_EQ(row.status, "converged");
    } else {
      EXPECT_EQ(row.nash_class, "not_nash");
      ASSERT_TRUE(row.hopf_gamma.has_value());
      // Both are a ratio of the same two moments: a few ulps apart at most.
      EXPECT_NEAR(*row.hopf_gamma, gamma_hopf, kSameClosedForm * gamma_hopf);
      if (run.epsilon() == 2.0) {
        EXPECT_NEAR(*row.hopf_gamma, kHopfGammaAtEpsilon2, kAutoAccuracy);
      }
      if (run.gamma() > 1.2 * gamma_hopf) {
        EXPECT_EQ(row.status, "converged");  // clearly above gamma_H: stable midpoint
        EXPECT_FALSE(row.period.has_value());
      } else if (run.gamma() < 0.8 * gamma_hopf) {
        EXPECT_EQ(row.status, "periodic");  // clearly below: the stable cycle
        ASSERT_TRUE(row.period.has_value());
        ASSERT_TRUE(row.amplitude_max.has_value());
        EXPECT_GT(*row.amplitude_max, 0.01);
        EXPECT_LE(*row.H_min, *row.H_max);
      }
    }
  }
  // epsilon = 2, gamma = 0.6 lies below gamma_H = 0.8303: a cycle whose
  // period is that of the shooting solution near there (docs/bifurcation.md:
  // T = 9.4749 at gamma = 0.6396, 8.35 at 0.7953; T grows as gamma falls).
  const SweepRunResult& cycle = rows[5];
  ASSERT_EQ(cycle.status, "periodic");
  EXPECT_GT(*cycle.period, 9.4749);
  EXPECT_LT(*cycle.period, 12.2);

  SweepOptions options;
  SetThreadCount(1);
  RunSweep(spec, (dir_ / "t1").string(), options);
  SetThreadCount(2);
  RunSweep(spec, (dir_ / "t2").string(), options);
  const std::string one = ReadFile(dir_ / "t1" / "results.csv");
  EXPECT_EQ(one, ReadFile(dir_ / "t2" / "results.csv"));
  EXPECT_EQ(one.substr(0, one.find('\n')),
            "index,epsilon,gamma,status,t_final,period,amplitude_max,H_min,H_max,final_H,"
            "field_evaluations,nash_class,hopf_gamma,reason");
  // The sweep copy loads (no base) and gives the same runs.
  const SweepSpec copy = LoadSweep((dir_ / "t1" / "sweep.toml").string());
  EXPECT_EQ(copy.task, SweepTask::kReduced);
  EXPECT_EQ(copy.values, spec.values);
  EXPECT_TRUE(copy.base_path.empty());
}

}  // namespace
}  // namespace covgame
