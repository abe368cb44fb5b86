// Tests of a sweep's results file (io/sweep_results.h): rows appended in any
// order end sorted, resume keeps complete rows and drops a truncated one,
// and the reader returns the rows and rejects a truncated line.
#include "covgame/io/sweep_results.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "covgame/io/run_directory.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = std::string(COVGAME_SOURCE_DIR) + "/examples";

const char* kSweepText = R"(
base = "paper_3v3_gamma3.toml"
[grid]
agents.gain = [1.0, 2.5, 3.0]
)";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

SweepRunResult Result(int index) {
  SweepRunResult result;
  result.index = index;
  result.status = "converged";
  result.t_final = 12.5 + index;
  result.final_H = 0.1;
  result.field_evaluations = 100 + index;
  // A reason quoted for its comma and quotes, one only put on one line.
  result.reason = index == 1   ? "a reason, with \"quotes\"\nand a line break"
                  : index == 2 ? "line one\nline two"
                               : "";
  return result;
}

class SweepResultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("covgame_sweep_results_test_" + std::string(info->name()) +
                                        "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SweepResultsTest, RowsInCompletionOrderEndSortedAndReadBack) {
  const SweepSpec spec = ParseSweep(kSweepText, "test.toml", kExamples);
  {
    SweepResultsFile file(dir_.string(), spec, false);
    EXPECT_EQ(file.Pending(), (std::vector<int>{0, 1, 2}));
    for (const int index : {2, 0}) file.Append(index, SweepCsvRow(spec, Result(index)));
    EXPECT_FALSE(file.FinishSorted());  // run 1 is missing
    file.Append(1, SweepCsvRow(spec, Result(1)));
    EXPECT_TRUE(file.FinishSorted());
  }
  const std::string text = ReadFile(dir_ / kSweepResultsName);
  EXPECT_EQ(text,
            SweepCsvHeader(spec) + SweepCsvRow(spec, Result(0)) + SweepCsvRow(spec, Result(1)) +
                SweepCsvRow(spec, Result(2)));
  // The reason is one quoted field on one line.
  EXPECT_NE(text.find(",\"a reason, with \"\"quotes\"\" and a line break\"\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find(",line one line two\n"), std::string::npos) << text;

  SweepResultsReader reader(dir_);
  EXPECT_EQ(reader.header().front(), "index");
  ASSERT_TRUE(reader.Column("agents.gain").has_value());
  const std::size_t gain = *reader.Column("agents.gain");
  const std::size_t reason = *reader.Column("reason");
  std::vector<std::string> fields;
  ASSERT_TRUE(reader.Next(fields));
  EXPECT_EQ(fields[0], "0");
  EXPECT_EQ(fields[gain], "1");
  ASSERT_TRUE(reader.Next(fields));
  EXPECT_EQ(reader.line_number(), 3);
  EXPECT_EQ(fields[gain], "2.5");
  EXPECT_EQ(fields[reason], "a reason, with \"quotes\" and a line break");
  ASSERT_TRUE(reader.Next(fields));
  EXPECT_FALSE(reader.Next(fields));
  // The sweep copy loads from the directory and gives the same runs.
  const SweepSpec copy = LoadSweep((dir_ / kSweepCopyName).string());
  EXPECT_EQ(copy.values, spec.values);
}

TEST_F(SweepResultsTest, ResumeKeepsCompleteRowsAndDropsATruncatedOne) {
  const SweepSpec spec = ParseSweep(kSweepText, "test.toml", kExamples);
  fs::create_directories(dir_);
  const std::string row2 = SweepCsvRow(spec, Result(2));
  std::ofstream(dir_ / kSweepResultsName, std::ios::binary)
      << SweepCsvHeader(spec) << row2 << SweepCsvRow(spec, Result(0)).substr(0, 5);
  EXPECT_THROW(SweepResultsFile(dir_.string(), spec, false), OutputError);
  SweepResultsFile file(dir_.string(), spec, true);
  EXPECT_EQ(file.done_count(), 1);
  EXPECT_EQ(file.Pending(), (std::vector<int>{0, 1}));
  EXPECT_EQ(ReadFile(dir_ / kSweepResultsName), SweepCsvHeader(spec) + row2);
}

TEST_F(SweepResultsTest, ResumeRefusesAnotherSweepsFile) {
  const SweepSpec spec = ParseSweep(kSweepText, "test.toml", kExamples);
  fs::create_directories(dir_);
  std::ofstream(dir_ / kSweepResultsName, std::ios::binary) << "index,other,status\n0,1,t_end\n";
  EXPECT_THROW(SweepResultsFile(dir_.string(), spec, true), ScenarioError);
}

TEST_F(SweepResultsTest, ReaderRejectsATruncatedLineAndAMissingFile) {
  EXPECT_THROW(SweepResultsReader{dir_}, SweepResultsError);
  fs::create_directories(dir_);
  std::ofstream(dir_ / kSweepResultsName, std::ios::binary) << "index,status\n0,converged\n\n1\n";
  SweepResultsReader reader(dir_);
  std::vector<std::string> fields;
  ASSERT_TRUE(reader.Next(fields));
  try {
    reader.Next(fields);
    FAIL() << "no error";
  } catch (const SweepResultsError& error) {
    EXPECT_NE(std::string(error.what()).find("line 4 has 1 fields, the header 2"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace covgame
