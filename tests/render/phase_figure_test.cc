// Tests of phase diagrams (phase_figure.h): the regime classification and
// reading a sweep's results.csv (columns and the sweep copy for unswept
// keys). The `covgame phase` command end to end: tests/cli/phase_command_test.cc.
#include "covgame/render/phase_figure.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "covgame/common/threads.h"
#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

using PhaseDirTest = testing::NamedScratchDirTest;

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
  // The key is set in the terminal's font like every other figure's (it was
  // ',16' against the 22 of the axes, too small to read).
  const size_t key = figure.script.rfind("\nset key ");  // the figure's own, after the house one
  ASSERT_NE(key, std::string::npos);
  const std::string key_line =
      figure.script.substr(key + 1, figure.script.find('\n', key + 1) - key - 1);
  EXPECT_EQ(key_line.find("font"), std::string::npos) << key_line;
  EXPECT_NE(key_line.find("outside below"), std::string::npos) << key_line;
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

}  // namespace
}  // namespace covgame
