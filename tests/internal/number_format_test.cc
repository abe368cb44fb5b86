// Number formatting (src/internal/number_format.h): the shortest form
// round-trips every double, and is the shortest that does.
#include "internal/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace covgame::internal {
namespace {

TEST(NumberFormatTest, ShortestExamples) {
  EXPECT_EQ(FormatShortest(0.1), "0.1");
  EXPECT_EQ(FormatShortest(3.0), "3");
  EXPECT_EQ(FormatShortest(-2.5), "-2.5");
  EXPECT_EQ(FormatShortest(1e300), "1e+300");
  EXPECT_EQ(FormatShortest(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatShortest(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(FormatShortest(std::nan("")), "nan");
  EXPECT_EQ(FormatGnuplot(std::nan("")), "NaN");
  EXPECT_EQ(FormatGnuplot(0.25), "0.25");
}

// Every double written and read back with strtod is the same double, and no
// shorter %.{d}g spelling would round-trip.
TEST(NumberFormatTest, ShortestRoundTripsAndIsShortest) {
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<unsigned long long> bits;
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    const unsigned long long b = bits(rng);
    double value;
    static_assert(sizeof(value) == sizeof(b));
    std::memcpy(&value, &b, sizeof(value));
    if (!std::isfinite(value)) continue;
    ++checked;
    const std::string text = FormatShortest(value);
    ASSERT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
    // Never longer than the 17-digit form.
    EXPECT_LE(text.size(), FormatSignificant(value, 17).size()) << text;
    // A large integer may come out in exact fixed form (to_chars picks the
    // fewer characters); otherwise the digits are the fewest that round-trip.
    if (text.find_first_of(".e") == std::string::npos) continue;
    // Significant digits of `text`: its mantissa's digits from the first
    // to the last non-zero one.
    const std::string mantissa = text.substr(0, text.find('e'));
    const std::size_t first = mantissa.find_first_of("123456789");
    const std::size_t last = mantissa.find_last_of("123456789");
    int digits = 0;
    for (std::size_t c = first; first != std::string::npos && c <= last; ++c) {
      digits += mantissa[c] >= '0' && mantissa[c] <= '9';
    }
    if (digits > 1) {
      const std::string shorter = FormatSignificant(value, digits - 1);
      EXPECT_NE(std::strtod(shorter.c_str(), nullptr), value) << text << " vs " << shorter;
    }
  }
  EXPECT_GT(checked, 19000);
}

TEST(NumberFormatTest, Significant) {
  EXPECT_EQ(FormatSignificant(1924.4387823, 10), "1924.438782");
  EXPECT_EQ(FormatSignificant(0.000123456, 3), "0.000123");
  EXPECT_THROW(FormatSignificant(1.0, 0), std::invalid_argument);
  EXPECT_THROW(FormatSignificant(1.0, 18), std::invalid_argument);
}

}  // namespace
}  // namespace covgame::internal
