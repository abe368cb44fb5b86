// The figures of a run (covgame/render/run_figures.h): the display
// numerics (subsampling, the density grid, centroid distances) and the
// static figures rendered by gnuplot.
#include "covgame/render/run_figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::Installed;
using testing::PngSize;
using testing::ReadFile;
using testing::ScratchDir;
using testing::SharedRunDir;

TEST(SubsampleIndicesTest, KeepsEndsAndIsIncreasing) {
  for (int size : {1, 2, 5, 600, 601, 10007}) {
    for (int max_count : {2, 3, 600}) {
      const std::vector<int> indices = SubsampleIndices(size, max_count);
      ASSERT_FALSE(indices.empty());
      EXPECT_EQ(indices.front(), 0);
      EXPECT_EQ(indices.back(), size - 1);
      EXPECT_LE(static_cast<int>(indices.size()), std::max(max_count, 1));
      for (size_t k = 1; k < indices.size(); ++k) EXPECT_LT(indices[k - 1], indices[k]);
      if (size <= max_count) {
        EXPECT_EQ(static_cast<int>(indices.size()), size);
      }
    }
  }
}

TEST(RiskDensityGridTest, MaskedOutsideAndIntegratesToTheGaussianMass) {
  // A wide square with one narrow Gaussian in the middle: the midpoint sum
  // must give the Gaussian's total mass 1 (its mass outside the square is
  // below exp(-50^2/2); the midpoint rule error at h = sigma / 20 is ~1e-4).
  GameParameters square{ConvexPolygon({{0, 0}, {100, 0}, {100, 100}, {0, 100}}), 1.0, 1.0, {5.0}};
  const DensityGrid grid = RiskDensityGrid(square, {Vec2(50, 50)}, 400, 400);
  double integral = 0.0;
  for (double v : grid.value) integral += v * grid.dx * grid.dy;
  EXPECT_NEAR(integral, 1.0, 1e-3);

  // Triangle: grid points above the diagonal are outside and NaN.
  GameParameters triangle{ConvexPolygon({{0, 0}, {10, 0}, {0, 10}}), 1.0, 1.0, {3.0}};
  const DensityGrid masked = RiskDensityGrid(triangle, {Vec2(2, 2)}, 10, 10);
  EXPECT_TRUE(std::isnan(masked.value[9 * 10 + 9]));  // near (10, 10)
  EXPECT_GT(masked.value[0], 0.0);                    // near (0, 0)
}

TEST(CentroidDistancesTest, DistancesShrinkTowardsTheCentroidsWhenAgentsDominate) {
  // gamma = k_p / k_s = 3 converges to a fixed configuration (paper, Fig.
  // distance): the last distances are far below the first ones.
  std::string scenario = testing::kShortScenario;
  scenario.replace(scenario.find("gain = 1.0"), 10, "gain = 3.0");
  scenario.replace(scenario.find("t_end = 30.0"), 12, "t_end = 80.0");
  ScratchDir scratch;
  testing::WriteRunDir(scratch.path(), scenario.c_str());
  const RunData run = LoadRunDir(scratch.path());
  const CentroidDistances distances = ComputeCentroidDistances(run, 50);
  ASSERT_EQ(distances.t.size(), 50u);
  for (int i = 0; i < run.M(); ++i) {
    EXPECT_LT(distances.agent[static_cast<size_t>(i)].back(),
              0.1 * distances.agent[static_cast<size_t>(i)].front())
        << "agent " << i;
  }
}

// The name prefixes every file of the figure and the title goes above the
// plot; nothing else in the script depends on them.
TEST(TrajectoriesFigureTest, NameAndTitleAreTheFigures) {
  const RunData run = LoadRunDir(SharedRunDir());
  const GnuplotFigure plain = TrajectoriesFigure(run, 20);
  const GnuplotFigure named = TrajectoriesFigure(run, 20, "nash_a", "(a) {/:Italic σ} = 20");
  EXPECT_EQ(plain.name, "trajectories");
  EXPECT_EQ(named.name, "nash_a");
  ASSERT_EQ(named.data_files.size(), plain.data_files.size());
  for (size_t k = 0; k < named.data_files.size(); ++k) {
    EXPECT_EQ(named.data_files[k].first.rfind("nash_a_", 0), 0u) << named.data_files[k].first;
    EXPECT_EQ(named.data_files[k].second, plain.data_files[k].second);
  }
  EXPECT_EQ(plain.script.find("set title"), std::string::npos);
  EXPECT_NE(named.script.find("set title \"(a) {/:Italic σ} = 20\""), std::string::npos);
  EXPECT_NE(named.script.find("set output 'nash_a.png'"), std::string::npos);
  EXPECT_EQ(named.script.find("trajectories."), std::string::npos);
  EXPECT_EQ(named.script.find("trajectories_"), std::string::npos);
}

TEST(WritePlotsTest, WritesPngSvgScriptsAndData) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ScratchDir scratch;
  const RunData run = LoadRunDir(SharedRunDir());
  PlotOptions options;
  options.out_dir = scratch.path() / "figures";
  const std::vector<fs::path> images = WritePlots(run, options);
  EXPECT_EQ(images.size(), 8u);
  for (const char* name : {"trajectories", "distance", "payoff", "lyapunov_ratio"}) {
    SCOPED_TRACE(name);
    const fs::path png = options.out_dir / (std::string(name) + ".png");
    const fs::path svg = options.out_dir / (std::string(name) + ".svg");
    const fs::path gp = options.out_dir / (std::string(name) + ".gp");
    ASSERT_TRUE(fs::exists(png));
    ASSERT_TRUE(fs::exists(svg));
    ASSERT_TRUE(fs::exists(gp));
    EXPECT_GT(fs::file_size(png), 20u * 1024u);  // a blank 1050x780 PNG is ~5 KB
    EXPECT_GT(fs::file_size(svg), 5u * 1024u);
    EXPECT_EQ(PngSize(png), (std::array<int, 2>{kFigureWidthPx, kFigureHeightPx}));
    const std::string svg_text = ReadFile(svg);
    EXPECT_NE(svg_text.find("<svg"), std::string::npos);
    EXPECT_NE(svg_text.find("</svg>"), std::string::npos);
    // The script reads its data by relative name and never names a machine path.
    const std::string script = ReadFile(gp);
    EXPECT_EQ(script.find(scratch.path().string()), std::string::npos);
    EXPECT_EQ(script.find("'/"), std::string::npos);
    const std::regex data_file("'([A-Za-z_]+\\.dat)'");
    for (auto it = std::sregex_iterator(script.begin(), script.end(), data_file);
         it != std::sregex_iterator();
         ++it) {
      EXPECT_TRUE(fs::exists(options.out_dir / (*it)[1].str())) << (*it)[1].str();
    }
  }
  // The distance data has one column per agent and adversary plus t.
  std::ifstream distance(options.out_dir / "distance.dat");
  std::string line;
  std::getline(distance, line);  // comment
  std::getline(distance, line);
  std::istringstream fields(line);
  int columns = 0;
  for (std::string field; fields >> field;) ++columns;
  EXPECT_EQ(columns, 1 + run.M() + run.N());
}

// Every number of the data files reads back as the value it was computed
// from: the first trajectory row is the initial state, exactly.
TEST(WritePlotsTest, DataFilesHoldFullPrecision) {
  const RunData run = LoadRunDir(SharedRunDir());
  const GnuplotFigure figure = TrajectoriesFigure(run, 10);
  const auto agents =
      std::find_if(figure.data_files.begin(), figure.data_files.end(), [](const auto& file) {
        return file.first.ends_with("_agents.dat");
      });
  ASSERT_NE(agents, figure.data_files.end());
  std::istringstream lines(agents->second);
  std::string line;
  std::getline(lines, line);  // comment
  std::getline(lines, line);
  std::istringstream fields(line);
  double t = 0.0, x = 0.0, y = 0.0;
  fields >> t >> x >> y;
  EXPECT_EQ(t, run.t[0]);
  EXPECT_EQ(Vec2(x, y), run.states[0].p[0]);
  // The third row is at t = 1 (output_dt 0.5): an interior, computed state.
  std::getline(lines, line);
  std::getline(lines, line);
  std::istringstream third(line);
  third >> t >> x >> y;
  EXPECT_EQ(t, run.t[2]);
  EXPECT_EQ(Vec2(x, y), run.states[2].p[0]);
}

}  // namespace
}  // namespace covgame
