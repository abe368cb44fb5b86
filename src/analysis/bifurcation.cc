// Bifurcation diagram against gamma; see include/covgame/analysis/bifurcation.h.
#include "covgame/analysis/bifurcation.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "covgame/analysis/stability.h"
#include "internal/number_format.h"

namespace covgame {
namespace {

// AnalyzeHopfPoint takes the complex pair with the smallest |Re| as critical.
// At a located crossing that pair has |Re| ~ alpha' * bracket ~ 1e-12 of the
// spectral radius; a pair farther than this from the axis means the analysis
// picked another pair (a degenerate crossing), and the point is dropped.
constexpr double kHopfRealPartTolerance = 1e-6;

}  // namespace

Eigen::MatrixXd JacobianGammaDerivative(const SystemFamily& family,
                                        const Eigen::VectorXd& x,
                                        double gamma) {
  const double h = 1e-4 * std::max(1.0, std::abs(gamma));
  return (family(gamma + h).jacobian(x) - family(gamma - h).jacobian(x)) / (2.0 * h);
}

OrbitBranch ContinueCycleFromHopf(const SystemFamily& family,
                                  const Eigen::VectorXd& x_eq,
                                  double gamma_hopf,
                                  const HopfAnalysis& analysis,
                                  double start_amplitude,
                                  const OrbitContinuationOptions& options) {
  const Eigen::Index n = x_eq.size();
  if (analysis.q.size() != n || !(analysis.omega > 0.0) || !(start_amplitude > 0.0)) {
    throw std::invalid_argument("ContinueCycleFromHopf: bad Hopf analysis or start amplitude");
  }
  const Eigen::VectorXd q_re = analysis.q.real();
  const double q_max = analysis.q.cwiseAbs().maxCoeff();
  // Direction (Re q, 0, 0) in the scaled variables D z.
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(n + 2);
  direction.head(n) = q_re / options.state_scale;
  const double period = 2.0 * std::numbers::pi / analysis.omega;
  OrbitBranch branch;
  double radius = start_amplitude / (2.0 * q_max);
  for (int attempt = 0; attempt < 4; ++attempt, radius *= 0.25) {
    double gamma_guess = gamma_hopf;
    if (analysis.cycle_side != 0 && std::isfinite(analysis.radius_coefficient) &&
        analysis.radius_coefficient > 0.0) {
      const double offset = std::pow(radius / analysis.radius_coefficient, 2);
      gamma_guess += analysis.cycle_side * std::min(offset, 0.1 * options.parameter_scale);
    }
    const Eigen::VectorXd seed = x_eq + 2.0 * radius * q_re;
    branch = ContinuePeriodicOrbits(family, seed, period, gamma_guess, direction, options);
    if (branch.status != ContinuationStatus::kStartFailed) break;
  }
  return branch;
}

BifurcationDiagram ComputeBifurcationDiagram(const SystemFamily& family,
                                             const Eigen::VectorXd& x_eq,
                                             double gamma_lo,
                                             double gamma_hi,
                                             const BifurcationOptions& options) {
  if (!(gamma_lo > 0.0) || !(gamma_hi > gamma_lo) || !std::isfinite(gamma_hi)) {
    throw std::invalid_argument("ComputeBifurcationDiagram: need 0 < gamma_lo < gamma_hi");
  }
  if (options.gamma_points < 2 || options.cycle_points < 1 ||
      !(options.cycle_relative_span > 0.0) || !(options.cycle_start_amplitude > 0.0) ||
      !(options.cycle_max_period_factor > 1.0)) {
    throw std::invalid_argument(
        "ComputeBifurcationDiagram: need gamma_points >= 2, cycle_points >= 1, positive span "
        "and start amplitude, period factor > 1");
  }
  BifurcationDiagram diagram;
  diagram.equilibrium = x_eq;
  const GammaSpectrum eigenvalues_at = [&](double gamma) {
    return SortedEigenvalues(family(gamma).jacobian(x_eq));
  };
  // Equilibrium branch, from hi down to lo (the direction in which the games
  // lose stability), log-spaced.
  std::vector<EigenvalueLociPoint> loci;  // the same samples, increasing gamma
  for (int k = 0; k < options.gamma_points; ++k) {
    const double fraction = static_cast<double>(k) / (options.gamma_points - 1);
    const double gamma = gamma_hi * std::pow(gamma_lo / gamma_hi, fraction);
    EquilibriumBranchPoint point;
    point.gamma = gamma;
    point.eigenvalues = eigenvalues_at(gamma);
    point.unstable = static_cast<int>((point.eigenvalues.real().array() > 0.0).count());
    diagram.equilibrium_branch.push_back(point);
    loci.push_back({gamma, point.eigenvalues});
  }
  std::reverse(loci.begin(), loci.end());
  // Hopf points: the complex-pair crossings that LocateCrossings (the locator
  // of ScanGamma) finds on the samples, to hopf_gamma_rtol relative to the
  // smallest gamma (so at least that tight everywhere), in decreasing gamma.
  std::vector<Bifurcation> crossings =
      LocateCrossings(eigenvalues_at, loci, options.hopf_gamma_rtol * gamma_lo);
  std::reverse(crossings.begin(), crossings.end());
  for (const Bifurcation& crossing : crossings) {
    if (crossing.type != "hopf") continue;
    const double gamma = crossing.gamma;
    const AutonomousSystem system = family(gamma);
    try {
      HopfPoint hopf;
      hopf.gamma = gamma;
      hopf.analysis = AnalyzeHopfPoint(
          system, x_eq, JacobianGammaDerivative(family, x_eq, gamma), options.lyapunov);
      // The critical pair of the analysis must be the crossing one.
      const double radius = eigenvalues_at(gamma).cwiseAbs().maxCoeff();
      if (std::abs(hopf.analysis.real_part) > kHopfRealPartTolerance * radius) continue;
      diagram.hopf_points.push_back(hopf);
    } catch (const std::invalid_argument&) {
      continue;  // degenerate: no simple pair, or a 1:2 resonance
    }
  }
  // Cycle branches.
  for (int h = 0;
       h < static_cast<int>(diagram.hopf_points.size()) && h < options.max_cycle_branches;
       ++h) {
    const HopfPoint& hopf = diagram.hopf_points[static_cast<std::size_t>(h)];
    CycleBranch branch;
    branch.hopf_index = h;
    const double period_hopf = 2.0 * std::numbers::pi / hopf.analysis.omega;
    OrbitContinuationOptions continuation = options.continuation;
    continuation.state_scale = options.lyapunov.length_scale;
    continuation.period_scale = period_hopf;
    continuation.parameter_scale = hopf.gamma;
    continuation.max_points = options.cycle_points;
    continuation.gamma_min = std::max(gamma_lo, hopf.gamma * (1 - options.cycle_relative_span));
    continuation.gamma_max = std::min(gamma_hi, hopf.gamma * (1 + options.cycle_relative_span));
    continuation.max_period = options.cycle_max_period_factor * period_hopf;
    continuation.collapse_amplitude =
        std::min(continuation.collapse_amplitude,
                 1e-3 * options.cycle_start_amplitude * options.lyapunov.length_scale);
    OrbitBranch orbits =
        ContinueCycleFromHopf(family,
                              x_eq,
                              hopf.gamma,
                              hopf.analysis,
                              options.cycle_start_amplitude * options.lyapunov.length_scale,
                              continuation);
    branch.status = orbits.status;
    branch.stop_reason = std::string(ToString(orbits.status)) + ": " + orbits.reason;
    if (orbits.status == ContinuationStatus::kParameterBound) {
      // Say which limit the bound is: the requested gamma range, or the span
      // |gamma - gamma_H| <= cycle_relative_span gamma_H around this Hopf point.
      const bool low = !orbits.points.empty() && orbits.points.back().gamma < hopf.gamma;
      const bool from_span =
          low ? continuation.gamma_min > gamma_lo : continuation.gamma_max < gamma_hi;
      branch.stop_reason += from_span
                                ? " = gamma_H (1 " + std::string(low ? "- " : "+ ") +
                                      internal::FormatSignificant(options.cycle_relative_span, 3) +
                                      "), the cycle span around gamma_H = " +
                                      internal::FormatSignificant(hopf.gamma, 6) + " (--cycle-span)"
                                : std::string(", the end of the requested gamma range");
    }
    branch.folds = orbits.folds;
    branch.stability_changes = orbits.stability_changes;
    for (ContinuationPoint& point : orbits.points) {
      CyclePoint cycle;
      static_cast<ContinuationPoint&>(cycle) = std::move(point);
      cycle.predicted_amplitude = PredictedAmplitude(hopf.analysis, hopf.gamma, cycle.gamma);
      branch.points.push_back(std::move(cycle));
    }
    diagram.cycle_branches.push_back(std::move(branch));
  }
  return diagram;
}

BifurcationOptions GameBifurcationOptions(const GameParameters& params, double cycle_rtol) {
  if (!(cycle_rtol > 0.0 && cycle_rtol < 1e-4)) {
    throw std::invalid_argument("GameBifurcationOptions: cycle_rtol must be in (0, 1e-4)");
  }
  if (params.sigma.empty()) {
    throw std::invalid_argument("GameBifurcationOptions: the game has no adversary");
  }
  BifurcationOptions options;
  options.lyapunov.length_scale = *std::min_element(params.sigma.begin(), params.sigma.end());
  options.continuation.flow.rtol = options.continuation.flow.atol = cycle_rtol;
  options.continuation.residual_tol = std::max(options.continuation.residual_tol, 10 * cycle_rtol);
  options.continuation.step_tol = std::max(options.continuation.step_tol, 10 * cycle_rtol);
  return options;
}

BifurcationOptions ReducedGameBifurcationOptions(double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("ReducedGameBifurcationOptions: sigma must be positive");
  }
  BifurcationOptions options;
  options.lyapunov.length_scale = sigma;
  return options;
}

SeededBranch ContinueSeededBranch(const SystemFamily& family,
                                  const DetectedCycle& cycle,
                                  double gamma_seed,
                                  double gamma_lo,
                                  double gamma_hi,
                                  double state_scale,
                                  double max_period_factor,
                                  int max_points,
                                  const OrbitContinuationOptions& options) {
  if (!(gamma_lo < gamma_seed && gamma_seed < gamma_hi) || !(cycle.period > 0.0) ||
      !(state_scale > 0.0) || !(max_period_factor > 1.0) || max_points < 1) {
    throw std::invalid_argument(
        "ContinueSeededBranch: need gamma_lo < gamma_seed < gamma_hi, a positive period and "
        "state scale, max_period_factor > 1 and max_points >= 1");
  }
  OrbitContinuationOptions c = options;
  c.state_scale = state_scale;
  c.period_scale = cycle.period;
  c.parameter_scale = gamma_seed;
  c.gamma_min = gamma_lo;
  c.gamma_max = gamma_hi;
  c.max_period = max_period_factor * cycle.period;
  c.max_points = max_points;
  const Eigen::Index n = cycle.section_point.size();
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(n + 2);
  direction[n + 1] = -1.0;
  const OrbitBranch down =
      ContinuePeriodicOrbits(family, cycle.section_point, cycle.period, gamma_seed, direction, c);
  direction[n + 1] = 1.0;
  const OrbitBranch up =
      ContinuePeriodicOrbits(family, cycle.section_point, cycle.period, gamma_seed, direction, c);
  SeededBranch branch;
  for (auto it = down.points.rbegin(); it != down.points.rend(); ++it) {
    branch.points.push_back(*it);
    branch.points.back().arclength = -it->arclength;
  }
  // Both directions start at the seed orbit: keep it once.
  for (std::size_t k = down.points.empty() ? 0 : 1; k < up.points.size(); ++k) {
    branch.points.push_back(up.points[k]);
  }
  branch.towards_lower = {down.points.size(), down.status, down.reason};
  branch.towards_higher = {up.points.size(), up.status, up.reason};
  return branch;
}

SimulationResult SimulateSeedCycle(const GameParameters& params,
                                   const GameState& initial,
                                   const SimulationOptions& simulation,
                                   double gamma_seed) {
  if (!(gamma_seed > 0.0) || !std::isfinite(gamma_seed)) {
    throw std::invalid_argument("SimulateSeedCycle: gamma_seed must be positive");
  }
  SimulationOptions options = simulation;
  options.detect_cycles = true;
  options.path_tolerance = 0.0;  // the seed's orbit is read from the samples
  options.t_end = std::max(options.t_end, kSeedSimulationMinDuration);
  GameParameters seeded = params;
  seeded.k_p = gamma_seed * params.k_s;
  return Simulate(seeded, initial, options);
}

}  // namespace covgame
