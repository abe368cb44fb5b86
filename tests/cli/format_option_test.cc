// `--format LIST` on every command that writes figures (plot, phase,
// bifurcate, delay-chart, reproduce): one shared option, checked before any
// work, with a one-line error naming --format and the bad entry.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace covgame {
namespace {

using testing::CommandResult;
using testing::RunShell;

const std::string kExamples = std::string(COVGAME_SOURCE_DIR) + "/examples";

TEST(FormatOptionTest, EveryFigureCommandTakesFormat) {
  for (const char* command : {"plot", "phase", "bifurcate", "delay-chart", "reproduce"}) {
    SCOPED_TRACE(command);
    const CommandResult help = RunShell(std::string(COVGAME_CLI_PATH) + " " + command + " --help");
    EXPECT_EQ(help.exit_code, 0) << help.output;
    EXPECT_NE(help.output.find("--format LIST"), std::string::npos) << help.output;
    EXPECT_NE(help.output.find("png, svg, pdf"), std::string::npos) << help.output;
  }
}

// A bad format is refused before the command does anything else: before it
// reads its inputs or checks its output directory (these paths cannot exist,
// so a command that ran anyway would write nothing).
TEST(FormatOptionTest, BadFormatIsOneLineNamingTheFlag) {
  const std::string scenario = kExamples + "/paper_3v3_gamma1.toml";
  const std::vector<std::string> commands = {
      "plot /nonexistent/covgame-run",
      "phase /nonexistent/covgame-sweep",
      "bifurcate " + scenario + " --gamma 0.5:2 --out /nonexistent/covgame-out",
      "delay-chart " + scenario + " --gamma 1:2 --tau 0.1:1 --out /nonexistent/covgame-out",
      "reproduce --out /nonexistent/covgame-out --examples " + kExamples};
  for (const std::string& command : commands) {
    SCOPED_TRACE(command);
    const CommandResult run =
        RunShell(std::string(COVGAME_CLI_PATH) + " " + command + " --format png,jpeg");
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("--format: 'jpeg' is not a figure format"), std::string::npos)
        << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  }
}

}  // namespace
}  // namespace covgame
