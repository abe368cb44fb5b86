// The CSV files of a bifurcation directory (covgame/io/bifurcation_directory.h):
// the documented headers, and every number of a row read back to the same
// double.
#include "covgame/io/bifurcation_directory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "internal/csv.h"

namespace covgame {
namespace {

// The lines of `text` split into CSV fields.
std::vector<std::vector<std::string>> Records(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    EXPECT_TRUE(internal::ParseCsvRecord(line, fields)) << line;
    records.push_back(fields);
  }
  return records;
}

double Parse(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  EXPECT_EQ(*end, '\0') << text;
  return value;
}

// Values that need all 17 digits, so a lossy writer shows.
constexpr double kThird = 1.0 / 3.0;
constexpr double kTiny = 1.2345678901234567e-300;

BifurcationDiagram SyntheticDiagram() {
  BifurcationDiagram d;
  EquilibriumBranchPoint e;
  e.gamma = kThird;
  e.eigenvalues.resize(2);
  e.eigenvalues << std::complex<double>(2.0 / 7.0, kTiny), std::complex<double>(-1e10, -kThird);
  e.unstable = 1;
  d.equilibrium_branch.push_back(e);
  HopfPoint h;
  h.gamma = 1.0 + kThird;
  h.analysis.omega = 2.0 / 3.0;
  h.analysis.l1 = -kTiny;
  h.analysis.supercritical = true;
  h.analysis.alpha_prime = 0.1;
  h.analysis.cycle_side = -1;
  h.analysis.radius_coefficient = std::sqrt(2.0);
  d.hopf_points.push_back(h);
  CycleBranch branch;
  branch.hopf_index = 0;
  CyclePoint p;
  p.gamma = 1.25 + kTiny;
  p.orbit.period = M_PI;
  p.orbit.amplitude = Eigen::Vector2d(0.5, kThird);
  p.orbit.orbit = {Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(3.0, 4.0)};
  p.orbit.trivial_multiplier_error = 1e-9 / 3;
  p.orbit.max_nontrivial_modulus = 0.9;
  p.orbit.orbitally_stable = true;
  p.orbit.iterations = 4;
  p.orbit.multipliers.resize(2);
  p.orbit.multipliers << std::complex<double>(1.0, 0.0), std::complex<double>(kThird, -0.2);
  p.unstable_multipliers = 0;
  p.fold = true;
  p.stability_change = StabilityChange::kThroughPlusOne;
  p.arclength = 7.0 / 3.0;
  p.tangent = Eigen::Vector4d(0.0, 0.0, 0.0, -kThird);
  p.predicted_amplitude = Eigen::Vector2d(0.1, 0.6);
  branch.points.push_back(p);
  d.cycle_branches.push_back(branch);
  return d;
}

// H(x) = x_0 + x_1 over the samples (1, 2), (3, 4): H_min 3, H_max 7.
double SumPayoff(const Eigen::VectorXd& x) { return x.sum(); }

TEST(BifurcationDirectory, EquilibriumBranchRoundTrips) {
  const auto records = Records(EquilibriumBranchCsv(SyntheticDiagram()));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(internal::CsvRecord(records[0]), "gamma,max_re,unstable,stable,eigenvalues_re_im");
  const std::vector<std::string>& row = records[1];
  ASSERT_EQ(row.size(), 5u);
  EXPECT_EQ(Parse(row[0]), kThird);
  EXPECT_EQ(Parse(row[1]), 2.0 / 7.0);
  EXPECT_EQ(row[2], "1");
  EXPECT_EQ(row[3], "0");
  std::istringstream pairs(row[4]);
  std::vector<double> values;
  for (std::string word; pairs >> word;) values.push_back(Parse(word));
  EXPECT_EQ(values, (std::vector<double>{2.0 / 7.0, kTiny, -1e10, -kThird}));
}

TEST(BifurcationDirectory, HopfPointsRoundTrip) {
  const auto records = Records(HopfPointsCsv(SyntheticDiagram()));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(internal::CsvRecord(records[0]),
            "index,gamma,omega,period_at_hopf,l1,criticality,alpha_prime,cycle_side,"
            "radius_coefficient");
  const std::vector<std::string>& row = records[1];
  ASSERT_EQ(row.size(), 9u);
  EXPECT_EQ(row[0], "0");
  EXPECT_EQ(Parse(row[1]), 1.0 + kThird);
  EXPECT_EQ(Parse(row[2]), 2.0 / 3.0);
  EXPECT_EQ(Parse(row[3]), 2 * M_PI / (2.0 / 3.0));
  EXPECT_EQ(Parse(row[4]), -kTiny);
  EXPECT_EQ(row[5], "supercritical");
  EXPECT_EQ(Parse(row[6]), 0.1);
  EXPECT_EQ(row[7], "-1");
  EXPECT_EQ(Parse(row[8]), std::sqrt(2.0));
}

TEST(BifurcationDirectory, CycleBranchRoundTrips) {
  const auto records = Records(CycleBranchCsv(SyntheticDiagram(), SumPayoff));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(internal::CsvRecord(records[0]), kCycleBranchHeader);
  const std::vector<std::string>& row = records[1];
  ASSERT_EQ(row.size(), 17u);
  EXPECT_EQ(row[0], "0");
  EXPECT_EQ(Parse(row[1]), 1.25 + kTiny);
  EXPECT_EQ(Parse(row[2]), M_PI);
  EXPECT_EQ(Parse(row[3]), 0.5);
  EXPECT_EQ(Parse(row[4]), 0.6);
  EXPECT_EQ(Parse(row[5]), 3.0);
  EXPECT_EQ(Parse(row[6]), 7.0);
  EXPECT_EQ(Parse(row[7]), 1e-9 / 3);
  EXPECT_EQ(Parse(row[8]), 0.9);
  EXPECT_EQ(row[9], "1");
  EXPECT_EQ(row[10], "0");
  EXPECT_EQ(row[11], "1");
  EXPECT_EQ(row[12], "+1");
  EXPECT_EQ(Parse(row[13]), 7.0 / 3.0);
  EXPECT_EQ(Parse(row[14]), -kThird);
  EXPECT_EQ(row[15], "4");
  std::istringstream pairs(row[16]);
  std::vector<double> values;
  for (std::string word; pairs >> word;) values.push_back(Parse(word));
  EXPECT_EQ(values, (std::vector<double>{1.0, 0.0, kThird, -0.2}));
}

TEST(BifurcationDirectory, SeedBranchHasNoHopfIndexNorPrediction) {
  const std::vector<ContinuationPoint> points = {SyntheticDiagram().cycle_branches[0].points[0]};
  // A payoff that fails leaves H_min and H_max missing, not the file.
  const auto records = Records(SeedBranchCsv(
      points, [](const Eigen::VectorXd&) -> double { throw std::runtime_error("outside"); }));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(internal::CsvRecord(records[0]), kCycleBranchHeader);
  ASSERT_EQ(records[1].size(), 17u);
  EXPECT_EQ(records[1][0], "-1");
  EXPECT_TRUE(std::isnan(Parse(records[1][4])));
  EXPECT_TRUE(std::isnan(Parse(records[1][5])));
  EXPECT_TRUE(std::isnan(Parse(records[1][6])));
  EXPECT_EQ(Parse(records[1][1]), 1.25 + kTiny);
}

TEST(BifurcationDirectory, EmptyDiagramWritesHeadersOnly) {
  const BifurcationDiagram empty;
  EXPECT_EQ(Records(EquilibriumBranchCsv(empty)).size(), 1u);
  EXPECT_EQ(Records(HopfPointsCsv(empty)).size(), 1u);
  EXPECT_EQ(Records(CycleBranchCsv(empty, SumPayoff)).size(), 1u);
  EXPECT_EQ(Records(SeedBranchCsv({}, SumPayoff)).size(), 1u);
}

}  // namespace
}  // namespace covgame
