// The bad-input corpus (tests/bad_inputs/cases.tsv) against the built
// covgame: every case exits with its code and prints exactly one line
// "covgame: error: ..." holding its message fragment, and writes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "internal/subprocess.h"

namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(COVGAME_SOURCE_DIR) / "tests" / "bad_inputs";

struct BadInput {
  int line = 0;
  std::string file;
  std::string command;
  std::vector<std::string> arguments;
  int exit_code = 0;
  std::string fragment;
};

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(text);
  while (std::getline(in, field, separator)) fields.push_back(field);
  return fields;
}

// "\n" in an argument stands for a newline.
std::string Unescape(std::string text) {
  for (std::size_t at = text.find("\\n"); at != std::string::npos; at = text.find("\\n", at)) {
    text.replace(at, 2, "\n");
    ++at;
  }
  return text;
}

std::vector<BadInput> ReadCases() {
  std::vector<BadInput> cases;
  std::ifstream in(kCorpus / "cases.tsv");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = Split(line, '\t');
    EXPECT_EQ(fields.size(), 5u) << "cases.tsv:" << number << ": want 5 tab-separated fields";
    if (fields.size() != 5) continue;
    BadInput c;
    c.line = number;
    c.file = fields[0];
    c.command = fields[1];
    if (fields[2] != "-") {
      for (const std::string& argument : Split(fields[2], ' ')) {
        c.arguments.push_back(Unescape(argument));
      }
    }
    c.exit_code = std::stoi(fields[3]);
    c.fragment = fields[4];
    cases.push_back(c);
  }
  return cases;
}

TEST(BadInputsTest, EveryCaseFailsWithItsCodeAndOneLineNamingTheProblem) {
  const std::vector<BadInput> cases = ReadCases();
  ASSERT_GE(cases.size(), 40u) << "the corpus is missing or truncated";
  const fs::path scratch =
      fs::temp_directory_path() / ("covgame_bad_inputs_" + std::to_string(getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  for (const BadInput& c : cases) {
    SCOPED_TRACE("cases.tsv:" + std::to_string(c.line) + " " + c.file);
    const fs::path file = fs::path(c.file).is_absolute() ? fs::path(c.file) : kCorpus / c.file;
    std::vector<std::string> argv = {COVGAME_CLI_PATH, c.command, file.string()};
    bool has_out = false;
    for (const std::string& argument : c.arguments) has_out = has_out || argument == "--out";
    const fs::path out = scratch / ("out_" + std::to_string(c.line));
    if (c.command != "eval" && !has_out) {
      argv.push_back("--out");
      argv.push_back(out.string());
    }
    argv.insert(argv.end(), c.arguments.begin(), c.arguments.end());
    const covgame::internal::ProcessResult result = covgame::internal::RunProcess(argv, scratch);
    EXPECT_EQ(result.exit_code, c.exit_code) << result.output;
    const std::vector<std::string> lines = Split(result.output, '\n');
    EXPECT_EQ(lines.size(), 1u) << "want one line, got: " << result.output;
    EXPECT_EQ(result.output.rfind("covgame: error: ", 0), 0u) << result.output;
    EXPECT_NE(result.output.find(c.fragment), std::string::npos)
        << "no '" << c.fragment << "' in: " << result.output;
    EXPECT_FALSE(fs::exists(out)) << "an output directory was created";
  }
  fs::remove_all(scratch);
}

}  // namespace
