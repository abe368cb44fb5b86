// Summary statistics written by the output layer (covgame/io/run_directory.h).
#include "covgame/io/run_directory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace covgame {
namespace {

std::vector<TrajectorySample> SamplesWithRatios(const std::vector<double>& ratios) {
  std::vector<TrajectorySample> samples(ratios.size());
  for (std::size_t k = 0; k < ratios.size(); ++k) {
    samples[k].t = static_cast<double>(k);
    samples[k].lyapunov_ratio = ratios[k];
  }
  return samples;
}

TEST(LyapunovRatioMaxTail, IsTheSupOverTheLastTenthOfTheSamples) {
  std::vector<double> ratios(100, 1.0);
  ratios[50] = 9.0;  // before the tail (samples 90..99): ignored
  ratios[89] = 8.0;  // just before the tail: ignored
  ratios[95] = 3.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(ratios)), 3.0);
  ratios[90] = 4.0;  // first tail sample
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(ratios)), 4.0);
}

TEST(LyapunovRatioMaxTail, RoundsTheTailUpAndKeepsInfinity) {
  // 5 samples: ceil(0.5) = 1 sample, the last.
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios({7.0, 7.0, 7.0, 7.0, 2.0})), 2.0);
  // 11 samples: ceil(1.1) = 2.
  std::vector<double> eleven(11, 0.5);
  eleven[9] = 6.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(eleven)), 6.0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios({1.0, inf})), inf);
  // 30 samples: exactly 3 (0.1 * 30 rounds above 3 in floating point).
  std::vector<double> thirty(30, 0.5);
  thirty[26] = 6.0;
  EXPECT_EQ(LyapunovRatioMaxTail(SamplesWithRatios(thirty)), 0.5);
  EXPECT_TRUE(std::isnan(LyapunovRatioMaxTail({})));
}

}  // namespace
}  // namespace covgame
