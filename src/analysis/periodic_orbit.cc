// Single shooting for periodic orbits and Floquet multipliers; see
// include/covgame/analysis/periodic_orbit.h.
#include "covgame/analysis/periodic_orbit.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <stdexcept>

#include "covgame/dynamics/ode_integrator.h"
#include "periodic_orbit_solution.h"

namespace covgame {
namespace {

using Augmented = OdeVector;

// An orbit whose largest coordinate range is below this fraction of
// max(1, |x|_inf) has collapsed onto an equilibrium.
constexpr double kCollapsedRelativeSize = 1e-9;

// Right-hand side of the augmented system [x; vec(X); w]' =
// [F(x); DF(x) X; DF(x) w + dF/dgamma(x)] (column-major vec, as Eigen::Map of
// an n x n matrix); X only with `variational`, w only with `sensitivity`.
struct VariationalRhs {
  const AutonomousSystem* system;
  int n;
  bool with_variational;
  bool with_sensitivity;
  void operator()(const Augmented& y, Augmented& dydt, double /*t*/) const {
    const Eigen::Map<const Eigen::VectorXd> x(y.data(), n);
    const Eigen::VectorXd f = system->field(x);
    if (f.size() != n) throw std::logic_error("AutonomousSystem::field: wrong size");
    std::copy(f.data(), f.data() + n, dydt.begin());
    if (!with_variational) return;
    const Eigen::MatrixXd J = system->jacobian(x);
    const Eigen::Map<const Eigen::MatrixXd> X(y.data() + n, n, n);
    Eigen::Map<Eigen::MatrixXd> dX(dydt.data() + n, n, n);
    dX.noalias() = J * X;
    if (!with_sensitivity) return;
    const Eigen::Map<const Eigen::VectorXd> w(y.data() + n + n * n, n);
    Eigen::Map<Eigen::VectorXd> dw(dydt.data() + n + n * n, n);
    const Eigen::VectorXd dF_dgamma = system->parameter_derivative(x, f);
    if (dF_dgamma.size() != n) {
      throw std::logic_error("AutonomousSystem::parameter_derivative: wrong size");
    }
    dw.noalias() = J * w;
    dw += dF_dgamma;
  }
};

}  // namespace

namespace {

FlowResult Integrate(const AutonomousSystem& system,
                     const Eigen::VectorXd& x0,
                     double T,
                     int samples,
                     const FlowOptions& options,
                     bool variational,
                     bool sensitivity) {
  if (!(T > 0.0) || !std::isfinite(T)) {
    throw std::invalid_argument("IntegrateWithMonodromy: T must be positive and finite");
  }
  if (samples < 1) throw std::invalid_argument("IntegrateWithMonodromy: samples must be >= 1");
  if (x0.size() == 0) throw std::invalid_argument("IntegrateWithMonodromy: empty state");
  if (sensitivity && !system.parameter_derivative) {
    throw std::invalid_argument(
        "IntegrateWithSensitivities: the system has no parameter_derivative");
  }
  const int n = static_cast<int>(x0.size());
  FlowResult result;
  const int size = n + (variational ? n * n : 0) + (sensitivity ? n : 0);
  Augmented y(static_cast<std::size_t>(size), 0.0);
  std::copy(x0.data(), x0.data() + n, y.begin());
  if (variational) {
    for (int k = 0; k < n; ++k) y[static_cast<std::size_t>(n + k * n + k)] = 1.0;
  }
  const VariationalRhs rhs{&system, n, variational, sensitivity};
  const OdeField field = [&rhs](double t, const Augmented& state, Augmented& dydt) {
    rhs(state, dydt, t);
  };
  OdeHorizonOptions horizon;
  horizon.rtol = options.rtol;
  horizon.atol = options.atol;
  horizon.max_steps = options.max_steps;
  result.samples.push_back(x0);
  const OdeHorizonSummary summary = IntegrateDormandPrinceToHorizon(
      field, y, T, samples, horizon, [&result, n](int, const Augmented& state) {
        result.samples.push_back(Eigen::Map<const Eigen::VectorXd>(state.data(), n));
      });
  result.steps = summary.steps;
  if (!summary.ok) {
    result.reason = summary.reason;
    return result;
  }
  result.x_end = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
  if (variational) result.monodromy = Eigen::Map<const Eigen::MatrixXd>(y.data() + n, n, n);
  if (sensitivity) {
    result.parameter_sensitivity = Eigen::Map<const Eigen::VectorXd>(y.data() + n + n * n, n);
  }
  result.status = FlowStatus::kOk;
  return result;
}

}  // namespace

FlowResult IntegrateWithMonodromy(const AutonomousSystem& system,
                                  const Eigen::VectorXd& x0,
                                  double T,
                                  int samples,
                                  const FlowOptions& options) {
  return Integrate(system, x0, T, samples, options, true, false);
}

FlowResult IntegrateWithSensitivities(const AutonomousSystem& system,
                                      const Eigen::VectorXd& x0,
                                      double T,
                                      int samples,
                                      const FlowOptions& options) {
  return Integrate(system, x0, T, samples, options, true, true);
}

FlowResult IntegrateFlow(const AutonomousSystem& system,
                         const Eigen::VectorXd& x0,
                         double T,
                         int samples,
                         const FlowOptions& options) {
  return Integrate(system, x0, T, samples, options, false, false);
}

const char* ToString(ShootingStatus status) {
  switch (status) {
    case ShootingStatus::kConverged:
      return "converged";
    case ShootingStatus::kMaxIterations:
      return "max_iterations";
    case ShootingStatus::kSingular:
      return "singular";
    case ShootingStatus::kIntegrationFailed:
      return "integration_failed";
    case ShootingStatus::kCollapsed:
      return "collapsed";
  }
  return "unknown";
}

namespace internal {

// Multipliers (eigenvalues of the monodromy, by decreasing modulus), the
// trivial one (closest to 1) and the orbital stability of `solution`.
void AnalyzeMonodromy(const Eigen::MatrixXd& monodromy, PeriodicOrbitSolution& solution) {
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(monodromy, /*computeEigenvectors=*/false);
  Eigen::VectorXcd mu = eigen.eigenvalues();
  std::vector<std::complex<double>> sorted(mu.data(), mu.data() + mu.size());
  std::stable_sort(sorted.begin(), sorted.end(), [](auto lhs, auto rhs) {
    return std::abs(lhs) > std::abs(rhs);
  });
  solution.multipliers = Eigen::Map<Eigen::VectorXcd>(sorted.data(), mu.size());
  solution.trivial_index = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < solution.multipliers.size(); ++k) {
    const double distance = std::abs(solution.multipliers[k] - 1.0);
    if (distance < best) {
      best = distance;
      solution.trivial_index = k;
    }
  }
  solution.trivial_multiplier_error = best;
  solution.max_nontrivial_modulus = 0.0;
  for (int k = 0; k < solution.multipliers.size(); ++k) {
    if (k == solution.trivial_index) continue;
    solution.max_nontrivial_modulus =
        std::max(solution.max_nontrivial_modulus, std::abs(solution.multipliers[k]));
  }
  solution.orbitally_stable = solution.max_nontrivial_modulus < 1.0;
}

// Stores the samples of one period (the last repeats the first) with the
// amplitude (half the peak-to-peak range, x included) and the time average of
// each coordinate.
void SetOrbitSamples(const std::vector<Eigen::VectorXd>& samples,
                     const Eigen::VectorXd& x,
                     PeriodicOrbitSolution& orbit) {
  orbit.orbit = samples;
  Eigen::VectorXd lo = x, hi = x, sum = Eigen::VectorXd::Zero(x.size());
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {  // last = first
    lo = lo.cwiseMin(samples[k]);
    hi = hi.cwiseMax(samples[k]);
    sum += samples[k];
  }
  orbit.amplitude = 0.5 * (hi - lo);
  orbit.mean = sum / static_cast<double>(samples.size() - 1);
}

}  // namespace internal

PeriodicOrbitSolution SolvePeriodicOrbit(const AutonomousSystem& system,
                                         const Eigen::VectorXd& x_guess,
                                         double T_guess,
                                         const ShootingOptions& options) {
  if (!(T_guess > 0.0) || !std::isfinite(T_guess)) {
    throw std::invalid_argument("SolvePeriodicOrbit: the period guess must be positive");
  }
  if (x_guess.size() == 0) throw std::invalid_argument("SolvePeriodicOrbit: empty state");
  const int n = static_cast<int>(x_guess.size());
  PeriodicOrbitSolution solution;
  Eigen::VectorXd x = x_guess;
  double T = T_guess;

  FlowResult flow = IntegrateWithMonodromy(system, x, T, 1, options.flow);
  if (flow.status != FlowStatus::kOk) {
    solution.status = ShootingStatus::kIntegrationFailed;
    solution.reason = flow.reason;
    solution.x0 = x;
    solution.period = T;
    return solution;
  }
  Eigen::VectorXd r = flow.x_end - x;
  double residual = r.lpNorm<Eigen::Infinity>();
  double last_step = std::numeric_limits<double>::infinity();
  auto scale = [&]() { return std::max(1.0, x.lpNorm<Eigen::Infinity>()); };

  for (int iteration = 0;; ++iteration) {
    solution.iterations = iteration;
    if (residual <= options.residual_tol * scale() && last_step <= options.step_tol * scale()) {
      solution.status = ShootingStatus::kConverged;
      break;
    }
    if (iteration >= options.max_iterations) {
      solution.status = ShootingStatus::kMaxIterations;
      solution.reason = "no convergence in " + std::to_string(options.max_iterations) +
                        " Newton steps (residual " + std::to_string(residual) + ")";
      break;
    }
    // Bordered system (3).
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 1, n + 1);
    A.topLeftCorner(n, n) = flow.monodromy - Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd f_end, f_start;
    try {
      f_end = system.field(flow.x_end);
      f_start = system.field(x);
    } catch (const std::exception& error) {
      solution.status = ShootingStatus::kIntegrationFailed;
      solution.reason = error.what();
      break;
    }
    A.topRightCorner(n, 1) = f_end;
    A.bottomLeftCorner(1, n) = f_start.transpose();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 1);
    rhs.head(n) = -r;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
    if (!(lu.rcond() >= internal::kBorderedRcond)) {
      solution.status = ShootingStatus::kSingular;
      solution.reason = "bordered shooting matrix singular (rcond " + std::to_string(lu.rcond()) +
                        "); a multiplier other than the trivial one is 1?";
      break;
    }
    const Eigen::VectorXd delta = lu.solve(rhs);
    // Damped step: halve while the residual grows or the flow fails.
    double length = 1.0;
    bool accepted = false;
    for (int halving = 0; halving <= options.max_halvings; ++halving, length *= 0.5) {
      const Eigen::VectorXd x_trial = x + length * delta.head(n);
      const double T_trial = T + length * delta[n];
      if (!(T_trial > 0.0)) continue;
      FlowResult trial = IntegrateWithMonodromy(system, x_trial, T_trial, 1, options.flow);
      if (trial.status != FlowStatus::kOk) continue;
      const Eigen::VectorXd r_trial = trial.x_end - x_trial;
      const double residual_trial = r_trial.lpNorm<Eigen::Infinity>();
      // Accept the full step when already at the resolution floor, where the
      // residual stagnates at rounding level and need not decrease.
      if (residual_trial < residual || halving == options.max_halvings ||
          residual <= options.residual_tol * scale()) {
        last_step = length * delta.head(n).lpNorm<Eigen::Infinity>();
        x = x_trial;
        T = T_trial;
        flow = std::move(trial);
        r = r_trial;
        residual = residual_trial;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      solution.status = ShootingStatus::kIntegrationFailed;
      solution.reason = "every damped Newton trial left the field's domain";
      break;
    }
  }
  solution.x0 = x;
  solution.period = T;
  solution.residual = residual;
  solution.monodromy = flow.monodromy;
  internal::AnalyzeMonodromy(flow.monodromy, solution);
  if (solution.status != ShootingStatus::kConverged) return solution;

  // Sample the converged orbit for its size.
  const FlowResult sampled =
      IntegrateWithMonodromy(system, x, T, std::max(1, options.orbit_samples), options.flow);
  if (sampled.status != FlowStatus::kOk) {
    solution.status = ShootingStatus::kIntegrationFailed;
    solution.reason = sampled.reason;
    return solution;
  }
  internal::SetOrbitSamples(sampled.samples, x, solution);
  if (solution.amplitude.maxCoeff() < kCollapsedRelativeSize * scale()) {
    solution.status = ShootingStatus::kCollapsed;
    solution.reason = "the orbit shrank onto an equilibrium";
  }
  return solution;
}

int UnstableMultiplierCount(const PeriodicOrbitSolution& solution) {
  int count = 0;
  for (int k = 0; k < solution.multipliers.size(); ++k) {
    if (k != solution.trivial_index && std::abs(solution.multipliers[k]) > 1.0) ++count;
  }
  return count;
}

}  // namespace covgame
