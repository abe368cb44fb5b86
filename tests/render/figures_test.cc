// Tests of the figure, animation and viewer outputs (covgame/render/figures.h,
// covgame/render/html_viewer.h) and of the plot / animate / view subcommands.
//
// The run directories are written with the real writer (io.h) from a short
// simulation of the paper's 3v3 scenario, so the reader is tested against the
// format `covgame simulate` produces. gnuplot, ffmpeg and ffprobe are
// required (scripts/setup.sh installs them): a test that needs a missing one
// fails with a message saying what to install; nothing is skipped.
#include "covgame/render/figures.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "covgame/dynamics/simulation.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/html_viewer.h"

namespace covgame {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// The paper's 3v3 bifurcation setup (Section 5), gamma = 1, cut short.
constexpr const char* kScenario = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 1.0
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
[simulation]
t_end = 30.0
output_dt = 0.5
)";

// A fresh directory under the build tree's temp dir, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "covgame-figures-test-XXXXXX").string();
    EXPECT_NE(mkdtemp(pattern.data()), nullptr);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Fails the calling test (ASSERT-style, via the returned result) when a
// program the figures need is not on PATH.
::testing::AssertionResult Installed(const char* program, const char* debian_package) {
  if (!FindProgram(program).empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << program << " not found on PATH: run scripts/setup.sh or `apt-get install "
         << debian_package << "`";
}

// Simulates kScenario and writes DIR/trajectory.csv and DIR/summary.json.
void WriteRunDir(const fs::path& dir, const char* scenario_text = kScenario) {
  const Scenario scenario = ParseScenario(scenario_text, "figures_test.toml");
  const SimulationResult result = Simulate(scenario.params, scenario.initial, scenario.simulation);
  ASSERT_NE(result.status, SimulationStatus::kFailed) << result.reason;
  const GameEvaluation final_evaluation = EvaluateGame(scenario.params, result.final_state);
  WriteSimulationOutputs(dir.string(), scenario, result, &final_evaluation);
}

// A run directory shared by the tests of this file: simulated once, removed
// at exit.
const fs::path& SharedRunDir() {
  static const ScratchDir dir;
  static const fs::path run = [] {
    const fs::path path = dir.path() / "run";
    WriteRunDir(path);
    return path;
  }();
  return run;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Width and height from the IHDR chunk of a PNG file.
std::array<int, 2> PngSize(const fs::path& path) {
  const std::string bytes = ReadFile(path);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return {-1, -1};
  }
  auto be32 = [&](size_t at) {
    return (static_cast<int>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<int>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<int>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<int>(static_cast<unsigned char>(bytes[at + 3]));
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
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string Quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// ---------------------------------------------------------------------------
// Reading the run directory.

TEST(LoadRunDirTest, ReadsWhatSimulateWrites) {
  const RunData run = LoadRunDir(SharedRunDir());
  EXPECT_EQ(run.M(), 3);
  EXPECT_EQ(run.N(), 3);
  EXPECT_EQ(run.size(), 61);  // t = 0, 0.5, ..., 30
  EXPECT_DOUBLE_EQ(run.t.front(), 0.0);
  EXPECT_DOUBLE_EQ(run.t.back(), 30.0);
  EXPECT_EQ(run.params.k_p, 1.0);
  EXPECT_EQ(run.params.k_s, 1.0);
  ASSERT_EQ(run.params.sigma.size(), 3u);
  EXPECT_EQ(run.params.sigma[1], 20.0);
  EXPECT_DOUBLE_EQ(run.params.domain.area(), 150.0 * 150.0);
  EXPECT_FALSE(run.status.empty());
  // The first row is the initial state, exactly (%.17g round-trips).
  EXPECT_EQ(run.states.front().p[1], Vec2(45.0, 35.0));
  EXPECT_EQ(run.states.front().s[2], Vec2(69.0, 89.0));
  // H in the CSV is the payoff at that state.
  const GameEvaluation at_start = EvaluateGame(run.params, run.states.front());
  EXPECT_NEAR(run.H.front(), at_start.H, 1e-12 * at_start.H);
}

TEST(LoadRunDirTest, ErrorsNameTheFileAndTheProblem) {
  ScratchDir scratch;
  EXPECT_THROW(LoadRunDir(scratch.path() / "missing"), RunDirError);

  const fs::path run = scratch.path() / "run";
  fs::create_directories(run);
  fs::copy_file(SharedRunDir() / "summary.json", run / "summary.json");
  {
    std::ofstream csv(run / "trajectory.csv");
    csv << "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y\n0,1,2,3,4\n";
  }
  try {
    LoadRunDir(run);
    FAIL() << "expected RunDirError";
  } catch (const RunDirError& error) {
    EXPECT_NE(std::string(error.what()).find("trajectory.csv:2"), std::string::npos)
        << error.what();
  }
  {
    // One agent and one adversary, but summary.json describes 3 + 3.
    std::ofstream csv(run / "trajectory.csv");
    csv << "t,H,lyapunov_ratio,p1x,p1y,s1x,s1y\n0,1,inf,3,4,5,6\n";
  }
  try {
    LoadRunDir(run);
    FAIL() << "expected RunDirError";
  } catch (const RunDirError& error) {
    EXPECT_NE(std::string(error.what()).find("summary.json"), std::string::npos) << error.what();
  }
}

// ---------------------------------------------------------------------------
// Display helpers.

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

TEST(InterpolateStateTest, ExactAtSamplesAndLinearBetween) {
  const RunData run = LoadRunDir(SharedRunDir());
  const GameState at_sample = InterpolateState(run, run.t[7]);
  EXPECT_EQ(at_sample.p[0], run.states[7].p[0]);
  const GameState between = InterpolateState(run, 0.5 * (run.t[7] + run.t[8]));
  EXPECT_TRUE(between.s[2].isApprox(0.5 * (run.states[7].s[2] + run.states[8].s[2]), 1e-14));
  // Clamped outside [t_0, t_final].
  EXPECT_EQ(InterpolateState(run, -5.0).p[1], run.states.front().p[1]);
  EXPECT_EQ(InterpolateState(run, 1e9).p[1], run.states.back().p[1]);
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
  std::string scenario = kScenario;
  scenario.replace(scenario.find("gain = 1.0"), 10, "gain = 3.0");
  scenario.replace(scenario.find("t_end = 30.0"), 12, "t_end = 80.0");
  ScratchDir scratch;
  WriteRunDir(scratch.path(), scenario.c_str());
  const RunData run = LoadRunDir(scratch.path());
  const CentroidDistances distances = ComputeCentroidDistances(run, 50);
  ASSERT_EQ(distances.t.size(), 50u);
  for (int i = 0; i < run.M(); ++i) {
    EXPECT_LT(distances.agent[static_cast<size_t>(i)].back(),
              0.1 * distances.agent[static_cast<size_t>(i)].front())
        << "agent " << i;
  }
}

// ---------------------------------------------------------------------------
// Static figures.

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
    std::smatch match;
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

TEST(WritePlotsTest, MissingGnuplotIsAOneLineInstruction) {
  const char* saved = std::getenv("PATH");
  const std::string saved_path = saved ? saved : "";
  setenv("PATH", "/nonexistent-covgame-test", 1);
  const RunData run = LoadRunDir(SharedRunDir());
  ScratchDir scratch;
  PlotOptions options;
  options.out_dir = scratch.path();
  try {
    WritePlots(run, options);
    ADD_FAILURE() << "expected ExternalToolError";
  } catch (const ExternalToolError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("gnuplot"), std::string::npos);
    EXPECT_NE(message.find("gnuplot-nox"), std::string::npos);
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  setenv("PATH", saved_path.c_str(), 1);
}

// ---------------------------------------------------------------------------
// Animation.

// Runs ffprobe and returns its JSON report of the first video stream.
json Probe(const fs::path& video) {
  const CommandResult probe = RunShell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,nb_read_frames,pix_fmt:format=duration -of json " +
      Quoted(video));
  EXPECT_EQ(probe.exit_code, 0) << probe.output;
  return json::parse(probe.output, nullptr, false);
}

TEST(WriteAnimationTest, EncodesTheRequestedFramesAndCleansUp) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ASSERT_TRUE(Installed("ffprobe", "ffmpeg"));
  ScratchDir scratch;
  // Load the shared run before TMPDIR moves: under ctest each test is its own
  // process, so this call creates the shared run directory (under TMPDIR).
  const RunData run = LoadRunDir(SharedRunDir());
  // Frames go to TMPDIR; point it at an empty directory to check the cleanup.
  const fs::path tmp = scratch.path() / "tmp";
  fs::create_directories(tmp);
  const char* saved = std::getenv("TMPDIR");
  const std::string saved_tmp = saved ? saved : "";
  setenv("TMPDIR", tmp.c_str(), 1);

  AnimationOptions options;
  options.out_file = scratch.path() / "out" / "movie.mp4";
  options.fps = 10;
  options.duration = 2;
  options.gif = true;
  options.progress = false;
  options.width = 640;
  options.height = 360;
  const AnimationResult result = WriteAnimation(run, options);
  if (saved)
    setenv("TMPDIR", saved_tmp.c_str(), 1);
  else
    unsetenv("TMPDIR");

  EXPECT_EQ(result.frames, 20);
  ASSERT_TRUE(fs::exists(options.out_file));
  EXPECT_GT(fs::file_size(options.out_file), 10u * 1024u);
  const json report = Probe(options.out_file);
  ASSERT_TRUE(report.contains("streams") && !report["streams"].empty()) << report.dump();
  const json& stream = report["streams"][0];
  EXPECT_EQ(stream["width"], 640);
  EXPECT_EQ(stream["height"], 360);
  EXPECT_EQ(stream["pix_fmt"], "yuv420p");
  EXPECT_EQ(stream["codec_name"], result.codec == "libx264" ? "h264" : "mpeg4");
  EXPECT_EQ(std::stoi(stream["nb_read_frames"].get<std::string>()), 20);
  EXPECT_NEAR(std::stod(report["format"]["duration"].get<std::string>()), 2.0, 0.11);

  ASSERT_EQ(result.gif, scratch.path() / "out" / "movie.gif");
  EXPECT_TRUE(fs::exists(result.gif));
  EXPECT_EQ(ReadFile(result.gif).substr(0, 4), "GIF8");
  // No temporaries left: neither the frame directory nor partial outputs.
  for (const auto& entry : fs::directory_iterator(tmp))
    ADD_FAILURE() << "left behind: " << entry.path();
  for (const auto& entry : fs::directory_iterator(scratch.path() / "out")) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }
}

TEST(WriteAnimationTest, RejectsBadOptions) {
  const RunData run = LoadRunDir(SharedRunDir());
  AnimationOptions options;
  options.fps = 0;
  EXPECT_THROW(WriteAnimation(run, options), std::invalid_argument);
  options.fps = 30;
  options.width = 641;
  EXPECT_THROW(WriteAnimation(run, options), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Viewer.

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
}

// ---------------------------------------------------------------------------
// The subcommands, end to end through the executable.

// Every regular file under `dir`, as paths relative to it.
std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(dir, error);
       it != fs::recursive_directory_iterator();
       ++it) {
    if (it->is_regular_file()) files.push_back(fs::relative(it->path(), dir).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(CommandsTest, PlotViewAnimateFromARunDir) {
  const fs::path cli = COVGAME_CLI_PATH;
  ASSERT_TRUE(fs::exists(cli)) << "covgame executable not built: " << cli;
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));

  ScratchDir scratch;
  const fs::path run = scratch.path() / "run";
  fs::copy(SharedRunDir(), run);

  const CommandResult view = RunShell(Quoted(cli) + " view " + Quoted(run));
  ASSERT_EQ(view.exit_code, 0) << view.output;
  ASSERT_TRUE(fs::exists(run / "viewer.html"));
  EXPECT_GT(fs::file_size(run / "viewer.html"), 30u * 1024u);

  const CommandResult plot = RunShell(Quoted(cli) + " plot " + Quoted(run));
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  for (const char* name : {"trajectories", "distance", "payoff", "lyapunov_ratio"}) {
    SCOPED_TRACE(name);
    const fs::path png = run / "figures" / (std::string(name) + ".png");
    const fs::path svg = run / "figures" / (std::string(name) + ".svg");
    ASSERT_TRUE(fs::exists(png));
    ASSERT_TRUE(fs::exists(svg));
    ASSERT_TRUE(fs::exists(run / "figures" / (std::string(name) + ".gp")));
    EXPECT_EQ(PngSize(png), (std::array<int, 2>{kFigureWidthPx, kFigureHeightPx}));
    EXPECT_GT(fs::file_size(png), 15u * 1024u);  // a blank 1050x780 PNG is ~5 KB
    EXPECT_GT(fs::file_size(svg), 5u * 1024u);
    EXPECT_NE(plot.output.find(png.string()), std::string::npos)
        << "plot should print the paths it wrote";
  }
  // No staging directory is left behind.
  for (const auto& entry : fs::directory_iterator(run)) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }

  const CommandResult animate =
      RunShell(Quoted(cli) + " animate " + Quoted(run) + " --fps 5 --duration 1 --gif -q");
  ASSERT_EQ(animate.exit_code, 0) << animate.output;
  ASSERT_TRUE(fs::exists(run / "animation.mp4"));
  ASSERT_TRUE(fs::exists(run / "animation.gif"));
  EXPECT_GT(fs::file_size(run / "animation.mp4"), 10u * 1024u);
  EXPECT_EQ(ReadFile(run / "animation.gif").substr(0, 4), "GIF8");
}

// A user mistake in the run directory is one line on stderr naming the file,
// exit status 2, and nothing written.
TEST(CommandsTest, BadRunDirIsOneLineExitTwoAndNoOutput) {
  const fs::path cli = COVGAME_CLI_PATH;
  ASSERT_TRUE(fs::exists(cli)) << "covgame executable not built: " << cli;
  ScratchDir scratch;

  auto expect_user_error = [&](const fs::path& run, const std::string& names) {
    for (const char* command : {"plot", "animate", "view"}) {
      SCOPED_TRACE(std::string(command) + " " + run.string());
      const std::vector<std::string> before = FilesUnder(scratch.path());
      const CommandResult reported = RunShell(Quoted(cli) + " " + command + " " + Quoted(run));
      EXPECT_EQ(reported.exit_code, 2) << reported.output;
      EXPECT_NE(reported.output.find(names), std::string::npos) << reported.output;
      EXPECT_EQ(std::count(reported.output.begin(), reported.output.end(), '\n'), 1)
          << reported.output;
      EXPECT_EQ(reported.output.rfind("covgame: error: ", 0), 0u) << reported.output;
      EXPECT_EQ(FilesUnder(scratch.path()), before) << "a failed " << command << " wrote files";
    }
  };

  expect_user_error(scratch.path() / "nope", "not a directory");

  const fs::path no_csv = scratch.path() / "no_csv";
  fs::create_directories(no_csv);
  fs::copy_file(SharedRunDir() / "summary.json", no_csv / "summary.json");
  expect_user_error(no_csv, (no_csv / "trajectory.csv").string());

  const fs::path bad_csv = scratch.path() / "bad_csv";
  fs::create_directories(bad_csv);
  fs::copy_file(SharedRunDir() / "summary.json", bad_csv / "summary.json");
  {
    std::ofstream csv(bad_csv / "trajectory.csv");
    csv << ReadFile(SharedRunDir() / "trajectory.csv").substr(0, 2000) << "\n1.5,abc\n";
  }
  expect_user_error(bad_csv, (bad_csv / "trajectory.csv").string() + ":");

  const fs::path bad_json = scratch.path() / "bad_json";
  fs::create_directories(bad_json);
  fs::copy_file(SharedRunDir() / "trajectory.csv", bad_json / "trajectory.csv");
  {
    std::ofstream json_file(bad_json / "summary.json");
    json_file << "{\"scenario\": ";
  }
  expect_user_error(bad_json, (bad_json / "summary.json").string());

  const CommandResult bad_fps =
      RunShell(Quoted(cli) + " animate " + Quoted(SharedRunDir()) + " --fps 0");
  EXPECT_EQ(bad_fps.exit_code, 2) << bad_fps.output;
  EXPECT_NE(bad_fps.output.find("--fps"), std::string::npos) << bad_fps.output;
}

}  // namespace
}  // namespace covgame
