// Pseudo-arclength continuation of periodic orbits; see
// include/covgame/analysis/continuation.h.
#include "covgame/analysis/continuation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <stdexcept>

#include "periodic_orbit_solution.h"

namespace covgame {

using internal::AnalyzeMonodromy;
using internal::kBorderedRcond;
using internal::SetOrbitSamples;

const char* ToString(ContinuationStatus status) {
  switch (status) {
    case ContinuationStatus::kParameterBound:
      return "parameter_bound";
    case ContinuationStatus::kMaxPoints:
      return "max_points";
    case ContinuationStatus::kStepTooSmall:
      return "step_too_small";
    case ContinuationStatus::kPeriodBound:
      return "period_bound";
    case ContinuationStatus::kCollapsed:
      return "collapsed";
    case ContinuationStatus::kStartFailed:
      return "start_failed";
  }
  return "unknown";
}

const char* ToString(StabilityChange change) {
  switch (change) {
    case StabilityChange::kNone:
      return "none";
    case StabilityChange::kThroughPlusOne:
      return "+1";
    case StabilityChange::kThroughMinusOne:
      return "-1";
    case StabilityChange::kComplexPair:
      return "complex_pair";
  }
  return "unknown";
}

namespace {

// The family member at gamma with a parameter derivative. Fallback: a central
// difference of the family's field in gamma, h = 1e-5 max(1, |gamma|): exact
// up to rounding (eps |F| / h ~ 2e-11 |F|) for fields affine in gamma, such
// as the games' and the test normal forms'; otherwise the truncation is
// h^2 |d^3F/dgamma^3| / 6. Only Newton's convergence rate depends on this
// column, not the converged orbit.
AutonomousSystem MemberWithDerivative(const SystemFamily& family, double gamma) {
  AutonomousSystem system = family(gamma);
  if (!system.parameter_derivative) {
    const double h = 1e-5 * std::max(1.0, std::abs(gamma));
    const AutonomousSystem plus = family(gamma + h), minus = family(gamma - h);
    system.parameter_derivative = [plus, minus, h](const Eigen::VectorXd& x,
                                                   const Eigen::VectorXd&) -> Eigen::VectorXd {
      return (plus.field(x) - minus.field(x)) / (2.0 * h);
    };
  }
  return system;
}

// u = D z, D = diag(1/l (n times), 1/T_s, 1/gamma_s).
struct Scaling {
  double state = 1.0, period = 1.0, parameter = 1.0;
  Eigen::VectorXd ToScaled(const Eigen::VectorXd& z) const {
    const Eigen::Index n = z.size() - 2;
    Eigen::VectorXd u(z.size());
    u.head(n) = z.head(n) / state;
    u[n] = z[n] / period;
    u[n + 1] = z[n + 1] / parameter;
    return u;
  }
  Eigen::VectorXd FromScaled(const Eigen::VectorXd& u) const {
    const Eigen::Index n = u.size() - 2;
    Eigen::VectorXd z(u.size());
    z.head(n) = u.head(n) * state;
    z[n] = u[n] * period;
    z[n + 1] = u[n + 1] * parameter;
    return z;
  }
};

struct Corrected {
  bool converged = false;
  std::string reason;
  Eigen::VectorXd z;  // (x0, T, gamma)
  FlowResult flow;    // at z, with monodromy and parameter sensitivity
  AutonomousSystem system;
  int iterations = 0;
};

// The first n + 1 rows of (5) in scaled variables: unknowns du = D dz, the
// shooting rows divided by l, the phase row with unit normal f_hat:
//   [ X(T) - I   f_end T_s / l   w gamma_s / l ]
//   [ f_hat^T    0               0             ].
Eigen::MatrixXd ScaledTopRows(const FlowResult& flow,
                              const Eigen::VectorXd& f_end,
                              const Eigen::VectorXd& f_hat,
                              const Scaling& scaling) {
  const Eigen::Index n = f_end.size();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 1, n + 2);
  A.topLeftCorner(n, n) = flow.monodromy - Eigen::MatrixXd::Identity(n, n);
  A.block(0, n, n, 1) = f_end * (scaling.period / scaling.state);
  A.block(0, n + 1, n, 1) = flow.parameter_sensitivity * (scaling.parameter / scaling.state);
  A.block(n, 0, 1, n) = f_hat.transpose();
  return A;
}

// Newton on (4): z_pred and the unit scaled tangent t define the arclength
// hyperplane, (x_ref, f_hat) the phase hyperplane.
Corrected Correct(const SystemFamily& family,
                  const Eigen::VectorXd& z_pred,
                  const Eigen::VectorXd& t,
                  const Eigen::VectorXd& x_ref,
                  const Eigen::VectorXd& f_hat,
                  const Scaling& scaling,
                  const OrbitContinuationOptions& options) {
  const Eigen::Index n = z_pred.size() - 2;
  const Eigen::VectorXd u_pred = scaling.ToScaled(z_pred);
  Corrected c;
  c.z = z_pred;
  double previous_residual = std::numeric_limits<double>::infinity();
  int growths = 0;
  double last_dx = std::numeric_limits<double>::infinity(), last_dT = last_dx, last_dg = last_dx;
  for (int iteration = 0;; ++iteration) {
    c.iterations = iteration;
    const Eigen::VectorXd x = c.z.head(n);
    const double T = c.z[n], gamma = c.z[n + 1];
    if (!(T > 0.0) || !std::isfinite(T) || !std::isfinite(gamma) || !x.allFinite()) {
      c.reason = "the corrector reached a non-positive period or a non-finite state";
      return c;
    }
    try {
      c.system = MemberWithDerivative(family, gamma);
    } catch (const std::invalid_argument& error) {
      c.reason = std::string("no field at gamma = ") + std::to_string(gamma) + ": " + error.what();
      return c;
    }
    c.flow = IntegrateWithSensitivities(c.system, x, T, 1, options.flow);
    if (c.flow.status != FlowStatus::kOk) {
      c.reason = c.flow.reason;
      return c;
    }
    const Eigen::VectorXd r = c.flow.x_end - x;
    const double residual = r.lpNorm<Eigen::Infinity>();
    const double scale = std::max(1.0, x.lpNorm<Eigen::Infinity>());
    if (residual <= options.residual_tol * scale && last_dx <= options.step_tol * scale &&
        last_dT <= options.step_tol * std::max(1.0, T) &&
        last_dg <= options.step_tol * std::max(1.0, std::abs(gamma))) {
      c.converged = true;
      return c;
    }
    if (iteration >= options.max_corrector_iterations) {
      c.reason = "no convergence in " + std::to_string(options.max_corrector_iterations) +
                 " corrector steps (residual " + std::to_string(residual) + ")";
      return c;
    }
    if (residual > previous_residual) {
      if (++growths >= 2) {
        c.reason = "corrector diverging (residual " + std::to_string(residual) + ")";
        return c;
      }
    } else {
      growths = 0;
    }
    previous_residual = residual;
    Eigen::VectorXd f_end;
    try {
      f_end = c.system.field(c.flow.x_end);
    } catch (const std::exception& error) {
      c.reason = error.what();
      return c;
    }
    Eigen::MatrixXd S(n + 2, n + 2);
    S.topRows(n + 1) = ScaledTopRows(c.flow, f_end, f_hat, scaling);
    S.row(n + 1) = t.transpose();
    Eigen::VectorXd rhs(n + 2);
    rhs.head(n) = -r / scaling.state;
    rhs[n] = -f_hat.dot(x - x_ref) / scaling.state;
    rhs[n + 1] = -t.dot(scaling.ToScaled(c.z) - u_pred);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(S);
    if (!(lu.rcond() >= kBorderedRcond)) {
      c.reason = "extended shooting matrix singular (rcond " + std::to_string(lu.rcond()) + ")";
      return c;
    }
    const Eigen::VectorXd dz = scaling.FromScaled(lu.solve(rhs));
    c.z += dz;
    last_dx = dz.head(n).lpNorm<Eigen::Infinity>();
    last_dT = std::abs(dz[n]);
    last_dg = std::abs(dz[n + 1]);
  }
}

// Unit normal of the phase hyperplane at x (F(x) / |F(x)|); empty if F = 0.
Eigen::VectorXd PhaseNormal(const AutonomousSystem& system, const Eigen::VectorXd& x) {
  const Eigen::VectorXd f = system.field(x);
  const double norm = f.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return {};
  return f / norm;
}

// A branch point from a converged corrector: tangent (oriented along
// t_previous), multipliers, samples. False with `reason` on failure.
bool MakePoint(const Corrected& c,
               const Eigen::VectorXd& t_previous,
               const Scaling& scaling,
               const OrbitContinuationOptions& options,
               ContinuationPoint& point,
               std::string& reason) {
  const Eigen::Index n = c.z.size() - 2;
  const Eigen::VectorXd x = c.z.head(n);
  const double T = c.z[n];
  Eigen::VectorXd f;
  try {
    f = c.system.field(x);
  } catch (const std::exception& error) {
    reason = error.what();
    return false;
  }
  if (!(f.norm() > 0.0)) {
    reason = "the orbit point is an equilibrium (F = 0)";
    return false;
  }
  // Null vector of the top rows (phase row at the point itself), normalised
  // by <tau, t_previous> = 1, then to unit length.
  Eigen::MatrixXd S(n + 2, n + 2);
  S.topRows(n + 1) = ScaledTopRows(c.flow, f, f.normalized(), scaling);
  S.row(n + 1) = t_previous.transpose();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(S);
  if (!(lu.rcond() >= kBorderedRcond)) {
    reason = "tangent system singular (rcond " + std::to_string(lu.rcond()) + ")";
    return false;
  }
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n + 2);
  e[n + 1] = 1.0;
  point.tangent = lu.solve(e).normalized();
  point.gamma = c.z[n + 1];
  point.corrector_iterations = c.iterations;
  PeriodicOrbitSolution& orbit = point.orbit;
  orbit.status = ShootingStatus::kConverged;
  orbit.x0 = x;
  orbit.period = T;
  orbit.iterations = c.iterations;
  orbit.residual = (c.flow.x_end - x).lpNorm<Eigen::Infinity>();
  orbit.monodromy = c.flow.monodromy;
  AnalyzeMonodromy(c.flow.monodromy, orbit);
  point.unstable_multipliers = UnstableMultiplierCount(orbit);
  const FlowResult sampled =
      IntegrateFlow(c.system, x, T, std::max(1, options.orbit_samples), options.flow);
  if (sampled.status != FlowStatus::kOk) {
    reason = "sampling the orbit: " + sampled.reason;
    return false;
  }
  SetOrbitSamples(sampled.samples, x, orbit);
  return true;
}

Eigen::VectorXd PointVector(const ContinuationPoint& point) {
  const Eigen::Index n = point.orbit.x0.size();
  Eigen::VectorXd z(n + 2);
  z.head(n) = point.orbit.x0;
  z[n] = point.orbit.period;
  z[n + 1] = point.gamma;
  return z;
}

// The corrected point at scaled distance s along from.tangent, phase
// hyperplane through from's orbit point.
bool StepFrom(const SystemFamily& family,
              const ContinuationPoint& from,
              double s,
              const Scaling& scaling,
              const OrbitContinuationOptions& options,
              ContinuationPoint& point,
              std::string& reason) {
  Eigen::VectorXd f_hat;
  try {
    f_hat = PhaseNormal(MemberWithDerivative(family, from.gamma), from.orbit.x0);
  } catch (const std::exception& error) {
    reason = error.what();
    return false;
  }
  if (f_hat.size() == 0) {
    reason = "the previous orbit point is an equilibrium";
    return false;
  }
  const Eigen::VectorXd z_pred =
      scaling.FromScaled(scaling.ToScaled(PointVector(from)) + s * from.tangent);
  const Corrected c = Correct(family, z_pred, from.tangent, from.orbit.x0, f_hat, scaling, options);
  if (!c.converged) {
    reason = c.reason;
    return false;
  }
  if (!MakePoint(c, from.tangent, scaling, options, point, reason)) return false;
  const double cosine = point.tangent.dot(from.tangent);
  if (cosine < options.min_tangent_cosine) {
    reason = "the tangent turned too far (cos " + std::to_string(cosine) + ")";
    return false;
  }
  point.step = s;
  point.arclength = from.arclength + s;
  return true;
}

// Illinois iteration for t_gamma = 0 on the arclength between `from` (s = 0)
// and `to` (s = to.step). Returns the point with the smallest |t_gamma|.
std::optional<ContinuationPoint> LocateFold(const SystemFamily& family,
                                            const ContinuationPoint& from,
                                            const ContinuationPoint& to,
                                            const Scaling& scaling,
                                            const OrbitContinuationOptions& options) {
  const Eigen::Index g = from.orbit.x0.size() + 1;
  double s_a = 0.0, g_a = from.tangent[g], s_b = to.step, g_b = to.tangent[g];
  std::optional<ContinuationPoint> best;
  int side = 0;
  for (int iteration = 0; iteration < options.max_fold_iterations; ++iteration) {
    const double s = (s_a * g_b - s_b * g_a) / (g_b - g_a);
    ContinuationPoint point;
    std::string reason;
    if (!StepFrom(family, from, s, scaling, options, point, reason)) break;
    const double value = point.tangent[g];
    if (!best || std::abs(value) < std::abs(best->tangent[g])) best = point;
    if (std::abs(value) <= options.fold_tangent_tol) break;
    if ((value > 0) == (g_b > 0)) {
      s_b = s;
      g_b = value;
      if (side == -1) g_a *= 0.5;
      side = -1;
    } else {
      s_a = s;
      g_a = value;
      if (side == 1) g_b *= 0.5;
      side = 1;
    }
  }
  if (best) best->fold = true;
  return best;
}

StabilityChange ClassifyChange(const PeriodicOrbitSolution& orbit) {
  int nearest = -1;
  double distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < orbit.multipliers.size(); ++k) {
    if (k == orbit.trivial_index) continue;
    const double d = std::abs(std::abs(orbit.multipliers[k]) - 1.0);
    if (d < distance) {
      distance = d;
      nearest = k;
    }
  }
  if (nearest < 0) return StabilityChange::kNone;
  const std::complex<double> mu = orbit.multipliers[nearest];
  if (std::abs(mu.imag()) > 1e-9 * std::abs(mu)) return StabilityChange::kComplexPair;
  return mu.real() > 0 ? StabilityChange::kThroughPlusOne : StabilityChange::kThroughMinusOne;
}

void Append(OrbitBranch& branch, ContinuationPoint point, const OrbitContinuationOptions& options) {
  if (!branch.points.empty() &&
      point.unstable_multipliers != branch.points.back().unstable_multipliers) {
    point.stability_change = ClassifyChange(point.orbit);
    branch.stability_changes.push_back(static_cast<int>(branch.points.size()));
  }
  if (point.fold) branch.folds.push_back(static_cast<int>(branch.points.size()));
  branch.points.push_back(std::move(point));
  if (options.on_point) options.on_point(branch.points.back());
}

// The first point: (4) with the hyperplane normal to `direction`, predicted
// at (x_guess, T_guess, gamma_guess). On failure sets branch.status and
// branch.reason and returns false.
bool StartBranch(const SystemFamily& family,
                 const Eigen::VectorXd& x_guess,
                 double T_guess,
                 double gamma_guess,
                 const Eigen::VectorXd& direction,
                 const Scaling& scaling,
                 const OrbitContinuationOptions& options,
                 OrbitBranch& branch) {
  const Eigen::Index n = x_guess.size();
  const Eigen::VectorXd t0 = direction.normalized();
  Eigen::VectorXd z_pred(n + 2);
  z_pred << x_guess, T_guess, gamma_guess;
  Eigen::VectorXd f_hat;
  try {
    f_hat = PhaseNormal(MemberWithDerivative(family, gamma_guess), x_guess);
  } catch (const std::exception& error) {
    branch.reason = std::string("no field at the guess: ") + error.what();
    return false;
  }
  if (f_hat.size() == 0) {
    branch.reason = "the guess is an equilibrium (F = 0)";
    return false;
  }
  const Corrected c = Correct(family, z_pred, t0, x_guess, f_hat, scaling, options);
  ContinuationPoint point;
  std::string reason = c.reason;
  if (!c.converged || !MakePoint(c, t0, scaling, options, point, reason)) {
    branch.status = ContinuationStatus::kStartFailed;
    branch.reason = "first orbit: " + reason;
    return false;
  }
  if (point.orbit.amplitude.maxCoeff() < options.collapse_amplitude) {
    branch.status = ContinuationStatus::kStartFailed;
    branch.reason = "first orbit: the corrector converged to the equilibrium";
    return false;
  }
  Append(branch, std::move(point), options);
  return true;
}

// Ends the branch on the gamma bound that the step from `last` to `point`
// crossed: (4) with the hyperplane gamma = bound, predicted by linear
// interpolation between the two points. Sets branch.status and reason.
void LandOnBound(const SystemFamily& family,
                 const ContinuationPoint& last,
                 const ContinuationPoint& point,
                 const Scaling& scaling,
                 const OrbitContinuationOptions& options,
                 OrbitBranch& branch) {
  const Eigen::Index g = last.orbit.x0.size() + 1;
  const Eigen::Index n = last.orbit.x0.size();
  const double bound = point.gamma < options.gamma_min ? options.gamma_min : options.gamma_max;
  const double theta = (bound - last.gamma) / (point.gamma - last.gamma);
  const Eigen::VectorXd z_last = PointVector(last);
  Eigen::VectorXd z_pred = z_last + theta * (PointVector(point) - z_last);
  z_pred[g] = bound;
  Eigen::VectorXd e_gamma = Eigen::VectorXd::Zero(n + 2);
  e_gamma[g] = 1.0;
  branch.status = ContinuationStatus::kParameterBound;
  branch.reason = "gamma reached the bound " + std::to_string(bound);
  try {
    const Eigen::VectorXd f_hat =
        PhaseNormal(MemberWithDerivative(family, last.gamma), last.orbit.x0);
    const Corrected c = Correct(family, z_pred, e_gamma, last.orbit.x0, f_hat, scaling, options);
    ContinuationPoint end;
    std::string end_reason = c.reason;
    if (c.converged && MakePoint(c, last.tangent, scaling, options, end, end_reason)) {
      end.step = theta * point.step;
      end.arclength = last.arclength + end.step;
      Append(branch, std::move(end), options);
    } else {
      branch.reason += " (the orbit on the bound did not converge: " + end_reason + ")";
    }
  } catch (const std::exception& error) {
    branch.reason += std::string(" (no orbit on the bound: ") + error.what() + ")";
  }
}

}  // namespace

OrbitBranch ContinuePeriodicOrbits(const SystemFamily& family,
                                   const Eigen::VectorXd& x_guess,
                                   double T_guess,
                                   double gamma_guess,
                                   const Eigen::VectorXd& direction,
                                   const OrbitContinuationOptions& options) {
  const Eigen::Index n = x_guess.size();
  if (n == 0) throw std::invalid_argument("ContinuePeriodicOrbits: empty state");
  if (direction.size() != n + 2 || !(direction.norm() > 0.0)) {
    throw std::invalid_argument("ContinuePeriodicOrbits: direction needs n + 2 components");
  }
  if (!(T_guess > 0.0) || !std::isfinite(T_guess) || !std::isfinite(gamma_guess)) {
    throw std::invalid_argument("ContinuePeriodicOrbits: need T_guess > 0 and a finite gamma");
  }
  if (!(options.state_scale > 0.0) || !(options.period_scale > 0.0) ||
      !(options.parameter_scale > 0.0) || !(options.min_step > 0.0) ||
      !(options.initial_step >= options.min_step) || !(options.max_step >= options.initial_step) ||
      !(options.step_growth >= 1.0) || options.max_points < 1) {
    throw std::invalid_argument("ContinuePeriodicOrbits: bad scales or step options");
  }
  const Scaling scaling{options.state_scale, options.period_scale, options.parameter_scale};
  OrbitBranch branch;

  if (!StartBranch(family, x_guess, T_guess, gamma_guess, direction, scaling, options, branch)) {
    return branch;
  }

  double ds = options.initial_step;
  const Eigen::Index g = n + 1;
  double largest_amplitude = branch.points.front().orbit.amplitude.maxCoeff();
  for (;;) {
    if (static_cast<int>(branch.points.size()) >= options.max_points) {
      branch.status = ContinuationStatus::kMaxPoints;
      branch.reason = std::to_string(options.max_points) + " points computed";
      break;
    }
    const ContinuationPoint last = branch.points.back();
    ContinuationPoint point;
    std::string reason;
    if (!StepFrom(family, last, ds, scaling, options, point, reason)) {
      ds *= 0.5;
      if (ds < options.min_step) {
        branch.status = ContinuationStatus::kStepTooSmall;
        branch.reason = "step below " + std::to_string(options.min_step) +
                        " after gamma = " + std::to_string(last.gamma) +
                        ", T = " + std::to_string(last.orbit.period) + ": " + reason;
        break;
      }
      continue;
    }
    if (point.gamma < options.gamma_min || point.gamma > options.gamma_max) {
      LandOnBound(family, last, point, scaling, options, branch);
      break;
    }
    const double amplitude = point.orbit.amplitude.maxCoeff();
    largest_amplitude = std::max(largest_amplitude, amplitude);
    if (amplitude <
        std::max(options.collapse_amplitude, options.collapse_fraction * largest_amplitude)) {
      branch.status = ContinuationStatus::kCollapsed;
      branch.reason =
          "the orbit shrank onto an equilibrium near gamma = " + std::to_string(point.gamma) +
          " (a Hopf point)";
      Append(branch, std::move(point), options);
      break;
    }
    // Approaching a zero of the amplitude (a Hopf point) from the cycle
    // side: at most half the linearly extrapolated distance per step, so the
    // branch ends in the collapse above and does not step through the
    // equilibrium onto the same cycles with the opposite phase.
    const double last_amplitude = last.orbit.amplitude.maxCoeff();
    double step_limit = std::numeric_limits<double>::infinity();
    if (amplitude < last_amplitude) {
      step_limit = 0.5 * amplitude * point.step / (last_amplitude - amplitude);
    }
    if (options.locate_folds && (last.tangent[g] > 0) != (point.tangent[g] > 0) &&
        last.tangent[g] != 0.0 && point.tangent[g] != 0.0) {
      if (std::optional<ContinuationPoint> fold =
              LocateFold(family, last, point, scaling, options)) {
        Append(branch, std::move(*fold), options);
      }
    }
    const bool easy = point.corrector_iterations <= options.easy_iterations;
    const double period = point.orbit.period;
    Append(branch, std::move(point), options);
    if (period > options.max_period) {
      branch.status = ContinuationStatus::kPeriodBound;
      branch.reason = "T = " + std::to_string(period) + " > " + std::to_string(options.max_period) +
                      " (a homoclinic orbit near?)";
      break;
    }
    if (easy) ds = std::min(ds * options.step_growth, options.max_step);
    ds = std::max(options.min_step, std::min(ds, step_limit));
  }
  return branch;
}

}  // namespace covgame
