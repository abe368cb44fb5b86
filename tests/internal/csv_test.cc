// The CSV dialect (src/internal/csv.h): what CsvRecord writes,
// ParseCsvRecord reads back field for field; malformed records are refused.
#include "internal/csv.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace covgame::internal {
namespace {

TEST(CsvTest, FieldsNeedingQuotesAreQuoted) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two lines\"");
}

TEST(CsvTest, RecordsRoundTrip) {
  const std::vector<std::vector<std::string>> records = {
      {"index", "gamma", "reason"},
      {"0", "1.5", "step size underflow at t = 3, x = (1, 2)"},
      {"", "", ""},
      {"\"quoted\"", ",", "\"\""},
      {"single"},
  };
  for (const std::vector<std::string>& fields : records) {
    std::vector<std::string> parsed;
    ASSERT_TRUE(ParseCsvRecord(CsvRecord(fields), parsed)) << CsvRecord(fields);
    EXPECT_EQ(parsed, fields) << CsvRecord(fields);
  }
}

TEST(CsvTest, ParsesPlainLinesAndCarriageReturns) {
  std::vector<std::string> fields;
  ASSERT_TRUE(ParseCsvRecord("t,H,1e-3,\r", fields));
  EXPECT_EQ(fields, (std::vector<std::string>{"t", "H", "1e-3", ""}));
}

TEST(CsvTest, RejectsMalformedRecords) {
  std::vector<std::string> fields;
  EXPECT_FALSE(ParseCsvRecord("a,\"unterminated", fields));
  EXPECT_FALSE(ParseCsvRecord("a,\"closed\"junk,b", fields));
  EXPECT_FALSE(ParseCsvRecord("a,b\"c", fields));
}

}  // namespace
}  // namespace covgame::internal
