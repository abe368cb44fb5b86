// The interactive viewer (covgame/render/html_viewer.h): one self-contained
// page whose embedded frames carry the clipped Voronoi cells of the run.
#include "covgame/render/html_viewer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ReadFile;
using testing::ScratchDir;
using testing::SharedRunDir;

json EmbeddedData(const std::string& page) {
  const std::string open = "<script id=\"covgame-data\" type=\"application/json\">";
  const size_t begin = page.find(open);
  const size_t end = page.find("</script>", begin);
  if (begin == std::string::npos || end == std::string::npos) return json();
  std::string text = page.substr(begin + open.size(), end - begin - open.size());
  for (size_t at = text.find("<\\/"); at != std::string::npos; at = text.find("<\\/", at))
    text.replace(at, 3, "</");
  return json::parse(text, nullptr, false);
}

TEST(HtmlViewerTest, SelfContainedWithCellsPerFrame) {
  const RunData run = LoadRunDir(SharedRunDir());
  ScratchDir scratch;
  ViewerOptions options;
  options.out_file = scratch.path() / "viewer.html";
  options.max_frames = 25;
  ASSERT_EQ(WriteHtmlViewer(run, options), options.out_file);
  const std::string page = ReadFile(options.out_file);
  EXPECT_GT(page.size(), 15u * 1024u);
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  EXPECT_EQ(page.find("src=\"//"), std::string::npos);
  EXPECT_EQ(page.find("__COVGAME_"), std::string::npos);  // every placeholder filled
  EXPECT_NE(page.find("<canvas id=\"map\""), std::string::npos);
  EXPECT_NE(page.find("id=\"slider\""), std::string::npos);
  EXPECT_EQ(page.find(scratch.path().string()), std::string::npos);

  const json data = EmbeddedData(page);
  ASSERT_TRUE(data.is_object()) << "embedded JSON does not parse";
  ASSERT_EQ(data["t"].size(), 25u);
  EXPECT_EQ(data["t"].front(), run.t.front());
  EXPECT_EQ(data["t"].back(), run.t.back());
  ASSERT_EQ(data["cells"].size(), 25u);
  for (const json& frame_cells : data["cells"]) {
    ASSERT_EQ(frame_cells.size(), 3u);
    // The cells of a frame partition the square: their areas add up to 150^2.
    double area = 0.0;
    for (const json& cell : frame_cells) {
      const size_t n = cell.size() / 2;
      for (size_t k = 0; k < n; ++k) {
        const size_t next = (k + 1) % n;
        area += 0.5 * (cell[2 * k].get<double>() * cell[2 * next + 1].get<double>() -
                       cell[2 * next].get<double>() * cell[2 * k + 1].get<double>());
      }
    }
    EXPECT_NEAR(area, 150.0 * 150.0, 1e-2);  // coordinates are rounded to 1e-4
  }
  EXPECT_EQ(data["p"][0].size(), 6u);
  EXPECT_EQ(data["mass"][0].size(), 3u);
  EXPECT_EQ(data["sigma"].size(), 3u);
  // Nothing but the page is left in the directory (no temporary).
  for (const auto& entry : fs::directory_iterator(scratch.path())) {
    EXPECT_EQ(entry.path(), options.out_file);
  }
}

// An output path that cannot be written is an OutputError naming it.
TEST(HtmlViewerTest, UnwritableOutputIsAnOutputError) {
  const RunData run = LoadRunDir(SharedRunDir());
  ScratchDir scratch;
  const fs::path blocker = scratch.path() / "file";
  std::ofstream(blocker) << "not a directory";
  ViewerOptions options;
  options.out_file = blocker / "viewer.html";
  try {
    WriteHtmlViewer(run, options);
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find(blocker.string()), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace covgame
