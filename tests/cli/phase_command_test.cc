// `covgame phase` end to end: a tiny sweep run by the library, then the
// command drawing it (the figure files, their size, relative paths in the
// scripts, the one-line error), and a reduced sweep with the closed-form
// Hopf overlay checked against the 1-D game's closed forms.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/experiments/sweep.h"
#include "covgame/game/reduced_game.h"
#include "covgame/render/phase_figure.h"
#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::PngSize;
using testing::Quoted;
using testing::ReadFile;
using testing::RunShell;

const std::string kExamples = std::string(COVGAME_SOURCE_DIR) + "/examples";

using PhaseDirTest = testing::NamedScratchDirTest;

// The data blocks of a gnuplot data file (separated by two blank lines;
// comments skipped): blocks[b][row][column].
std::vector<std::vector<std::vector<double>>> GnuplotBlocks(const fs::path& file) {
  std::istringstream text(ReadFile(file));
  std::vector<std::vector<std::vector<double>>> blocks(1);
  int blank = 0;
  for (std::string line; std::getline(text, line);) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> row;
    for (double v; fields >> v;) row.push_back(v);
    blocks.back().push_back(row);
  }
  return blocks;
}

// End to end: a 3 x 3 (gamma, sigma) sweep of the 3v3 case with short runs,
// then `covgame phase`; adversaries.gain comes from the sweep copy.
TEST_F(PhaseDirTest, PhaseCommandDrawsATinySweep) {
  const SweepSpec spec = ParseSweep(R"(
base = "paper_3v3_gamma3.toml"
task = "analyze"
[set]
simulation.t_end = 20.0
[grid]
agents.gain = [0.5, 2.0, 6.0]
adversaries.sigma = [15.0, 20.0, 25.0]
)",
                                    "tiny.toml",
                                    kExamples);
  SweepOptions options;
  SetThreadCount(2);
  ASSERT_TRUE(RunSweep(spec, (dir_ / "sweep").string(), options).sorted);

  const PhaseData data = LoadPhaseData(dir_ / "sweep", kGammaKey, "adversaries.sigma");
  ASSERT_EQ(data.points.size(), 9u);
  // k_s = 1 in the base: gamma equals the agents' gain, read from the row.
  EXPECT_DOUBLE_EQ(data.points[0].x, 0.5);
  EXPECT_DOUBLE_EQ(data.points[8].x, 6.0);
  EXPECT_DOUBLE_EQ(data.points[8].y, 25.0);

  const fs::path out = dir_ / "figures";
  const CommandResult run = RunShell(std::string(COVGAME_CLI_PATH) + " phase " +
                                     Quoted(dir_ / "sweep") + " --out " + Quoted(out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* name : {"phase.png", "phase.svg", "phase.gp", "phase.dat"}) {
    EXPECT_TRUE(fs::exists(out / name)) << name;
  }
  EXPECT_EQ(PngSize(out / "phase.png"), (std::array<int, 2>{kFigureWidthPx, kFigureHeightPx}));
  EXPECT_GT(fs::file_size(out / "phase.png"), 10u * 1024u);  // a blank 1050x780 PNG is ~5 KB
  // The scripts name files relative to their directory only.
  EXPECT_EQ(ReadFile(out / "phase.gp").find(dir_.string()), std::string::npos);

  // --format: only the images asked for (a PDF for a paper), script and data.
  const fs::path pdf_out = dir_ / "pdf";
  const CommandResult pdf =
      RunShell(std::string(COVGAME_CLI_PATH) + " phase " + Quoted(dir_ / "sweep") + " --out " +
               Quoted(pdf_out) + " --format pdf");
  ASSERT_EQ(pdf.exit_code, 0) << pdf.output;
  EXPECT_EQ(ReadFile(pdf_out / "phase.pdf").rfind("%PDF", 0), 0u);
  EXPECT_FALSE(fs::exists(pdf_out / "phase.png"));
  EXPECT_FALSE(fs::exists(pdf_out / "phase.svg"));
  EXPECT_TRUE(fs::exists(pdf_out / "phase.gp"));

  // Bad input: one line naming the file, exit 2.
  const CommandResult bad =
      RunShell(std::string(COVGAME_CLI_PATH) + " phase " + Quoted(dir_ / "nowhere"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("results.csv"), std::string::npos) << bad.output;
  EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
}

// A reduced (1-D game) sweep: phase defaults to the (epsilon, gamma) plane
// and overlays the closed-form Hopf curve and epsilon_c. The overlay data
// are checked against ReducedGame's closed forms on another interval (the
// curve depends on epsilon only), and the regimes against the curve.
TEST_F(PhaseDirTest, ReducedSweepDrawsTheAnalyticOverlay) {
  const SweepSpec spec = ParseSweep(R"(
task = "reduced"
[set]
simulation.t_end = 300.0
[grid]
epsilon = [0.8, 1.2, 2.0, 2.8]
gamma = [0.2, 0.5, 1.5, 2.5]
)",
                                    "reduced.toml",
                                    kExamples);
  SweepOptions options;
  SetThreadCount(2);
  ASSERT_TRUE(RunSweep(spec, (dir_ / "sweep").string(), options).sorted);

  const PhaseData data = LoadPhaseData(dir_ / "sweep", "", "");
  EXPECT_TRUE(data.reduced);
  EXPECT_EQ(data.x_key, kEpsilonKey);
  EXPECT_EQ(data.y_key, kGammaKey);
  ASSERT_EQ(data.points.size(), 16u);
  EXPECT_DOUBLE_EQ(data.points[0].x, 0.8);
  EXPECT_DOUBLE_EQ(data.points[0].y, 0.2);
  const double eps_c = EpsilonCritical();
  for (const PhasePoint& point : data.points) {
    SCOPED_TRACE("epsilon " + std::to_string(point.x) + " gamma " + std::to_string(point.y));
    if (point.x < eps_c) {
      EXPECT_EQ(point.regime, PhaseRegime::kConvergedNash);
      continue;
    }
    const double gamma_h = AnalyzeReducedGame(0.0, 1.0, 0.5 / point.x, 1.0, 1.0).gamma_hopf;
    if (point.y > 1.2 * gamma_h) {
      EXPECT_EQ(point.regime, PhaseRegime::kConvergedNotNash);
    } else if (point.y < 0.8 * gamma_h) {
      EXPECT_EQ(point.regime, PhaseRegime::kPeriodic);
    }
  }
  // sigma as an axis: derived from the sweep copy (not a column).
  const PhaseData sigma = LoadPhaseData(dir_ / "sweep", kEpsilonKey, "adversaries.sigma");
  EXPECT_DOUBLE_EQ(sigma.points[0].y, 1.0 / 0.8);  // [-1, 1]: sigma = 1 / epsilon

  const fs::path out = dir_ / "figures";
  const CommandResult run = RunShell(std::string(COVGAME_CLI_PATH) + " phase " +
                                     Quoted(dir_ / "sweep") + " --out " + Quoted(out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(PngSize(out / "phase.png"), (std::array<int, 2>{kFigureWidthPx, kFigureHeightPx}));
  const std::string script = ReadFile(out / "phase.gp");
  EXPECT_NE(script.find("phase_overlay.dat' index 0"), std::string::npos) << script;
  EXPECT_NE(script.find("phase_overlay.dat' index 1"), std::string::npos) << script;

  // phase_overlay.dat: block 0 (epsilon, gamma_H) from epsilon_c to the end
  // of the plotted epsilon range, block 1 the line epsilon = epsilon_c.
  const auto blocks = GnuplotBlocks(out / "phase_overlay.dat");
  ASSERT_EQ(blocks.size(), 2u);
  ASSERT_EQ(blocks[0].size(), static_cast<std::size_t>(kPhaseOverlaySamples));
  EXPECT_NEAR(blocks[0].front()[0], eps_c, 1e-15);
  EXPECT_NEAR(blocks[0].front()[1], 0.0, 1e-12);  // gamma_H(epsilon_c) = 0
  // The last epsilon is the right edge of the plot: 2.8 + half the spacing 0.4.
  EXPECT_NEAR(blocks[0].back()[0], 3.0, 1e-12);
  for (const std::size_t k : {std::size_t{57}, std::size_t{200}, blocks[0].size() - 1}) {
    const double eps = blocks[0][k][0];
    // On [0, 100]: sigma = 50 / epsilon, gains 2 and 3 (gamma_H does not
    // depend on them).
    const ReducedGameMidpoint mid = AnalyzeReducedGame(0.0, 100.0, 50.0 / eps, 2.0, 3.0);
    EXPECT_NEAR(blocks[0][k][1], mid.gamma_hopf, 1e-12 * std::max(1.0, mid.gamma_hopf)) << eps;
    EXPECT_NEAR(blocks[0][k][1],
                TruncatedNormalMoment(4, eps) / TruncatedNormalMoment(2, eps) - 1.0,
                1e-12);
  }
  EXPECT_NEAR(blocks[0].back()[1], AnalyzeReducedGame(-3.0, 3.0, 1.0, 1.0, 1.0).gamma_hopf, 1e-15);
  ASSERT_EQ(blocks[1].size(), 2u);
  EXPECT_NEAR(blocks[1][0][0], 1.368757, 1e-6);
  EXPECT_EQ(blocks[1][0][0], blocks[1][1][0]);
  EXPECT_LT(blocks[1][0][1], 0.2);
  EXPECT_GT(blocks[1][1][1], 2.5);

  // A planar sweep never gets the overlay.
  EXPECT_EQ(PhaseFigure(LoadPhaseData(dir_ / "sweep", kEpsilonKey, kGammaKey)).data_files.size(),
            2u);
  PhaseData planar = data;
  planar.reduced = false;
  EXPECT_EQ(PhaseFigure(planar).data_files.size(), 1u);
}

// A delayed reduced sweep in the (gamma, tau_p) plane: phase overlays the
// closed-form crossing delays tau_n(gamma) - tau_s (only the total delay
// enters) and the line gamma = gamma_H. The overlay is checked against
// ReducedGameDelayCrossings on a rescaled interval, and the simulated
// regimes against the critical delay tau_0(gamma).
TEST_F(PhaseDirTest, DelayedReducedSweepDrawsTheCrossingDelays) {
  constexpr double kTauS = 0.05;  // fixed adversaries' delay
  const SweepSpec spec = ParseSweep(R"(
task = "reduced"
[set]
epsilon = 2.0
adversaries.delay = 0.05
simulation.t_end = 400.0
[grid]
gamma = [0.5, 1.5, 3.0, 5.0]
agents.delay = [0.0, 0.1, 0.6, 1.0]
)",
                                    "reduced_delay.toml",
                                    kExamples);
  SweepOptions options;
  SetThreadCount(2);
  ASSERT_TRUE(RunSweep(spec, (dir_ / "sweep").string(), options).sorted);

  const PhaseData data = LoadPhaseData(dir_ / "sweep", kGammaKey, "agents.delay");
  ASSERT_EQ(data.points.size(), 16u);
  ASSERT_TRUE(data.reduced_common.has_value());
  EXPECT_EQ(data.reduced_common->tau_s, kTauS);
  EXPECT_TRUE(std::isnan(data.reduced_common->tau_p));  // swept
  // [-1, 1] at epsilon 2: sigma 0.5, k_s 1.
  const double gamma_h = AnalyzeReducedGame(-1.0, 1.0, 0.5, 1.0, 1.0).gamma_hopf;
  int checked = 0;
  for (const PhasePoint& point : data.points) {
    SCOPED_TRACE("gamma " + std::to_string(point.x) + " tau_p " + std::to_string(point.y));
    const double tau = point.y + kTauS;
    if (point.x < gamma_h) {
      EXPECT_EQ(point.regime, PhaseRegime::kPeriodic);  // unstable at every delay
      ++checked;
      continue;
    }
    const double tau_0 = ReducedGameDelayCrossings(-1.0, 1.0, 0.5, point.x, 1.0, 1).critical_delay;
    if (tau < 0.8 * tau_0) {
      EXPECT_EQ(point.regime, PhaseRegime::kConvergedNotNash);  // epsilon > epsilon_c
      ++checked;
    } else if (tau > 1.2 * tau_0) {
      EXPECT_EQ(point.regime, PhaseRegime::kPeriodic);
      ++checked;
    }
  }
  EXPECT_GE(checked, 14);

  const fs::path out = dir_ / "figures";
  const CommandResult run =
      RunShell(std::string(COVGAME_CLI_PATH) + " phase " + Quoted(dir_ / "sweep") + " --out " +
               Quoted(out) + " --x gamma --y agents.delay");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(PngSize(out / "phase.png"), (std::array<int, 2>{kFigureWidthPx, kFigureHeightPx}));
  const std::string script = ReadFile(out / "phase.gp");
  EXPECT_NE(script.find("phase_overlay.dat' index 0 using 1:2"), std::string::npos) << script;
  EXPECT_NE(script.find("phase_overlay.dat' index 1"), std::string::npos) << script;
  // tau_1 ~ 6 lies above the plotted delays: not drawn, not in the legend.
  EXPECT_EQ(script.find("using 1:3"), std::string::npos) << script;
  EXPECT_EQ(script.find("further crossings"), std::string::npos) << script;
  PhaseData taller = data;
  taller.points.back().y = 8.0;  // the plotted delays now reach tau_1 and tau_2 (above 5.6)
  const std::string tall_script = PhaseFigure(taller).script;
  EXPECT_NE(tall_script.find("using 1:3"), std::string::npos) << tall_script;
  EXPECT_NE(tall_script.find("further crossings"), std::string::npos) << tall_script;

  // Block 0: gamma tau_0 tau_1 tau_2 (each minus tau_s) from gamma_H to the
  // plot's right edge 5 + 0.5 (half the smallest spacing, 1.5 - 0.5).
  const auto blocks = GnuplotBlocks(out / "phase_overlay.dat");
  ASSERT_EQ(blocks.size(), 2u);
  ASSERT_EQ(blocks[0].size(), static_cast<std::size_t>(kPhaseOverlaySamples));
  EXPECT_NEAR(blocks[0].front()[0], gamma_h, 1e-8);
  EXPECT_NEAR(blocks[0].front()[1], -kTauS, 1e-6);  // tau_0 -> 0 as gamma -> gamma_H
  EXPECT_NEAR(blocks[0].back()[0], 5.5, 1e-12);
  for (const std::size_t k : {std::size_t{1}, std::size_t{150}, blocks[0].size() - 1}) {
    const double gamma = blocks[0][k][0];
    ASSERT_EQ(blocks[0][k].size(), 1u + kPhaseDelayCrossings);
    // The same epsilon on [0, 100] (sigma 25): the delays depend on epsilon,
    // gamma and k_s only (to rounding of the moments: 1e-12).
    const ReducedDelayCrossings c =
        ReducedGameDelayCrossings(0.0, 100.0, 25.0, gamma, 1.0, kPhaseDelayCrossings);
    for (int n = 0; n < kPhaseDelayCrossings; ++n) {
      EXPECT_NEAR(blocks[0][k][1 + n] + kTauS, c.tau[n], 1e-12 * std::max(1.0, c.tau[n]))
          << gamma << " " << n;
    }
  }
  ASSERT_EQ(blocks[1].size(), 2u);
  EXPECT_NEAR(blocks[1][0][0], gamma_h, 1e-12);

  // No overlay when the other delay varies too, or epsilon does.
  PhaseData varied = data;
  varied.reduced_common->tau_s = NAN;
  EXPECT_EQ(PhaseFigure(varied).data_files.size(), 1u);
  varied.reduced_common.reset();
  EXPECT_EQ(PhaseFigure(varied).data_files.size(), 1u);
}

}  // namespace
}  // namespace covgame
