// Periodic orbits of an autonomous ODE x' = F(x), F: R^n -> R^n, by single
// shooting with Newton on (x0, T), and their Floquet multipliers from the
// monodromy matrix of the variational equation.
//
// Shooting. With phi(x0, t) the flow and X(t) = d phi / d x0 the solution of
// the variational equation
//   X' = DF(phi(x0, t)) X,   X(0) = I,                                  (1)
// the monodromy matrix is X(T). The orbit through x0 with period T solves
//   r(x0, T) = [ phi(x0, T) - x0           ]  = 0,                       (2)
//              [ <x0 - x_ref, F(x_ref)>    ]
// where the phase condition (second row) removes the translation of x0 along
// the orbit; x_ref is the current Newton iterate, so each step solves the
// bordered system
//   [ X(T) - I    F(phi(x0,T)) ] [dx]   [ -(phi(x0,T) - x0) ]
//   [ F(x0)^T     0            ] [dT] = [  0                ].           (3)
// Near a hyperbolic orbit the bordered matrix is regular and Newton converges
// quadratically (Seydel, "Practical Bifurcation and Stability Analysis",
// Sec. 7.3; Kuznetsov, "Elements of Applied Bifurcation Theory", Sec. 10.3).
//
// Floquet multipliers are the eigenvalues of X(T). One of them is exactly 1
// (the trivial multiplier, eigenvector F(x0)); |mu_trivial - 1| measures the
// accuracy of the computed monodromy. The orbit is orbitally (asymptotically)
// stable iff every other multiplier has |mu| < 1.
//
// Parameter sensitivity. For a member of a family x' = F(x, gamma), w =
// d phi / d gamma solves
//   w' = DF(x) w + dF/dgamma(x),   w(0) = 0,                          (6)
// (integrated with x and X by IntegrateWithSensitivities; the continuation
// of continuation.h uses it).
//
// Integration: IntegrateDormandPrinceToHorizon (dynamics/ode_integrator.h),
// Dormand-Prince 5(4) under step-size control on the
// augmented state [x; vec(X)] (n + n^2 components), so the variational
// equation is integrated with the same steps and error control as x.
//
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "covgame/dynamics/autonomous_system.h"

namespace covgame {

struct FlowOptions {
  // Tolerances of the 5(4) pair on the augmented state. 1e-11 relative gives
  // periods and multipliers to ~1e-9 on the test oscillators at a few
  // thousand steps per period; tighter buys little (rounding ~1e-13 per
  // period).
  double rtol = 1e-11;
  double atol = 1e-11;
  // Accepted-plus-rejected step attempts allowed per integration.
  long max_steps = 200000;
};

enum class FlowStatus { kOk, kFailed };

struct FlowResult {
  FlowStatus status = FlowStatus::kFailed;
  std::string reason;                     // empty when kOk
  Eigen::VectorXd x_end;                  // phi(x0, T)
  Eigen::MatrixXd monodromy;              // X(T) from (1)
  Eigen::VectorXd parameter_sensitivity;  // w(T) from (6), IntegrateWithSensitivities only
  // phi(x0, k T / samples) for k = 0..samples (samples + 1 states).
  std::vector<Eigen::VectorXd> samples;
  long steps = 0;
};

// Integrates x and (1) from 0 to T > 0. `samples` >= 1 output intervals.
// Field failures and step-count overruns are a kFailed status.
// Throws std::invalid_argument for T <= 0, samples < 1 or an empty x0.
FlowResult IntegrateWithMonodromy(const AutonomousSystem& system,
                                  const Eigen::VectorXd& x0,
                                  double T,
                                  int samples,
                                  const FlowOptions& options = {});

// As IntegrateWithMonodromy, and also (6): FlowResult::parameter_sensitivity
// = w(T) = d phi(x0, T; gamma) / d gamma. Throws std::invalid_argument when
// system.parameter_derivative is empty.
FlowResult IntegrateWithSensitivities(const AutonomousSystem& system,
                                      const Eigen::VectorXd& x0,
                                      double T,
                                      int samples,
                                      const FlowOptions& options = {});

// x only (no variational equation; FlowResult::monodromy stays empty): for
// sampling a known orbit.
FlowResult IntegrateFlow(const AutonomousSystem& system,
                         const Eigen::VectorXd& x0,
                         double T,
                         int samples,
                         const FlowOptions& options = {});

struct ShootingOptions {
  FlowOptions flow;
  // Converged when ||phi(x0,T) - x0||_inf <= residual_tol * max(1, ||x0||_inf)
  // and the last Newton correction |dx|_inf <= step_tol * max(1, ||x0||_inf).
  // 1e-9: two to three digits above what the flow at rtol 1e-11 resolves.
  double residual_tol = 1e-9;
  double step_tol = 1e-8;
  int max_iterations = 25;
  // A Newton step whose residual is larger than the current one is halved
  // at most this many times (damped Newton for poor initial guesses).
  int max_halvings = 8;
  // Samples of the converged orbit used for its amplitude and extrema.
  int orbit_samples = 256;
};

enum class ShootingStatus {
  kConverged,
  kMaxIterations,
  kSingular,           // the bordered matrix (3) is numerically singular
  kIntegrationFailed,  // the flow left the field's domain or ran out of steps
  kCollapsed,          // the orbit shrank to an equilibrium (size < 1e-9 of |x|)
};

// "converged", "max_iterations", "singular", "integration_failed", "collapsed".
const char* ToString(ShootingStatus status);

struct PeriodicOrbitSolution {
  ShootingStatus status = ShootingStatus::kMaxIterations;
  std::string reason;
  Eigen::VectorXd x0;   // a point on the orbit
  double period = 0.0;  // T
  int iterations = 0;
  double residual = 0.0;  // ||phi(x0,T) - x0||_inf at the returned x0, T
  Eigen::MatrixXd monodromy;
  // Eigenvalues of the monodromy, sorted by decreasing modulus.
  Eigen::VectorXcd multipliers;
  int trivial_index = -1;                 // the multiplier closest to 1
  double trivial_multiplier_error = 0.0;  // |mu_trivial - 1|
  double max_nontrivial_modulus = 0.0;    // max |mu| over the others (0 if n = 1)
  bool orbitally_stable = false;          // max_nontrivial_modulus < 1
  // Over orbit_samples + 1 equally spaced points of one period:
  Eigen::VectorXd amplitude;           // half the peak-to-peak range of each coordinate
  Eigen::VectorXd mean;                // time average of each coordinate
  std::vector<Eigen::VectorXd> orbit;  // the samples themselves
};

// Newton on (2) from the guess (x_guess, T_guess), e.g. a point and period of
// a DetectedCycle of a simulation (dynamics/cycle_detection.h). Outcomes are statuses.
// Throws std::invalid_argument for T_guess <= 0 or an empty x_guess.
PeriodicOrbitSolution SolvePeriodicOrbit(const AutonomousSystem& system,
                                         const Eigen::VectorXd& x_guess,
                                         double T_guess,
                                         const ShootingOptions& options = {});

// Number of nontrivial multipliers with |mu| > 1 (the trivial one,
// solution.trivial_index, excluded).
int UnstableMultiplierCount(const PeriodicOrbitSolution& solution);

}  // namespace covgame
