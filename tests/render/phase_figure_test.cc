// Tests of phase diagrams (phase.h): the regime classification, reading a
// sweep's results.csv (columns and the sweep copy for unswept keys), and the
// `covgame phase` command end to end on a tiny sweep.
#include "covgame/render/phase_figure.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/experiments/sweep.h"
#include "covgame/game/reduced_game.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = std::string(COVGAME_SOURCE_DIR) + "/examples";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Width and height from a PNG's IHDR chunk; {-1, -1} if it is not a PNG.
std::array<int, 2> PngSize(const fs::path& path) {
  const std::string bytes = ReadFile(path);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return {-1, -1};
  }
  auto be32 = [&](std::size_t at) {
    int value = 0;
    for (std::size_t k = 0; k < 4; ++k)
      value = (value << 8) | static_cast<unsigned char>(bytes[at + k]);
    return value;
  };
  return {be32(16), be32(20)};
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CommandResult RunShell(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string Quoted(const fs::path& path) { return "'" + path.string() + "'"; }

class PhaseDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("covgame_phase_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    SetThreadCount(0);
  }
  fs::path dir_;
};

TEST(ClassifyRegimeTest, StatusAndNashClassGiveTheRegime) {
  EXPECT_EQ(ClassifyRegime("converged", "local_nash"), PhaseRegime::kConvergedNash);
  EXPECT_EQ(ClassifyRegime("converged", "not_nash"), PhaseRegime::kConvergedNotNash);
  // Degenerate: the strict second-order test fails, so not (strictly) Nash.
  EXPECT_EQ(ClassifyRegime("converged", "degenerate"), PhaseRegime::kConvergedNotNash);
  EXPECT_EQ(ClassifyRegime("converged", ""), PhaseRegime::kConvergedUnknown);
  // A cycle is periodic whatever the class of the equilibrium inside it.
  EXPECT_EQ(ClassifyRegime("periodic", "not_nash"), PhaseRegime::kPeriodic);
  EXPECT_EQ(ClassifyRegime("periodic", ""), PhaseRegime::kPeriodic);
  for (const char* status : {"t_end", "failed", "invalid", ""}) {
    EXPECT_EQ(ClassifyRegime(status, "local_nash"), PhaseRegime::kOther) << status;
  }
}

// Synthetic results.csv: gamma from two columns, or from one column and the
// sweep copy; rows in completion order come back sorted by index.
TEST_F(PhaseDirTest, LoadsSyntheticRowsAndComputesGamma) {
  const std::string header =
      "index,adversaries.gain,adversaries.sigma,agents.gain,status,t_final,period,amplitude_max,"
      "H_min,H_max,final_H,field_evaluations,nash_class,hopf_gamma,reason\n";
  WriteFile(dir_ / "results.csv",
            header + "1,2,20,3,periodic,9,4,1,1,2,1,10,not_nash,1.7,\n" +
                "0,2,10,1,converged,5,,,,,1,10,local_nash,,\n" +
                "2,4,30,2,failed,1,,,,,,10,,,\"left, the domain\"\n");
  const PhaseData data = LoadPhaseData(dir_, kGammaKey, "adversaries.sigma");
  ASSERT_EQ(data.points.size(), 3u);
  EXPECT_EQ(data.points[0].index, 0);
  EXPECT_DOUBLE_EQ(data.points[0].x, 0.5);
  EXPECT_DOUBLE_EQ(data.points[0].y, 10.0);
  EXPECT_EQ(data.points[0].regime, PhaseRegime::kConvergedNash);
  EXPECT_DOUBLE_EQ(data.points[1].x, 1.5);
  EXPECT_EQ(data.points[1].regime, PhaseRegime::kPeriodic);
  EXPECT_DOUBLE_EQ(data.points[2].x, 0.5);
  EXPECT_EQ(data.points[2].regime, PhaseRegime::kOther);
  EXPECT_EQ(data.count[static_cast<int>(PhaseRegime::kConvergedNash)], 1);
  EXPECT_EQ(data.count[static_cast<int>(PhaseRegime::kConvergedUnknown)], 0);

  // The figure plots only the regimes present.
  const GnuplotFigure figure = PhaseFigure(data);
  EXPECT_NE(figure.script.find("local Nash (1)"), std::string::npos);
  EXPECT_EQ(figure.script.find("not analysed"), std::string::npos);
}

TEST_F(PhaseDirTest, BadInputThrowsRunDirErrorNamingTheFile) {
  EXPECT_THROW(LoadPhaseData(dir_, kGammaKey, "adversaries.sigma"), RunDirError);  // missing
  WriteFile(dir_ / "results.csv", "not,a,sweep\n1,2,3\n");
  try {
    LoadPhaseData(dir_, kGammaKey, "adversaries.sigma");
    FAIL() << "no error";
  } catch (const RunDirError& error) {
    EXPECT_NE(std::string(error.what()).find("results.csv"), std::string::npos) << error.what();
  }
  const std::string header = "index,agents.gain,status,nash_class\n";
  WriteFile(dir_ / "results.csv", header + "0,abc,converged,\n");
  EXPECT_THROW(LoadPhaseData(dir_, "agents.gain", "agents.gain"), RunDirError);  // not a number
  WriteFile(dir_ / "results.csv", header + "0,1,converged\n");
  EXPECT_THROW(LoadPhaseData(dir_, "agents.gain", "agents.gain"), RunDirError);  // truncated row
  WriteFile(dir_ / "results.csv", header + "0,1,converged,\n");
  // gamma needs adversaries.gain: no column and no sweep copy.
  EXPECT_THROW(LoadPhaseData(dir_, kGammaKey, "agents.gain"), RunDirError);
  EXPECT_THROW(LoadPhaseData(dir_, "bogus.key", "agents.gain"), RunDirError);
}

// An axis without data: an empty cell of the axis column is an error naming
// the column; an axis with one value in every run is drawn with a warning
// naming the key.
TEST_F(PhaseDirTest, AxesWithoutDataAreNamed) {
  const std::string header =
      "index,adversaries.gain,adversaries.sigma,agents.gain,status,t_final,period,amplitude_max,"
      "H_min,H_max,final_H,field_evaluations,nash_class,hopf_gamma,reason\n";
  WriteFile(dir_ / "results.csv",
            header + "0,1,20,1,t_end,9,,,,,1,10,,,\n" + "1,1,30,3,converged,5,,,,,1,10,,,\n");
  try {
    LoadPhaseData(dir_, "period", "adversaries.sigma");
    FAIL() << "no error for an empty axis column";
  } catch (const RunDirError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("column 'period' is empty"), std::string::npos) << message;
    EXPECT_NE(message.find("--x"), std::string::npos) << message;
  }
  const PhaseData data = LoadPhaseData(dir_, "adversaries.gain", "adversaries.sigma");
  ASSERT_EQ(data.warnings.size(), 1u);
  EXPECT_NE(data.warnings[0].find("--x adversaries.gain: every run has adversaries.gain = 1"),
            std::string::npos)
      << data.warnings[0];
  EXPECT_TRUE(LoadPhaseData(dir_, kGammaKey, "adversaries.sigma").warnings.empty());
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
  std::istringstream overlay(ReadFile(out / "phase_overlay.dat"));
  std::vector<std::vector<std::array<double, 2>>> blocks(1);
  int blank = 0;
  for (std::string line; std::getline(overlay, line);) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    std::istringstream fields(line);
    std::array<double, 2> point{};
    fields >> point[0] >> point[1];
    blocks.back().push_back(point);
  }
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

}  // namespace
}  // namespace covgame
