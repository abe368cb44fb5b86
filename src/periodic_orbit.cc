// Single shooting for periodic orbits and Floquet multipliers; see
// include/covgame/periodic_orbit.h.
#include "covgame/periodic_orbit.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <boost/numeric/odeint.hpp>

#include "covgame/derivatives.h"
#include "covgame/reduced_game.h"

namespace covgame {
namespace {

namespace odeint = boost::numeric::odeint;
using Augmented = std::vector<double>;

// Reciprocal-condition threshold of the bordered Newton matrix (3): below it
// the step carries no correct digit (cf. kSingularRcond in equilibrium.h).
constexpr double kBorderedRcond = 1e-14;

// An orbit whose largest coordinate range is below this fraction of
// max(1, |x|_inf) has collapsed onto an equilibrium.
constexpr double kCollapsedRelativeSize = 1e-9;

// Right-hand side of the augmented system [x; vec(X)]' = [F(x); DF(x) X]
// (column-major vec, as Eigen::Map of an n x n matrix).
struct VariationalRhs {
  const AutonomousSystem* system;
  int n;
  bool with_variational;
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
  }
};

bool AllFinite(const Augmented& y) {
  return std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

AutonomousSystem MakeGameSystem(const GameParameters& params, int M, int N) {
  AutonomousSystem system;
  system.field = [params, M, N](const Eigen::VectorXd& x) {
    return GameField(params, GameState::Unflatten(x, M, N));
  };
  system.jacobian = [params, M, N](const Eigen::VectorXd& x) {
    return FieldJacobian(params, GameState::Unflatten(x, M, N));
  };
  return system;
}

AutonomousSystem MakeReducedGameSystem(double a, double b, double sigma, double k_p,
                                       double k_s) {
  // Validate once, so a bad parameter is an exception here and not a status later.
  AnalyzeReducedGame(a, b, sigma, k_p, k_s);
  AutonomousSystem system;
  system.field = [=](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return EvaluateReducedGame(a, b, sigma, k_p, k_s, x[0], x[1]).field;
  };
  system.jacobian = [=](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return EvaluateReducedGame(a, b, sigma, k_p, k_s, x[0], x[1]).jacobian;
  };
  return system;
}

FlowResult IntegrateWithMonodromy(const AutonomousSystem& system, const Eigen::VectorXd& x0,
                                  double T, int samples, const FlowOptions& options) {
  if (!(T > 0.0) || !std::isfinite(T)) {
    throw std::invalid_argument("IntegrateWithMonodromy: T must be positive and finite");
  }
  if (samples < 1) throw std::invalid_argument("IntegrateWithMonodromy: samples must be >= 1");
  if (x0.size() == 0) throw std::invalid_argument("IntegrateWithMonodromy: empty state");
  const int n = static_cast<int>(x0.size());
  FlowResult result;
  Augmented y(static_cast<std::size_t>(n + n * n), 0.0);
  std::copy(x0.data(), x0.data() + n, y.begin());
  for (int k = 0; k < n; ++k) y[static_cast<std::size_t>(n + k * n + k)] = 1.0;
  const VariationalRhs rhs{&system, n, true};
  auto stepper = odeint::make_controlled<odeint::runge_kutta_dopri5<Augmented>>(options.atol,
                                                                               options.rtol);
  result.samples.push_back(x0);
  double t = 0.0;
  double dt = T / 100.0;  // first trial; the controller adapts it at once
  try {
    for (int k = 1; k <= samples; ++k) {
      const double t_target = T * k / samples;
      while (t < t_target) {
        if (++result.steps > options.max_steps) {
          result.reason = "more than " + std::to_string(options.max_steps) +
                          " step attempts (stiff or blowing up?)";
          return result;
        }
        // Land exactly on t_target (within a few ulps).
        double h = std::min(dt, t_target - t);
        const bool last = h >= t_target - t;
        const double t_before = t;
        if (stepper.try_step(rhs, y, t, h) == odeint::success) {
          if (last) t = t_target;
          if (!AllFinite(y)) {
            result.reason = "non-finite state at t = " + std::to_string(t);
            return result;
          }
          dt = last ? std::max(dt, h) : h;
        } else {
          t = t_before;
          dt = h;
          if (dt < 16.0 * std::numeric_limits<double>::epsilon() * T) {
            result.reason = "step size underflow at t = " + std::to_string(t);
            return result;
          }
        }
      }
      result.samples.push_back(Eigen::Map<const Eigen::VectorXd>(y.data(), n));
    }
  } catch (const std::invalid_argument& error) {
    result.reason = std::string("field failed at t = ") + std::to_string(t) + ": " + error.what();
    return result;
  } catch (const std::domain_error& error) {
    result.reason = std::string("field failed at t = ") + std::to_string(t) + ": " + error.what();
    return result;
  }
  result.x_end = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
  result.monodromy = Eigen::Map<const Eigen::MatrixXd>(y.data() + n, n, n);
  result.status = FlowStatus::kOk;
  return result;
}

const char* ToString(ShootingStatus status) {
  switch (status) {
    case ShootingStatus::kConverged: return "converged";
    case ShootingStatus::kMaxIterations: return "max_iterations";
    case ShootingStatus::kSingular: return "singular";
    case ShootingStatus::kIntegrationFailed: return "integration_failed";
    case ShootingStatus::kCollapsed: return "collapsed";
  }
  return "unknown";
}

void AnalyzeMonodromy(const Eigen::MatrixXd& monodromy, PeriodicOrbitSolution& solution) {
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(monodromy, /*computeEigenvectors=*/false);
  Eigen::VectorXcd mu = eigen.eigenvalues();
  std::vector<std::complex<double>> sorted(mu.data(), mu.data() + mu.size());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](auto lhs, auto rhs) { return std::abs(lhs) > std::abs(rhs); });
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

PeriodicOrbitSolution SolvePeriodicOrbit(const AutonomousSystem& system,
                                         const Eigen::VectorXd& x_guess, double T_guess,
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
    if (!(lu.rcond() >= kBorderedRcond)) {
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
  AnalyzeMonodromy(flow.monodromy, solution);
  if (solution.status != ShootingStatus::kConverged) return solution;

  // Sample the converged orbit for its size.
  const FlowResult sampled =
      IntegrateWithMonodromy(system, x, T, std::max(1, options.orbit_samples), options.flow);
  if (sampled.status != FlowStatus::kOk) {
    solution.status = ShootingStatus::kIntegrationFailed;
    solution.reason = sampled.reason;
    return solution;
  }
  solution.orbit = sampled.samples;
  Eigen::VectorXd lo = x, hi = x, sum = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k + 1 < sampled.samples.size(); ++k) {  // last = first
    lo = lo.cwiseMin(sampled.samples[k]);
    hi = hi.cwiseMax(sampled.samples[k]);
    sum += sampled.samples[k];
  }
  solution.amplitude = 0.5 * (hi - lo);
  solution.mean = sum / static_cast<double>(sampled.samples.size() - 1);
  if (solution.amplitude.maxCoeff() < kCollapsedRelativeSize * scale()) {
    solution.status = ShootingStatus::kCollapsed;
    solution.reason = "the orbit shrank onto an equilibrium";
  }
  return solution;
}

}  // namespace covgame
