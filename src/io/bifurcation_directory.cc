// The CSV files of a bifurcation directory
// (covgame/io/bifurcation_directory.h).
#include "covgame/io/bifurcation_directory.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <utility>

#include "internal/csv.h"
#include "internal/number_format.h"

namespace covgame {
using internal::CsvRecord;
using internal::FormatShortest;

namespace {

// "re im re im ...": the eigenvalues or multipliers in one field.
std::string ComplexPairs(const Eigen::VectorXcd& values) {
  std::string out;
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    if (k) out += ' ';
    out += FormatShortest(values[k].real()) + ' ' + FormatShortest(values[k].imag());
  }
  return out;
}

std::pair<double, double> PayoffRange(const OrbitPayoff& payoff,
                                      const PeriodicOrbitSolution& orbit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (orbit.orbit.empty()) return {nan, nan};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  try {
    for (const Eigen::VectorXd& x : orbit.orbit) {
      const double H = payoff(x);
      lo = std::min(lo, H);
      hi = std::max(hi, H);
    }
  } catch (const std::exception&) {
    return {nan, nan};
  }
  return {lo, hi};
}

std::string CycleRow(int index,
                     const ContinuationPoint& p,
                     double predicted,
                     const OrbitPayoff& payoff) {
  const PeriodicOrbitSolution& o = p.orbit;
  const auto [H_min, H_max] = PayoffRange(payoff, o);
  return CsvRecord({std::to_string(index),
                    FormatShortest(p.gamma),
                    FormatShortest(o.period),
                    FormatShortest(o.amplitude.maxCoeff()),
                    FormatShortest(predicted),
                    FormatShortest(H_min),
                    FormatShortest(H_max),
                    FormatShortest(o.trivial_multiplier_error),
                    FormatShortest(o.max_nontrivial_modulus),
                    o.orbitally_stable ? "1" : "0",
                    std::to_string(p.unstable_multipliers),
                    p.fold ? "1" : "0",
                    ToString(p.stability_change),
                    FormatShortest(p.arclength),
                    FormatShortest(p.tangent[p.tangent.size() - 1]),
                    std::to_string(o.iterations),
                    ComplexPairs(o.multipliers)}) +
         '\n';
}

}  // namespace

std::string EquilibriumBranchCsv(const BifurcationDiagram& d) {
  std::string out = "gamma,max_re,unstable,stable,eigenvalues_re_im\n";
  for (const EquilibriumBranchPoint& p : d.equilibrium_branch) {
    out += CsvRecord({FormatShortest(p.gamma),
                      FormatShortest(p.eigenvalues[0].real()),
                      std::to_string(p.unstable),
                      p.unstable == 0 ? "1" : "0",
                      ComplexPairs(p.eigenvalues)}) +
           '\n';
  }
  return out;
}

std::string HopfPointsCsv(const BifurcationDiagram& d) {
  std::string out =
      "index,gamma,omega,period_at_hopf,l1,criticality,alpha_prime,cycle_side,"
      "radius_coefficient\n";
  for (std::size_t k = 0; k < d.hopf_points.size(); ++k) {
    const HopfPoint& h = d.hopf_points[k];
    out += CsvRecord({std::to_string(k),
                      FormatShortest(h.gamma),
                      FormatShortest(h.analysis.omega),
                      FormatShortest(2 * M_PI / h.analysis.omega),
                      FormatShortest(h.analysis.l1),
                      CriticalityName(h.analysis),
                      FormatShortest(h.analysis.alpha_prime),
                      std::to_string(h.analysis.cycle_side),
                      FormatShortest(h.analysis.radius_coefficient)}) +
           '\n';
  }
  return out;
}

std::string CycleBranchCsv(const BifurcationDiagram& d, const OrbitPayoff& payoff) {
  std::string out = std::string(kCycleBranchHeader) + '\n';
  for (const CycleBranch& branch : d.cycle_branches) {
    for (const CyclePoint& p : branch.points) {
      out += CycleRow(branch.hopf_index, p, p.predicted_amplitude.maxCoeff(), payoff);
    }
  }
  return out;
}

std::string SeedBranchCsv(const std::vector<ContinuationPoint>& points, const OrbitPayoff& payoff) {
  std::string out = std::string(kCycleBranchHeader) + '\n';
  for (const ContinuationPoint& p : points) {
    out += CycleRow(-1, p, std::numeric_limits<double>::quiet_NaN(), payoff);
  }
  return out;
}

}  // namespace covgame
