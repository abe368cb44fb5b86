// Tests of the limits of scenario input (src/io/scenario.cc): integers a
// double cannot hold, --set values that are documents, oversized and
// non-regular files, and echoed keys that would flood the terminal. Each
// rejection is a ScenarioError whose one-line message names the key.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "covgame/io/scenario.h"

namespace covgame {
namespace {

const char* const kSource = "limits.toml";

const std::string kValid = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 3.0
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
)";

std::string Replace(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in kValid";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The ScenarioError message of parsing `text`, or "" (with a failure) if it
// was accepted.
std::string ErrorOf(const std::string& text, const ScenarioOverrides& overrides = {}) {
  try {
    ParseScenario(text, kSource, overrides);
  } catch (const ScenarioError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    EXPECT_EQ(message.rfind(std::string(kSource) + ": ", 0), 0u) << message;
    return message;
  }
  ADD_FAILURE() << "accepted the input";
  return "";
}

// 2^53 + 1, the smallest positive integer a double cannot hold.
const std::string kTwoTo53Plus1 = "9007199254740993";

TEST(ScenarioLimitsTest, IntegerBeyondTwoTo53IsRejectedNamingTheKey) {
  const std::string gain = ErrorOf(Replace("gain = 3.0", "gain = -" + kTwoTo53Plus1));
  EXPECT_NE(gain.find("agents.gain: integer -" + kTwoTo53Plus1), std::string::npos) << gain;
  EXPECT_NE(gain.find("2^53"), std::string::npos) << gain;
  const std::string position = ErrorOf(Replace("[33.0, 17.0]", "[9223372036854775807, 17]"));
  EXPECT_NE(position.find("agents.positions[0][0]"), std::string::npos) << position;
  const std::string tol = ErrorOf(kValid + "[simulation]\nconverge_tol = -9223372036854775808\n");
  EXPECT_NE(tol.find("simulation.converge_tol"), std::string::npos) << tol;
}

TEST(ScenarioLimitsTest, IntegersUpToTwoTo53AreExact) {
  // 2^53 itself is exact; as a gain it is accepted and read exactly.
  const Scenario scenario =
      ParseScenario(Replace("gain = 3.0", "gain = 9007199254740992"), kSource);
  EXPECT_EQ(scenario.params.k_p, 9007199254740992.0);
}

TEST(ScenarioLimitsTest, SetIntegerBeyondTwoTo53IsRejectedEveryTime) {
  // The empty optional was dereferenced nondeterministically; a repeat must
  // give the same answer each time.
  for (int repeat = 0; repeat < 3; ++repeat) {
    const std::string message = ErrorOf(kValid, {{"agents.gain", "-" + kTwoTo53Plus1}});
    EXPECT_NE(message.find("agents.gain (from --set agents.gain): integer"), std::string::npos)
        << message;
  }
}

TEST(ScenarioLimitsTest, SetParsesOneValueNotADocument) {
  const std::string message = ErrorOf(kValid, {{"agents.gain", "2\n[evil]\nx=1"}});
  EXPECT_NE(message.find("--set agents.gain: cannot parse value"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  ErrorOf(kValid, {{"agents.gain", "2\r[evil]"}});
  // A trailing key on the same line is not one value either.
  ErrorOf(kValid, {{"agents.gain", "2 y = 3"}});
}

TEST(ScenarioLimitsTest, LongUnknownKeyIsTruncatedInTheMessage) {
  const std::string key(1 << 20, 'k');
  const std::string message = ErrorOf(key + " = 1\n" + kValid);
  EXPECT_LT(message.size(), 400u) << message.substr(0, 400);
  const std::string set_message = ErrorOf(kValid, {{key, "1"}});
  EXPECT_LT(set_message.size(), 1000u);
  EXPECT_NE(set_message.find("characters"), std::string::npos);
}

TEST(ScenarioLimitsTest, NonRegularFileIsRefused) {
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("covgame_fifo_" + std::to_string(getpid())))
          .string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // Before the check this blocked forever in open(2); a FIFO must be refused
  // without being opened.
  try {
    LoadScenario(fifo);
    ADD_FAILURE() << "accepted a FIFO";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("not a regular file"), std::string::npos)
        << error.what();
  }
  std::filesystem::remove(fifo);
  EXPECT_THROW(LoadScenario("/dev/zero"), ScenarioError);
}

TEST(ScenarioLimitsTest, OversizedFileIsRefused) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("covgame_big_" + std::to_string(getpid()) + ".toml");
  {
    std::ofstream out(path, std::ios::binary);
    out << kValid;
  }
  // A sparse file past the cap: no disk space used.
  std::filesystem::resize_file(path, std::uintmax_t{65} << 20);
  try {
    LoadScenario(path.string());
    ADD_FAILURE() << "accepted a 65 MB scenario";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("bytes, more than the"), std::string::npos)
        << error.what();
  }
  std::filesystem::remove(path);
}

TEST(ScenarioLimitsTest, SigmaOutsideTheAcceptedRangeSaysTheRange) {
  // Diameter 150 sqrt 2 = 212.13: the range is [0.0212, 2.12e6].
  for (const char* sigma : {"1e-155", "1e-310", "0.02", "3e6", "1e130"}) {
    const std::string message = ErrorOf(Replace("sigma = 20.0", std::string("sigma = ") + sigma));
    EXPECT_NE(message.find("adversaries.sigma: is "), std::string::npos) << message;
    EXPECT_NE(message.find("outside [0.021213203435596"), std::string::npos) << message;
    EXPECT_NE(message.find("domain diameter"), std::string::npos) << message;
  }
  const std::string listed = ErrorOf(Replace("sigma = 20.0", "sigma = [10, 20, 1e-300]"));
  EXPECT_NE(listed.find("adversaries.sigma[2]"), std::string::npos) << listed;
}

TEST(ScenarioLimitsTest, GainOutsideTheAcceptedRangeSaysTheRange) {
  const std::string message = ErrorOf(Replace("gain = 1.0", "gain = 1e308"));
  EXPECT_NE(message.find("adversaries.gain: is 1e+308, outside [1e-100, 1e100]"), std::string::npos)
      << message;
  ErrorOf(Replace("gain = 3.0", "gain = 1e-101"));
}

TEST(ScenarioLimitsTest, TinyOutputDtIsRejectedWithTheLimit) {
  for (const char* dt : {"1e-300", "1e-7", "0.0003"}) {
    const std::string message = ErrorOf(kValid, {{"simulation.output_dt", dt}});
    EXPECT_NE(message.find("simulation.output_dt (from --set simulation.output_dt): is "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("more than 1000000 samples"), std::string::npos) << message;
    EXPECT_NE(message.find("choose output_dt >= t_end / 1000000 = 0.00029999999999999997"),
              std::string::npos)
        << message;
  }
  // 300 / 0.0003001 < 10^6 samples: accepted.
  EXPECT_NO_THROW(ParseScenario(kValid, kSource, {{"simulation.output_dt", "0.0003001"}}));
}

TEST(ScenarioLimitsTest, HugeDomainSaysTheCoordinateLimit) {
  const std::string message =
      ErrorOf(Replace("[[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]",
                      "[[0.0, 0.0], [1e200, 0.0], [1e200, 1e200], [0.0, 1e200]]"));
  EXPECT_NE(message.find("domain.vertices[1]: has a coordinate beyond 1e100"), std::string::npos)
      << message;
}

// 10^5 agents on a grid of spacing 0.47 with one coincident pair at the end
// of the list: the k-d tree finds it (the pairwise check took 18 s on 10^5
// agents; the whole parse now takes about a second).
TEST(ScenarioLimitsTest, CoincidenceCheckScalesToManyAgents) {
  constexpr int kSide = 316;  // 316^2 = 99856 agents
  std::string positions = "positions = [";
  for (int k = 0; k < kSide * kSide; ++k) {
    const int i = k % kSide;
    const int j = k / kSide;
    // Agent 99850 is put on agent 99840 (i = 300, j = 315), so that a
    // pairwise scan meets the pair only after ~5e9 distance tests.
    const double x = k == 99850 ? 0.5 + 0.47 * 300 : 0.5 + 0.47 * i;
    const double y = k == 99850 ? 0.5 + 0.47 * 315 : 0.5 + 0.47 * j;
    positions += (k > 0 ? ", [" : "[") + std::to_string(x) + ", " + std::to_string(y) + "]";
  }
  positions += "]";
  const std::string text =
      Replace("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", positions);
  const auto start = std::chrono::steady_clock::now();
  const std::string message = ErrorOf(text);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(message.find("agents.positions[99850]: coincides with agents.positions[99840]"),
            std::string::npos)
      << message.substr(0, 300);
  // A generous bound for a shared machine: the pairwise check alone needs
  // 5e9 distance tests.
  EXPECT_LT(seconds, 8.0);
}

}  // namespace
}  // namespace covgame
