// gnuplot figures (covgame/render/gnuplot.h): the house script, rendering
// into a directory all at once, and the one-line error when gnuplot is
// missing or a script fails.
#include "covgame/render/gnuplot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using testing::Installed;
using testing::ReadFile;
using testing::ScratchDir;

GnuplotFigure LineFigure(const std::string& name, const std::string& plot) {
  GnuplotFigure figure;
  figure.name = name;
  figure.data_files.emplace_back(name + ".dat", "0 0\n1 1\n");
  figure.script = GnuplotFigureScript(name, "a test line", "set xrange [0:1]\n", plot);
  return figure;
}

// The title line sits after the settings' blank line, before the first
// terminal, and only when a title is given.
TEST(GnuplotFigureScriptTest, TitleGoesBeforeTheFirstTerminal) {
  const std::string plain = GnuplotFigureScript("f", "d", "set xrange [0:1]\n", "plot x");
  const std::string titled = GnuplotFigureScript("f", "d", "set xrange [0:1]\n", "plot x", "T");
  EXPECT_EQ(plain.find("set title"), std::string::npos);
  const std::string title_line = "set title \"T\" offset 0,-0.6\n";
  const size_t title = titled.find(title_line);
  ASSERT_NE(title, std::string::npos);
  EXPECT_EQ(titled.substr(title + title_line.size()).rfind("set terminal pngcairo", 0), 0u);
  EXPECT_EQ(titled.substr(0, title), plain.substr(0, title));
  EXPECT_EQ(titled.substr(title + title_line.size()), plain.substr(title));
  EXPECT_NE(plain.find("set output 'f.png'"), std::string::npos);
  EXPECT_NE(plain.find("set output 'f.svg'"), std::string::npos);
}

// A marker and a line take the same fraction of the figure's width in the
// PNG as in the SVG (the pngcairo terminal used to draw markers 2.8 times
// smaller). Measured on the images: the PNG's dark pixels across a filled
// square (pt 5) and across a horizontal line, against the square's scale and
// the line's stroke width in the SVG markup.
TEST(GnuplotFigureScriptTest, MarkersAndLinesMatchBetweenPngAndSvg) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  GnuplotFigure figure;
  figure.name = "marker";
  figure.data_files.emplace_back("marker.dat", "0.5 0.75\n");
  figure.script = GnuplotFigureScript(
      "marker",
      "one marker and one line",
      "unset border\nunset tics\nunset grid\nunset key\nset xrange [0:1]\nset yrange [0:1]\n"
      "set margins 0,0,0,0\n",
      "plot 'marker.dat' using 1:2 with points pt 5 ps 4 lc rgb 'black', "
      "0.25 with lines lw 8 lc rgb 'black'");
  ScratchDir scratch;
  RenderGnuplotFigures({figure}, scratch.path());
  const testing::RgbImage png = testing::ReadRgb(scratch.path() / "marker.png", scratch.path());
  ASSERT_EQ(png.width, kFigureWidthPx);
  // Coverage (darkness) summed along a row through the marker and along a
  // column through the line: exact widths up to the anti-aliasing.
  auto darkness = [&](int x, int y) { return (255.0 - png.At(x, y)[0]) / 255.0; };
  double marker_px = 0.0, line_px = 0.0;
  const int marker_row = static_cast<int>(std::lround(0.25 * png.height));
  for (int x = 0; x < png.width; ++x) marker_px += darkness(x, marker_row);
  for (int y = png.height / 2; y < png.height; ++y) line_px += darkness(png.width / 4, y);

  const std::string svg = ReadFile(scratch.path() / "marker.svg");
  std::smatch use, stroke;
  ASSERT_TRUE(std::regex_search(
      svg,
      use,
      std::regex("href='#gpPt4' transform='translate\\([0-9.,]+\\) scale\\(([0-9.]+)\\)'")))
      << svg;
  // gpPt4 is a square of side 2 with a stroke 0.178 wide (in its own units).
  const double marker_svg = 2.178 * std::stod(use[1].str());
  double line_svg = 0.0;
  const std::regex width_re("stroke-width=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), width_re);
       it != std::sregex_iterator();
       ++it)
    line_svg = std::max(line_svg, std::stod((*it)[1].str()));

  const double marker_ratio = (marker_px / kFigureWidthPx) / (marker_svg / kSvgWidth);
  const double line_ratio = (line_px / kFigureWidthPx) / (line_svg / kSvgWidth);
  // 10% for markers: the outlines differ (the SVG's scales with the marker,
  // 9% of its side; cairo's is a line width, 3% here), so the expected ratio
  // is 0.95. 3% for lines: the summed coverage is the width to well under a
  // pixel of the 17 drawn.
  EXPECT_NEAR(marker_ratio, 1.0, 0.10) << marker_px << " px vs " << marker_svg << " units";
  EXPECT_NEAR(line_ratio, 1.0, 0.03) << line_px << " px vs " << line_svg << " units";
}

// The superscript of c^p_i clears its subscript: right of the c, the dark
// rows of the drawn symbol form separate bands (the p above, the i's dot
// and stem below) with blank rows between the p and the dot. (`c@^p_i` put the p's descender on the
// i's dot.)
TEST(GnuplotCentroidSymbolTest, SuperscriptClearsTheSubscript) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ScratchDir scratch;
  auto draw = [&](const std::string& name, const std::string& text) {
    GnuplotFigure figure;
    figure.name = name;
    figure.script = GnuplotFigureScript(
        name,
        "one label",
        "unset border\nunset tics\nunset grid\nunset key\nset label 1 \"{/=80 " + text +
            "}\" at screen 0.3, screen 0.5\n",
        "plot [0:1][0:1] NaN");
    RenderGnuplotFigures({figure}, scratch.path(), {"png"});
    return testing::ReadRgb(scratch.path() / (name + ".png"), scratch.path());
  };
  auto dark = [](const testing::RgbImage& image, int x, int y) { return image.At(x, y)[0] < 200; };
  for (const char* team : {"p", "s"}) {
    SCOPED_TRACE(team);
    const testing::RgbImage c = draw("c", "{/:Italic c}");
    const testing::RgbImage symbol = draw(
        "symbol",
        GnuplotCentroidSymbol(team, team == std::string("p") ? "{/:Italic i}" : "{/:Italic j}"));
    ASSERT_EQ(symbol.width, kFigureWidthPx);
    int c_right = -1;
    for (int x = 0; x < c.width; ++x)
      for (int y = 0; y < c.height; ++y)
        if (dark(c, x, y)) c_right = std::max(c_right, x);
    ASSERT_GT(c_right, 0);
    // Rows with ink right of the c (2 px clear of its anti-aliased edge).
    std::vector<int> rows;
    for (int y = 0; y < symbol.height; ++y) {
      bool ink = false;
      for (int x = c_right + 2; x < symbol.width && !ink; ++x) ink = dark(symbol, x, y);
      if (ink) rows.push_back(y);
    }
    ASSERT_FALSE(rows.empty());
    // Three bands: the superscript, then the subscript's dot and its stem
    // (an italic i or j has both); the first gap is the clearance.
    int bands = 1, first_gap = 0;
    for (size_t k = 1; k < rows.size(); ++k) {
      if (rows[k] > rows[k - 1] + 1) {
        if (++bands == 2) first_gap = rows[k] - rows[k - 1] - 1;
      }
    }
    EXPECT_EQ(bands, 3);
    // At 80 pt, a gap of 3 px or more stays visible at the figures' 15-22 pt.
    EXPECT_GE(first_gap, 3);
  }
}

TEST(RenderGnuplotFiguresTest, WritesImagesScriptsAndDataOfEveryFigure) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ScratchDir scratch;
  const fs::path out = scratch.path() / "out";
  const std::vector<fs::path> images = RenderGnuplotFigures(
      {LineFigure("one", "plot 'one.dat' with lines"), LineFigure("two", "plot 'two.dat'")}, out);
  EXPECT_EQ(
      images,
      (std::vector<fs::path>{out / "one.png", out / "one.svg", out / "two.png", out / "two.svg"}));
  for (const char* file : {"one.gp", "one.dat", "two.gp", "two.dat"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
}

// --format: only the requested images are kept (PDF is a real PDF), and the
// kept script renders the same formats when re-run.
TEST(RenderGnuplotFiguresTest, WritesTheRequestedFormatsOnly) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ScratchDir scratch;
  const fs::path out = scratch.path() / "out";
  const std::vector<fs::path> images = RenderGnuplotFigures(
      {LineFigure("one", "plot 'one.dat' with lines")}, out, ParseFigureFormats("pdf,svg"));
  EXPECT_EQ(images, (std::vector<fs::path>{out / "one.pdf", out / "one.svg"}));
  EXPECT_FALSE(fs::exists(out / "one.png"));
  EXPECT_EQ(ReadFile(out / "one.pdf").rfind("%PDF", 0), 0u);
  EXPECT_NE(ReadFile(out / "one.gp").find("formats = 'pdf svg'"), std::string::npos);
  EXPECT_EQ(ParseFigureFormats("png,svg,png"), (std::vector<std::string>{"png", "svg"}));
  EXPECT_THROW(ParseFigureFormats("png,jpg"), std::invalid_argument);
  EXPECT_THROW(ParseFigureFormats(""), std::invalid_argument);
}

// A failing script leaves no file in the output directory: no images of the
// figures before it, no staging directory.
TEST(RenderGnuplotFiguresTest, AFailingScriptLeavesNothing) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ScratchDir scratch;
  const fs::path out = scratch.path() / "out";
  try {
    RenderGnuplotFigures(
        {LineFigure("good", "plot 'good.dat'"), LineFigure("bad", "plot 'no_such_file.dat'")}, out);
    ADD_FAILURE() << "expected ExternalToolError";
  } catch (const ExternalToolError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("gnuplot failed on bad.gp"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  for (const auto& entry : fs::recursive_directory_iterator(scratch.path())) {
    if (entry.path() != out) ADD_FAILURE() << "left behind: " << entry.path();
  }
}

TEST(RenderGnuplotFiguresTest, MissingGnuplotIsAOneLineInstruction) {
  const char* saved = std::getenv("PATH");
  const std::string saved_path = saved ? saved : "";
  setenv("PATH", "/nonexistent-covgame-test", 1);
  ScratchDir scratch;
  try {
    RenderGnuplotFigures({LineFigure("one", "plot x")}, scratch.path());
    ADD_FAILURE() << "expected ExternalToolError";
  } catch (const ExternalToolError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("gnuplot"), std::string::npos);
    EXPECT_NE(message.find("gnuplot-nox"), std::string::npos);
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  setenv("PATH", saved_path.c_str(), 1);
}

}  // namespace
}  // namespace covgame
