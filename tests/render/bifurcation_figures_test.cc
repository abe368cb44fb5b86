// Figures of a bifurcation directory (covgame/render/bifurcation_figures.h):
// the expected figures, each reading the CSVs it is given, with the Hopf
// points marked.
#include "covgame/render/bifurcation_figures.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace covgame {
namespace {

using Files = std::vector<std::pair<std::string, std::string>>;

const Files kCsvs = {{"equilibrium_branch.csv", "gamma\n"},
                     {"hopf_points.csv", "index\n"},
                     {"cycle_branch.csv", "hopf_index\n"},
                     {"seed_branch.csv", "hopf_index\n"}};

BifurcationDiagram DiagramWithHopf(bool with_cycle) {
  BifurcationDiagram d;
  HopfPoint h;
  h.gamma = 1.5;
  h.analysis.omega = 1.0;
  h.analysis.cycle_side = 1;
  h.analysis.radius_coefficient = 2.0;
  h.analysis.q = Eigen::Vector2cd(0.5, 0.25);
  d.hopf_points.push_back(h);
  CycleBranch branch;
  if (with_cycle) {
    CyclePoint p;
    p.gamma = 1.6;
    p.orbit.amplitude = Eigen::Vector2d(0.1, 0.2);
    branch.points.push_back(p);
  }
  d.cycle_branches.push_back(branch);
  return d;
}

std::vector<std::string> Names(const std::vector<GnuplotFigure>& figures) {
  std::vector<std::string> names;
  for (const GnuplotFigure& f : figures) names.push_back(f.name);
  return names;
}

TEST(BifurcationFigures, EquilibriumBranchOnlyWithoutCycles) {
  const std::vector<GnuplotFigure> figures =
      BifurcationFigures(DiagramWithHopf(false), kCsvs, false);
  ASSERT_EQ(Names(figures), std::vector<std::string>{"equilibrium_branch"});
  EXPECT_EQ(figures[0].data_files, kCsvs);
  EXPECT_NE(figures[0].script.find("'equilibrium_branch.csv'"), std::string::npos);
  // The Hopf point as a vertical line at its gamma.
  EXPECT_NE(figures[0].script.find("set arrow from 1.5, graph 0 to 1.5, graph 1"),
            std::string::npos);
}

TEST(BifurcationFigures, CycleFiguresReadTheBranches) {
  const std::vector<GnuplotFigure> figures = BifurcationFigures(DiagramWithHopf(true), kCsvs, true);
  ASSERT_EQ(Names(figures),
            (std::vector<std::string>{"equilibrium_branch", "cycle_amplitude", "cycle_period"}));
  // The CSVs are listed once, with the first figure.
  EXPECT_EQ(figures[0].data_files, kCsvs);
  EXPECT_TRUE(figures[1].data_files.empty());
  EXPECT_TRUE(figures[2].data_files.empty());
  for (const std::size_t k : {1u, 2u}) {
    EXPECT_NE(figures[k].script.find("'cycle_branch.csv'"), std::string::npos) << k;
    EXPECT_NE(figures[k].script.find("'seed_branch.csv'"), std::string::npos) << k;
  }
  EXPECT_NE(figures[2].script.find("'hopf_points.csv'"), std::string::npos);
  // The Hopf prediction 2 max|q_k| radius_coefficient = 2 * 0.5 * 2 = 2.
  EXPECT_NE(figures[1].script.find("pred(x) = (1*(x-1.5) > 0 && 2*sqrt("), std::string::npos);
}

// The equilibrium branch spans the requested gamma range (linear when it is
// under a decade, log beyond), the key sits outside the plot area where it
// cannot cover a curve, and gamma is written as a symbol.
TEST(BifurcationFigures, AxesFollowTheRequestedRangeAndKeysStayOffTheData) {
  BifurcationDiagram narrow = DiagramWithHopf(true);
  for (double gamma : {0.9, 1.0, 1.2}) narrow.equilibrium_branch.push_back({gamma, {}, 0});
  const std::vector<GnuplotFigure> figures = BifurcationFigures(narrow, kCsvs, true);
  ASSERT_EQ(figures.size(), 3u);
  EXPECT_NE(figures[0].script.find("set xrange [0.9:1.2]"), std::string::npos);
  EXPECT_EQ(figures[0].script.find("set logscale x"), std::string::npos);
  for (const GnuplotFigure& figure : figures) {
    SCOPED_TRACE(figure.name);
    EXPECT_NE(figure.script.find("set key outside below"), std::string::npos);
    EXPECT_EQ(figure.script.find("set key top"), std::string::npos);
    EXPECT_NE(figure.script.find("set xlabel '{/:Italic γ}"), std::string::npos);
    EXPECT_EQ(figure.script.find("gamma ="), std::string::npos);
  }
  BifurcationDiagram wide = DiagramWithHopf(false);
  for (double gamma : {0.1, 1.0, 10.0}) wide.equilibrium_branch.push_back({gamma, {}, 0});
  const std::string wide_script = BifurcationFigures(wide, kCsvs, false)[0].script;
  EXPECT_NE(wide_script.find("set xrange [0.1:10]"), std::string::npos);
  EXPECT_NE(wide_script.find("set logscale x"), std::string::npos);
}

TEST(BifurcationFigures, SeedBranchAloneIsDrawn) {
  const std::vector<GnuplotFigure> figures =
      BifurcationFigures(DiagramWithHopf(false), kCsvs, true);
  ASSERT_EQ(figures.size(), 3u);
  EXPECT_EQ(figures[1].script.find("'cycle_branch.csv'"), std::string::npos);
  EXPECT_NE(figures[1].script.find("'seed_branch.csv'"), std::string::npos);
}

}  // namespace
}  // namespace covgame
