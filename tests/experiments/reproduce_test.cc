// Tests of `covgame reproduce` (covgame/experiments/reproduce.h): every figure and
// report.md are written, images have the house size, and the report's
// covgame column is computed (it agrees with an independent computation and
// changes when an example input changes). The time a reproduction takes is
// measured by bench/reproduce_bench.cc, not here.
#include "covgame/experiments/reproduce.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "covgame/game/reduced_game.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/gnuplot.h"

namespace covgame {
namespace {
namespace fs = std::filesystem;

const fs::path kExamples = fs::path(COVGAME_SOURCE_DIR) / "examples";

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("covgame-reproduce-test-" + name);
  fs::remove_all(dir);
  return dir;
}

// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian).
std::pair<int, int> PngSize(const fs::path& png) {
  std::ifstream in(png, std::ios::binary);
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  auto be32 = [&](int at) {
    return (header[at] << 24) | (header[at + 1] << 16) | (header[at + 2] << 8) | header[at + 3];
  };
  return {be32(16), be32(20)};
}

const ClaimRow* FindRow(const ReproduceResult& result, const std::string& id) {
  for (const ClaimRow& row : result.rows) {
    if (row.id == id) return &row;
  }
  return nullptr;
}

TEST(Reproduce, WritesEveryFigureAndTheReport) {
  ReproduceOptions options;
  options.out_dir = FreshDir("full");
  options.examples_dir = kExamples;
  const ReproduceResult result = Reproduce(options);
  for (const char* name : {"trajectories_a",
                           "trajectories_b",
                           "distance",
                           "payoff",
                           "eigenvalues",
                           "nash_3v1_a",
                           "nash_3v1_b",
                           "hessian_3v1"}) {
    const fs::path png = options.out_dir / (std::string(name) + ".png");
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_GT(fs::file_size(options.out_dir / (std::string(name) + ".svg")), 1000u) << name;
    EXPECT_TRUE(fs::exists(options.out_dir / (std::string(name) + ".gp"))) << name;
    EXPECT_EQ(PngSize(png), std::make_pair(kFigureWidthPx, kFigureHeightPx)) << name;
    EXPECT_GT(fs::file_size(png), 20000u) << name << ": nearly blank image";
  }
  const auto script = [&](const char* name) {
    std::ifstream gp(options.out_dir / (std::string(name) + ".gp"));
    std::stringstream text;
    text << gp.rdbuf();
    return text.str();
  };
  // No key over the data: the distance figure's key sits below the graph
  // (the gamma = 1 cycle runs under the top right corner), and the 3-vs-1
  // maps' keys start at the map's top, below the title, which is wider than
  // the map and would otherwise run into the key's first row.
  const std::string distance = script("distance");
  EXPECT_NE(distance.find("set key at screen 0.5, screen 0.01 center bottom"), std::string::npos);
  EXPECT_EQ(distance.find("set key top"), std::string::npos);
  for (const char* name : {"nash_3v1_a", "nash_3v1_b", "trajectories_a"}) {
    const std::string map = script(name);
    EXPECT_NE(map.find("set title"), std::string::npos) << name;
    EXPECT_NE(map.find("set tmargin at screen 0.91"), std::string::npos) << name;
    EXPECT_NE(map.find("set key at screen 0.705, screen 0.91 "), std::string::npos) << name;
  }
  // The 3-vs-1 titles name both blocks' definiteness (H_pp and H_ss).
  EXPECT_NE(script("nash_3v1_b").find("local Nash ({/:Italic H}_{pp} ≻ 0, {/:Italic H}_{ss} ≺ 0)"),
            std::string::npos)
      << script("nash_3v1_b");
  std::ifstream in(options.out_dir / "report.md");
  std::stringstream report;
  report << in.rdbuf();
  // One table line per row, each with a verdict.
  int table_rows = 0;
  for (std::string line; std::getline(report, line);) {
    if (line.rfind("| ", 0) == 0 && (line.find("| agrees |") != std::string::npos ||
                                     line.find("**differs**") != std::string::npos))
      ++table_rows;
  }
  EXPECT_EQ(table_rows, static_cast<int>(result.rows.size()));
  EXPECT_GE(result.rows.size(), 25u);
}

TEST(Reproduce, ReportValuesAreComputed) {
  ReproduceOptions options;
  options.out_dir = FreshDir("values");
  options.examples_dir = kExamples;
  options.figures = false;
  const ReproduceResult base = Reproduce(options);
  // epsilon_c is the positive root of H_ss(epsilon) (Sec. 4.1), printed to
  // 6 decimals: H_ss changes sign within half a unit of the last printed
  // digit of the reported value (a check through MidpointHessianSS, not
  // through EpsilonCritical's root finder).
  const ClaimRow* epsilon = FindRow(base, "epsilon_c");
  ASSERT_NE(epsilon, nullptr);
  const double reported = std::strtod(epsilon->covgame.c_str(), nullptr);
  EXPECT_LT(MidpointHessianSS(reported - 5e-7), 0.0) << epsilon->covgame;
  EXPECT_GT(MidpointHessianSS(reported + 5e-7), 0.0) << epsilon->covgame;
  const ClaimRow* nash60 = FindRow(base, "3v1_sigma60_nash");
  ASSERT_NE(nash60, nullptr);
  EXPECT_TRUE(nash60->agrees) << nash60->covgame;

  // sigma = 20: the rows are about the equilibrium `covgame analyze` finds
  // (Newton converges; it is unstable), not about the run's end state.
  const ClaimRow* equilibrium20 = FindRow(base, "3v1_sigma20_equilibrium");
  ASSERT_NE(equilibrium20, nullptr);
  EXPECT_NE(equilibrium20->covgame.find("Newton converged"), std::string::npos)
      << equilibrium20->covgame;
  EXPECT_NE(equilibrium20->covgame.find("unstable: a real eigenvalue +"), std::string::npos)
      << equilibrium20->covgame;
  for (const char* id : {"3v1_sigma20_hpp", "3v1_sigma20_hss", "3v1_sigma20_nash"}) {
    const ClaimRow* row = FindRow(base, id);
    ASSERT_NE(row, nullptr) << id;
    EXPECT_EQ(row->covgame.find("end state"), std::string::npos) << id << ": " << row->covgame;
  }
  // The gamma = 3 example converges as shipped, and the gamma = 1.2 fixed
  // point is that equilibrium up to a symmetry of the square.
  const ClaimRow* fixed3 = FindRow(base, "gamma3_fixed");
  ASSERT_NE(fixed3, nullptr);
  EXPECT_TRUE(fixed3->agrees) << fixed3->covgame;
  EXPECT_NE(fixed3->covgame.find("status converged"), std::string::npos) << fixed3->covgame;
  const ClaimRow* eigen = FindRow(base, "eigen_crossing");
  ASSERT_NE(eigen, nullptr);
  EXPECT_NE(eigen->note.find("the γ = 3 equilibrium mapped by"), std::string::npos) << eigen->note;
  // Section 3: the gamma_c bound is tested and called sufficient, not necessary.
  const ClaimRow* gamma_c = FindRow(base, "gamma_c_sufficient");
  ASSERT_NE(gamma_c, nullptr);
  EXPECT_TRUE(gamma_c->agrees) << gamma_c->covgame;
  EXPECT_NE(gamma_c->note.find("sufficient, not necessary"), std::string::npos) << gamma_c->note;
  const ClaimRow* cycle = FindRow(base, "gamma1_cycle");
  ASSERT_NE(cycle, nullptr);
  EXPECT_NE(cycle->covgame.find("multiplicity 1"), std::string::npos) << cycle->covgame;

  // The runs behind the figures are kept as run directories.
  ASSERT_EQ(base.run_dirs.size(), 4u);
  for (const fs::path& run_dir : base.run_dirs) {
    SCOPED_TRACE(run_dir.string());
    EXPECT_EQ(run_dir.parent_path(), options.out_dir / "runs");
    const RunData run = LoadRunDir(run_dir);
    EXPECT_GT(run.size(), 10);
  }

  // The same pipeline on an altered sigma = 60 input (sigma = 20 instead):
  // the sigma-60 rows must follow the input, not a stored value.
  const fs::path altered = FreshDir("examples");
  fs::create_directories(altered);
  for (const auto& entry : fs::directory_iterator(kExamples))
    fs::copy(entry.path(), altered / entry.path().filename());
  {
    std::ifstream in(kExamples / "paper_3v1_sigma60.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::string toml = text.str();
    const size_t at = toml.find("sigma = 60.0");
    ASSERT_NE(at, std::string::npos);
    toml.replace(at, 12, "sigma = 30.0");
    std::ofstream(altered / "paper_3v1_sigma60.toml") << toml;
  }
  options.examples_dir = altered;
  const ReproduceResult changed = Reproduce(options);
  const ClaimRow* agents = FindRow(changed, "3v1_sigma60_agents");
  const ClaimRow* base_agents = FindRow(base, "3v1_sigma60_agents");
  ASSERT_NE(agents, nullptr);
  ASSERT_NE(base_agents, nullptr);
  EXPECT_NE(agents->covgame, base_agents->covgame);
  EXPECT_FALSE(agents->agrees);
}

// A missing example is reported before any section runs (not after the
// minutes of Section 4 and 5.1), and nothing is written.
TEST(Reproduce, ChecksEveryExampleBeforeRunning) {
  const fs::path partial = FreshDir("partial-examples");
  fs::create_directories(partial);
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    if (entry.path().filename() != "paper_3v1_sigma60.toml")
      fs::copy(entry.path(), partial / entry.path().filename());
  }
  ReproduceOptions options;
  options.out_dir = FreshDir("partial");
  options.examples_dir = partial;
  options.figures = false;
  options.progress = true;
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(Reproduce(options), std::runtime_error);
  const std::string progress = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(progress.find("Section"), std::string::npos) << progress;
  EXPECT_FALSE(fs::exists(options.out_dir));
}

TEST(Reproduce, MissingExamplesIsAUserError) {
  ReproduceOptions options;
  options.out_dir = FreshDir("missing");
  options.examples_dir = FreshDir("no-such-dir");
  options.figures = false;
  EXPECT_THROW(Reproduce(options), std::runtime_error);
}

}  // namespace
}  // namespace covgame
