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
#include <limits>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "render/figure_style.h"
#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::Installed;
using testing::PngSize;
using testing::ReadFile;
using testing::ReadRgb;
using testing::RgbImage;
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

// The distance figure does not draw integrator noise: a distance below the
// run's integration tolerance rtol L + atol is written as NaN, and the
// tolerance is drawn as a line. Loose tolerances put that floor (0.151)
// inside the range of a converging gamma = 3 run.
TEST(DistanceFigureTest, CutsDistancesBelowTheIntegrationTolerance) {
  std::string scenario = testing::kShortScenario;
  scenario.replace(scenario.find("gain = 1.0"), 10, "gain = 3.0");
  scenario.replace(scenario.find("t_end = 30.0"), 12, "t_end = 80.0");
  scenario += "rtol = 1e-3\natol = 1e-3\n";
  ScratchDir scratch;
  testing::WriteRunDir(scratch.path() / "run", scenario.c_str());
  const RunData run = LoadRunDir(scratch.path() / "run");
  EXPECT_EQ(run.rtol, 1e-3);
  EXPECT_EQ(run.atol, 1e-3);
  const double floor = DistanceResolution(run);
  EXPECT_DOUBLE_EQ(floor, 1e-3 * 150.0 + 1e-3);
  // The raw distances do fall below the floor, so the cut is exercised.
  const CentroidDistances raw = ComputeCentroidDistances(run, 600);
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& series : raw.agent)
    for (double v : series) smallest = std::min(smallest, v);
  ASSERT_LT(smallest, floor);

  const std::vector<GnuplotFigure> figures = RunFigures(run, PlotOptions{});
  const auto distance = std::find_if(
      figures.begin(), figures.end(), [](const GnuplotFigure& f) { return f.name == "distance"; });
  ASSERT_NE(distance, figures.end());
  EXPECT_NE(distance->script.find("title 'integration tol.'"), std::string::npos);
  std::istringstream lines(distance->data_files.at(0).second);
  int cut = 0, kept = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string t, field;
    fields >> t;
    while (fields >> field) {
      if (field == "NaN") {
        ++cut;
        continue;
      }
      ++kept;
      EXPECT_GE(std::stod(field), floor) << line;
    }
  }
  EXPECT_GT(cut, 0);
  EXPECT_GT(kept, 0);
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

// The colour of kDensityPalette (figure_style.h: white, #deebf7, #9ecae1,
// #4292c6, #08519c at equal steps) at fraction u of the colour range.
std::array<double, 3> DensityPaletteColor(double u) {
  static const double stops[5][3] = {
      {255, 255, 255}, {222, 235, 247}, {158, 202, 225}, {66, 146, 198}, {8, 81, 156}};
  const double position = std::clamp(u, 0.0, 1.0) * 4.0;
  const int k = std::min(static_cast<int>(position), 3);
  const double w = position - k;
  std::array<double, 3> color{};
  for (int c = 0; c < 3; ++c) color[c] = (1.0 - w) * stops[k][c] + w * stops[k + 1][c];
  return color;
}

// On a triangle, the heat map must sit inside the domain and under the
// adversary: every pixel outside the triangle is background white, and
// inside it the colour is the palette's colour of the density at that point.
// (Drawn from a text grid with NaN outside, gnuplot read a ragged image and
// painted streaks across the whole bounding box.)
TEST(TrajectoriesFigureTest, DensityIsDrawnInsideTheDomainWhereItIs) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  // One agent (so no cell edges cross the map) and one adversary; gains so
  // small that nothing moves visibly during the run.
  const char* triangle = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [0.0, 150.0]]
[agents]
positions = [[110.0, 15.0]]
gain = 1e-4
[adversaries]
positions = [[40.0, 45.0]]
gain = 1e-4
sigma = 15.0
[simulation]
t_end = 1.0
output_dt = 0.5
)";
  ScratchDir scratch;
  testing::WriteRunDir(scratch.path() / "run", triangle);
  const RunData run = LoadRunDir(scratch.path() / "run");
  GnuplotFigure figure = TrajectoriesFigure(run, 200);
  // Ask gnuplot where the plot area of the PNG is: the graph corners in
  // pixels (GPVAL_TERM_*MIN/MAX, y from the bottom) and the axis ranges.
  const fs::path bounds = scratch.path() / "bounds.txt";
  const size_t svg = figure.script.find("if (strstrt(formats, 'svg'))");
  ASSERT_NE(svg, std::string::npos);
  figure.script.insert(svg,
                       "set print '" + bounds.string() +
                           "'\nprint GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, GPVAL_TERM_YMIN, "
                           "GPVAL_TERM_YMAX, GPVAL_X_MIN, "
                           "GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX\nunset print\n");
  RenderGnuplotFigures({figure}, scratch.path() / "figures");
  std::ifstream bounds_in(bounds);
  double term_x0, term_x1, term_y0, term_y1, x0, x1, y0, y1;
  ASSERT_TRUE(bounds_in >> term_x0 >> term_x1 >> term_y0 >> term_y1 >> x0 >> x1 >> y0 >> y1);
  const RgbImage image = ReadRgb(scratch.path() / "figures" / "trajectories.png", scratch.path());
  ASSERT_EQ(image.width, kFigureWidthPx);
  auto pixel_of = [&](double x, double y) {
    const double px = term_x0 + (x - x0) / (x1 - x0) * (term_x1 - term_x0);
    const double py = term_y0 + (y - y0) / (y1 - y0) * (term_y1 - term_y0);
    return std::array<int, 2>{static_cast<int>(std::lround(px)),
                              static_cast<int>(std::lround(image.height - py))};
  };
  // The mapping is right: the left and bottom borders (black) are where it
  // puts x = 0 and y = 0.
  const auto [left_x, left_y] = pixel_of(0.0, 30.0);
  EXPECT_LT(image.At(left_x, left_y)[0], 80);
  const auto [bottom_x, bottom_y] = pixel_of(75.0, 0.0);
  EXPECT_LT(image.At(bottom_x, bottom_y)[0], 80);
  // Data units per pixel: points this far from a drawn line or marker see
  // only the heat map (lines are at most ~3 px wide, markers ~12 px).
  const double unit_per_px = (x1 - x0) / (term_x1 - term_x0);
  const double clear = 15.0 * unit_per_px;
  const Vec2 s = run.states.back().s[0];
  const Vec2 p = run.states.back().p[0];
  const double sigma = run.params.sigma[0];
  const double peak = 1.0 / (2.0 * std::numbers::pi * sigma * sigma);
  // The colour range runs from 0 to the grid's maximum, which at grid spacing
  // 0.75 = sigma / 20 is the Gaussian's peak to within 0.2%.
  int outside_checked = 0, inside_checked = 0;
  for (double y = 2.0; y < 150.0; y += 4.0) {
    for (double x = 2.0; x < 150.0; x += 4.0) {
      const Vec2 q(x, y);
      const double to_hypotenuse = (x + y - 150.0) / std::sqrt(2.0);
      const bool near_edge = std::abs(to_hypotenuse) < clear || x < clear || y < clear;
      const bool near_mark = (q - s).norm() < clear || (q - p).norm() < clear;
      if (near_edge || near_mark) continue;
      const auto [px, py] = pixel_of(x, y);
      const std::array<int, 3> rgb = image.At(px, py);
      SCOPED_TRACE("(" + std::to_string(x) + ", " + std::to_string(y) + ")");
      if (to_hypotenuse > 0.0) {
        ++outside_checked;
        // Outside: untouched background (gnuplot's light grid is #dddddd but
        // `unset grid` removes it from this figure).
        EXPECT_GE(std::min({rgb[0], rgb[1], rgb[2]}), 250);
      } else {
        ++inside_checked;
        const double density = std::exp(-(q - s).squaredNorm() / (2.0 * sigma * sigma)) * peak;
        const std::array<double, 3> expected = DensityPaletteColor(density / peak);
        // 12 of 255: where the density is steepest (|grad| = peak e^-1/2 / sigma)
        // and the palette too (368 per unit fraction, #9ecae1 to #4292c6), the
        // colour changes by 11 over one grid cell (0.75 units).
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], expected[c], 12.0) << "channel " << c;
      }
    }
  }
  EXPECT_GT(outside_checked, 300);
  EXPECT_GT(inside_checked, 300);
  // Near the adversary the map is dark: the blob sits on it.
  const auto [sx, sy] = pixel_of(s.x() + 5.0, s.y());
  EXPECT_LT(image.At(sx, sy)[0], 60);
}

// The colour box labels both ends, 0 and its top (the density maximum),
// and its other ticks are regular steps at least 0.35 of a step below the
// top. The shared 3v3 run's maximum is ~3.98e-4 with steps of 2e-4; the
// 3-vs-1 runs' tops (and made-up ones) exercise the other cases, a regular
// tick near the top among them.
std::vector<double> ColourBoxTickValues(const std::string& script) {
  std::smatch list;
  EXPECT_TRUE(std::regex_search(script, list, std::regex("set cbtics \\(([^)]*)\\)"))) << script;
  std::vector<double> values;
  const std::string text = list[1].str();
  const std::regex entry("'[^']*' ([0-9.e+-]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry);
       it != std::sregex_iterator();
       ++it)
    values.push_back(std::stod((*it)[1].str()));
  return values;
}

TEST(TrajectoriesFigureTest, ColourBoxLabelsBothEnds) {
  const RunData run = LoadRunDir(SharedRunDir());
  const std::string script = TrajectoriesFigure(run, 200).script;
  std::smatch range;
  ASSERT_TRUE(std::regex_search(script, range, std::regex("set cbrange \\[0:([0-9.e+-]+)\\]")));
  const double top = std::stod(range[1].str());
  const std::vector<double> ticks = ColourBoxTickValues(script);
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_EQ(ticks.front(), 0.0);
  EXPECT_EQ(ticks.back(), top);
  for (double top_value : {3.98, 2.1, 2.0, 4.0, 1.05, 9.99, 1.0}) {
    SCOPED_TRACE(top_value);
    const std::vector<double> made_up = ColourBoxTickValues(internal::ColourBoxTics(top_value, 2));
    const double step = internal::NiceStep(top_value, 2);
    ASSERT_GE(made_up.size(), 2u);
    EXPECT_EQ(made_up.front(), 0.0);
    EXPECT_EQ(made_up.back(), top_value);
    for (size_t k = 0; k + 1 < made_up.size(); ++k) {
      EXPECT_NEAR(made_up[k], k * step, 1e-12 * top_value);
      EXPECT_LE(made_up[k], top_value - 0.35 * step + 1e-12);
    }
  }
}

// The importance density's grid integrates to its mass over the square:
// w0 |Q| plus each Gaussian's weight times its mass inside, the product of
// the two axes' normal probabilities of [0, 150]. 1e-4: the midpoint rule at
// h = sigma / 10 errs by ~1e-5 of a smooth integrand's mass, the cells cut
// by nothing (a square's grid is exact at its edges).
TEST(ImportanceDensityGridTest, IntegratesToItsMass) {
  GameParameters params{ConvexPolygon({{0, 0}, {150, 0}, {150, 150}, {0, 150}}), 1.0, 1.0, {10.0}};
  params.importance.uniform = 2e-5;
  params.importance.centers = {Vec2(110, 110), Vec2(40, 100)};
  params.importance.weights = {0.5, 0.25};
  params.importance.sigma = {15.0, 10.0};
  const DensityGrid grid = ImportanceDensityGrid(params, 150, 150);
  double integral = 0.0;
  for (double v : grid.value) integral += v * grid.dx * grid.dy;
  auto inside = [](double mu, double sigma) {
    return 0.5 * (std::erf((150.0 - mu) / (sigma * std::sqrt(2.0))) +
                  std::erf(mu / (sigma * std::sqrt(2.0))));
  };
  const double mass = 2e-5 * 150.0 * 150.0 + 0.5 * inside(110, 15) * inside(110, 15) +
                      0.25 * inside(40, 10) * inside(100, 10);
  EXPECT_NEAR(integral, mass, 1e-4);
}

// `covgame plot` shades the importance density over the threat: at the
// importance Gaussian's centre, far from every adversary, the map is the
// layer's purple at its full opacity over white; far from both it stays
// white; and the figure has a second colour bar named "importance".
TEST(TrajectoriesFigureTest, ShadesTheImportanceDensity) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  const char* scenario = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[20.0, 130.0]]
gain = 1e-4
[adversaries]
positions = [[30.0, 30.0]]
gain = 1e-4
sigma = 10.0
[importance]
positions = [[110.0, 110.0]]
weights = [0.5]
sigma = [15.0]
[simulation]
t_end = 1.0
output_dt = 0.5
)";
  ScratchDir scratch;
  testing::WriteRunDir(scratch.path() / "run", scenario);
  const RunData run = LoadRunDir(scratch.path() / "run");
  ASSERT_EQ(run.params.importance.centers.size(), 1u);
  GnuplotFigure figure = TrajectoriesFigure(run, 150);
  EXPECT_NE(figure.script.find("importance\\n{/:Italic ι}"), std::string::npos);
  EXPECT_NE(figure.script.find("threat\\n"), std::string::npos);
  const fs::path bounds = scratch.path() / "bounds.txt";
  const size_t svg = figure.script.find("if (strstrt(formats, 'svg'))");
  ASSERT_NE(svg, std::string::npos);
  figure.script.insert(svg,
                       "set print '" + bounds.string() +
                           "'\nprint GPVAL_TERM_XMIN, GPVAL_TERM_XMAX, GPVAL_TERM_YMIN, "
                           "GPVAL_TERM_YMAX, GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_Y_MIN, "
                           "GPVAL_Y_MAX\nunset print\n");
  RenderGnuplotFigures({figure}, scratch.path() / "figures", {"png"});
  std::ifstream bounds_in(bounds);
  double term_x0, term_x1, term_y0, term_y1, x0, x1, y0, y1;
  ASSERT_TRUE(bounds_in >> term_x0 >> term_x1 >> term_y0 >> term_y1 >> x0 >> x1 >> y0 >> y1);
  const RgbImage image = ReadRgb(scratch.path() / "figures" / "trajectories.png", scratch.path());
  ASSERT_EQ(image.width, kFigureWidthPx);
  auto at = [&](double x, double y) {
    const double px = term_x0 + (x - x0) / (x1 - x0) * (term_x1 - term_x0);
    const double py = term_y0 + (y - y0) / (y1 - y0) * (term_y1 - term_y0);
    return image.At(static_cast<int>(std::lround(px)),
                    static_cast<int>(std::lround(image.height - py)));
  };
  // #7b3294 at opacity 0.6 over white (the threat there is exp(-80^2/200)
  // of its peak: white): (176, 132, 191); 12 of 255 for the grid cell the
  // pixel falls in (iota drops by 0.2% over one cell at the peak) and the
  // PNG's rounding.
  const std::array<int, 3> peak = at(110.0, 110.0);
  const std::array<int, 3> expected = {176, 132, 191};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(peak[c], expected[c], 12) << "channel " << c;
  // Far from both densities (6.7 sigma_l from the importance, 11 sigma from
  // the adversary): white.
  const std::array<int, 3> far = at(145.0, 15.0);
  EXPECT_GE(std::min({far[0], far[1], far[2]}), 240);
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

// The plot frame as seen in the pixels: the rows and columns that are dark
// (every channel < 100) over more than 30% of the image width (height) are
// the border's lines; their extremes bound the plot area. Grid lines
// (#dddddd), the density palette (blue channel >= 156) and the team colours
// are not dark.
struct Frame {
  int left = -1, right = -1, top = -1, bottom = -1;
  double Fraction(const RgbImage& image) const {
    return static_cast<double>(right - left) * (bottom - top) /
           (static_cast<double>(image.width) * image.height);
  }
};

Frame PlotFrame(const RgbImage& image) {
  auto dark = [&](int x, int y) {
    const std::array<int, 3> rgb = image.At(x, y);
    return std::max({rgb[0], rgb[1], rgb[2]}) < 100;
  };
  Frame frame;
  for (int y = 0; y < image.height; ++y) {
    int count = 0;
    for (int x = 0; x < image.width; ++x) count += dark(x, y);
    if (count <= 0.3 * image.width) continue;
    if (frame.top < 0) frame.top = y;
    frame.bottom = y;
  }
  for (int x = 0; x < image.width; ++x) {
    int count = 0;
    for (int y = 0; y < image.height; ++y) count += dark(x, y);
    if (count <= 0.3 * image.height) continue;
    if (frame.left < 0) frame.left = x;
    frame.right = x;
  }
  return frame;
}

// The data fill the canvas: the plot frame's share of the PNG, measured from
// its pixels. The map of a square domain can take at most the canvas height
// squared, 780^2 / (1050 x 780) = 0.74, less the tick labels and the key's
// column (it took 0.31 with gnuplot's automatic margins); the time series
// keep their automatic margins (0.63), the distance figure gives a column to
// its per-curve key.
TEST(WritePlotsTest, PlotAreaFillsTheCanvas) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ScratchDir scratch;
  const RunData run = LoadRunDir(SharedRunDir());
  PlotOptions options;
  options.out_dir = scratch.path() / "figures";
  WritePlots(run, options);
  const std::vector<std::pair<std::string, double>> least = {
      {"trajectories", 0.42}, {"distance", 0.40}, {"payoff", 0.55}, {"lyapunov_ratio", 0.55}};
  for (const auto& [name, fraction] : least) {
    SCOPED_TRACE(name);
    const RgbImage image = ReadRgb(options.out_dir / (name + ".png"), scratch.path());
    ASSERT_EQ(image.width, kFigureWidthPx);
    const Frame frame = PlotFrame(image);
    ASSERT_GE(frame.left, 0);
    ASSERT_GE(frame.top, 0);
    EXPECT_GE(frame.Fraction(image), fraction) << "frame x " << frame.left << ".." << frame.right
                                               << ", y " << frame.top << ".." << frame.bottom;
  }
}

// The distance figure names every curve in a key outside the data: right of
// the plot frame, a sample of each agent's and each adversary's shade.
TEST(WritePlotsTest, DistanceKeyNamesEveryCurveOutsideTheData) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ScratchDir scratch;
  const RunData run = LoadRunDir(SharedRunDir());
  PlotOptions options;
  options.out_dir = scratch.path() / "figures";
  WritePlots(run, options);
  const RgbImage image = ReadRgb(options.out_dir / "distance.png", scratch.path());
  ASSERT_EQ(image.width, kFigureWidthPx);
  const Frame frame = PlotFrame(image);
  ASSERT_GT(frame.right, 0);
  auto present_right_of_frame = [&](const std::string& hex) {
    const int r = std::stoi(hex.substr(1, 2), nullptr, 16);
    const int g = std::stoi(hex.substr(3, 2), nullptr, 16);
    const int b = std::stoi(hex.substr(5, 2), nullptr, 16);
    int count = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = frame.right + 3; x < image.width; ++x)
        count += image.At(x, y) == std::array<int, 3>{r, g, b};
    return count;
  };
  // A key sample is a line 1.6 characters long: well over 20 pixels of the
  // exact shade (anti-aliasing leaves the line's centre untouched).
  for (int i = 0; i < run.M(); ++i)
    EXPECT_GT(present_right_of_frame(internal::kAgentShades[static_cast<size_t>(i)]), 20)
        << "agent " << i + 1;
  for (int j = 0; j < run.N(); ++j)
    EXPECT_GT(present_right_of_frame(internal::kAdversaryShades[static_cast<size_t>(j)]), 20)
        << "adversary " << j + 1;
}

// Every number of the data files reads back as the value it was computed
// from: the first row is the initial state, exactly; the trajectories are
// drawn from the run's path (path.csv).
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
  // The third row is the path's third point: an interior, computed state.
  ASSERT_GE(run.path_t.size(), 3u);
  std::getline(lines, line);
  std::getline(lines, line);
  std::istringstream third(line);
  third >> t >> x >> y;
  EXPECT_EQ(t, run.path_t[2]);
  EXPECT_EQ(Vec2(x, y), run.path_states[2].p[0]);
}

}  // namespace
}  // namespace covgame
