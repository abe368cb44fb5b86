// gnuplot figures (covgame/render/gnuplot.h): the house script, rendering
// into a directory all at once, and the one-line error when gnuplot is
// missing or a script fails.
#include "covgame/render/gnuplot.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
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
