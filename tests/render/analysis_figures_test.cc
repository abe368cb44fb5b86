// The eigenvalue-loci figure's frame (covgame/render/analysis_figures.h):
// the default that keeps the crossings readable next to a far real
// eigenvalue, the explicit ranges of `covgame plot --re-range/--im-range`,
// and their errors.
#include "covgame/render/analysis_figures.h"

#include <gtest/gtest.h>

#include <complex>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace covgame {
namespace {

using Complex = std::complex<double>;

std::vector<EigenvalueLociPoint> Loci(const std::vector<Complex>& eigenvalues) {
  std::vector<EigenvalueLociPoint> loci;
  for (const double gamma : {0.1, 10.0}) {
    EigenvalueLociPoint point;
    point.gamma = gamma;
    point.eigenvalues = Eigen::Map<const Eigen::VectorXcd>(
        eigenvalues.data(), static_cast<Eigen::Index>(eigenvalues.size()));
    loci.push_back(point);
  }
  return loci;
}

// [LO:HI] of `set AXISrange` in the figure's script.
std::pair<double, double> Range(const GnuplotFigure& figure, char axis) {
  const std::regex pattern(std::string("set ") + axis + "range \\[([^:]+):([^\\]]+)\\]");
  std::smatch match;
  EXPECT_TRUE(std::regex_search(figure.script, match, pattern)) << figure.script;
  if (match.size() < 3) return {0.0, 0.0};
  return {std::stod(match[1].str()), std::stod(match[2].str())};
}

// A far real eigenvalue (-100) and a complex pair -0.1 +- i: the scale S is
// max(|Im|, |rightmost Re|) = 1, so Re starts at max(0, max Re) - 6 S = -6,
// and the label counts the two hidden points (one per gamma).
TEST(EigenvalueLociFigureTest, DefaultFrameKeepsTheCrossingsReadable) {
  const GnuplotFigure figure = EigenvalueLociFigure(
      "loci", Loci({Complex(-100.0, 0.0), Complex(-0.1, 1.0), Complex(-0.1, -1.0)}), {});
  const auto [x_lo, x_hi] = Range(figure, 'x');
  EXPECT_NEAR(x_lo, -kLociFrameWidth, 1e-12);
  EXPECT_NEAR(x_hi, 0.08 * kLociFrameWidth, 1e-12);
  EXPECT_NE(figure.script.find("2 points with Re"), std::string::npos) << figure.script;
}

// Without a far eigenvalue the frame spans every point (8 % padding) and no
// label is drawn.
TEST(EigenvalueLociFigureTest, DefaultFrameSpansNearbyEigenvalues) {
  const GnuplotFigure figure = EigenvalueLociFigure(
      "loci", Loci({Complex(-0.5, 0.0), Complex(-0.1, 1.0), Complex(-0.1, -1.0)}), {});
  const auto [x_lo, x_hi] = Range(figure, 'x');
  EXPECT_NEAR(x_lo, -0.5 - 0.08 * 0.5, 1e-12);
  EXPECT_NEAR(x_hi, 0.08 * 0.5, 1e-12);  // Re spans [-0.5, 0]: 0 is always in range
  EXPECT_EQ(figure.script.find("points with Re"), std::string::npos);
}

TEST(EigenvalueLociFigureTest, ExplicitRangesAreUsedAsGiven) {
  LociFrame frame;
  frame.re = std::make_pair(-3.0, 1.0);
  frame.im = std::make_pair(-2.0, 2.5);
  const GnuplotFigure figure = EigenvalueLociFigure(
      "loci", Loci({Complex(-100.0, 0.0), Complex(-0.1, 1.0), Complex(-0.1, -1.0)}), {}, frame);
  EXPECT_EQ(Range(figure, 'x'), std::make_pair(-3.0, 1.0));
  EXPECT_EQ(Range(figure, 'y'), std::make_pair(-2.0, 2.5));
  EXPECT_EQ(figure.script.find("points with Re"), std::string::npos);
  frame.re = std::make_pair(1.0, -1.0);
  EXPECT_THROW(EigenvalueLociFigure("loci", Loci({Complex(-1.0, 0.0)}), {}, frame),
               std::invalid_argument);
}

}  // namespace
}  // namespace covgame
