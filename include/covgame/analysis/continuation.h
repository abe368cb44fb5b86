// Pseudo-arclength continuation of periodic orbits. For a one-parameter family
// x' = F(x, gamma), pseudo-arclength continuation follows the curve of
// periodic orbits z = (x0, T, gamma) in R^{n+2} through folds, where
// natural-parameter continuation in gamma breaks down. At step k, from the
// point z_k with unit tangent t_k, predict z_pred = z_k + ds t_k and solve
//   G(z) = [ phi(x0, T; gamma) - x0          ]  (n)
//          [ <x0 - x_k, F(x_k; gamma_k)>     ]  (phase: fixed hyperplane)
//          [ <D (z - z_pred), t_k>           ]  (arclength)       = 0   (4)
// by Newton with the (n+2) x (n+2) Jacobian
//   [ X(T) - I        F(phi)   w(T) ]
//   [ F(x_k)^T        0        0    ]
//   [ (D t_k)_x^T     (D t_k)_T (D t_k)_gamma ],                        (5)
// where w = d phi / d gamma solves the parameter-sensitivity equation
//   w' = DF(x) w + dF/dgamma(x),   w(0) = 0,                          (6)
// integrated with x and X (n + n^2 + n components). D = diag(1/l, ..., 1/l,
// 1/T_s, 1/gamma_s) scales the unknowns so that the arclength norm
// |D dz| weighs a state change of l, a period change of T_s and a parameter
// change of gamma_s alike. The tangent at a converged point is the null
// vector of the first n + 1 rows of (5) (phase row F(x0)^T at the point
// itself), oriented by <D t_new, D t_old> > 0 and normalised in the scaled
// norm. At a fold of the branch (a saddle-node of cycles) the gamma
// component of the tangent changes sign while (5) stays regular (Keller;
// Seydel Sec. 4.5, 7.6; Kuznetsov Sec. 10.2).
//
// Shooting, monodromy and equation (6): periodic_orbit.h.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "covgame/analysis/periodic_orbit.h"
#include "covgame/dynamics/autonomous_system.h"

namespace covgame {

struct ContinuationPoint;

struct OrbitContinuationOptions {
  FlowOptions flow;
  // The scales l, T_s, gamma_s of D in (4)-(5) (all > 0).
  double state_scale = 1.0;
  double period_scale = 1.0;
  double parameter_scale = 1.0;
  // Arclength steps ds in the scaled norm: start, bounds. A step whose
  // corrector fails (or turns the tangent too far) is halved and retried;
  // below min_step the continuation stops (kStepTooSmall). After a corrector
  // that converged in <= easy_iterations Newton steps the next ds grows by
  // step_growth (capped at max_step).
  double initial_step = 0.02;
  double min_step = 1e-5;
  double max_step = 0.25;
  double step_growth = 1.5;
  int easy_iterations = 4;
  // A step is rejected when the new tangent makes an angle with the old one
  // whose cosine is below this (guards against jumping between branches).
  double min_tangent_cosine = 0.95;
  // Branch points computed (the start and located folds included).
  int max_points = 60;
  // Newton corrector on (4): converged when ||phi - x0||_inf <= residual_tol
  // max(1, ||x0||_inf) and the last correction is below step_tol times
  // max(1, |.|) in x (inf-norm), T and gamma; a residual that grows twice
  // in a row is divergence.
  int max_corrector_iterations = 10;
  double residual_tol = 1e-9;
  double step_tol = 1e-8;
  // Stop when gamma leaves [gamma_min, gamma_max] (kParameterBound; the
  // last point is then solved on the bound itself), when T > max_period
  // (kPeriodBound: e.g. a homoclinic orbit is near), or when the amplitude
  // (max over coordinates of half the peak-to-peak range) drops below
  // max(collapse_amplitude, collapse_fraction * its largest value so far)
  // (kCollapsed: the branch has reached a Hopf point). While the amplitude
  // decreases, a step is at most half its linear extrapolation to zero.
  double gamma_min = -std::numeric_limits<double>::infinity();
  double gamma_max = std::numeric_limits<double>::infinity();
  double max_period = std::numeric_limits<double>::infinity();
  double collapse_amplitude = 1e-7;
  double collapse_fraction = 1e-3;
  int orbit_samples = 256;
  // Folds (sign change of the gamma component of the tangent between two
  // points) are located by an Illinois (modified regula falsi) iteration on
  // the arclength until |t_gamma| <= fold_tangent_tol (scaled, unit tangent)
  // or max_fold_iterations correctors, and inserted as a point with
  // fold = true. With t_gamma ~ c s near the fold, gamma - gamma_fold ~
  // t_gamma^2 / (2 c): 1e-7 puts the located gamma within ~1e-14 / c of the
  // fold, far below the shooting accuracy.
  bool locate_folds = true;
  double fold_tangent_tol = 1e-7;
  int max_fold_iterations = 12;
  // Called with each point as it joins the branch (progress reports).
  std::function<void(const ContinuationPoint&)> on_point;
};

enum class ContinuationStatus {
  kParameterBound,  // gamma left [gamma_min, gamma_max]
  kMaxPoints,       // max_points reached
  kStepTooSmall,    // the corrector failed even at min_step
  kPeriodBound,     // T > max_period
  kCollapsed,       // the orbit shrank onto an equilibrium
  kStartFailed,     // the first orbit did not converge
};
// "parameter_bound", "max_points", "step_too_small", "period_bound",
// "collapsed", "start_failed".
const char* ToString(ContinuationStatus status);

// How the stability of the orbit changed from the previous branch point:
// the nontrivial multiplier nearest the unit circle at the new point is
// real > 0 (through +1: a fold or a branch point of cycles), real < 0
// (through -1: period doubling) or complex (a pair: Neimark-Sacker / torus).
enum class StabilityChange { kNone, kThroughPlusOne, kThroughMinusOne, kComplexPair };
// "none", "+1", "-1", "complex_pair".
const char* ToString(StabilityChange change);

struct ContinuationPoint {
  double gamma = 0.0;
  // x0 (on the phase hyperplane), period, multipliers, amplitude, samples.
  PeriodicOrbitSolution orbit;
  double arclength = 0.0;  // cumulative scaled arclength from the start
  double step = 0.0;       // the ds that produced this point (0 at the start)
  // Unit tangent (dx0, dT, dgamma)/ds in scaled variables (D dz), oriented
  // along the continuation; tangent[n + 1] is the gamma component.
  Eigen::VectorXd tangent;
  int corrector_iterations = 0;
  int unstable_multipliers = 0;                               // UnstableMultiplierCount(orbit)
  bool fold = false;                                          // a located fold: tangent[n + 1] ~ 0
  StabilityChange stability_change = StabilityChange::kNone;  // vs. the previous point
};

struct OrbitBranch {
  std::vector<ContinuationPoint> points;  // in arclength order
  ContinuationStatus status = ContinuationStatus::kStartFailed;
  std::string reason;                  // details of the stop
  std::vector<int> folds;              // indices into points of located folds
  std::vector<int> stability_changes;  // indices of points whose stability differs
                                       // from the previous point
};

// Pseudo-arclength continuation of periodic orbits of `family`. The first
// point solves (4) with z_pred = (x_guess, T_guess, gamma_guess), tangent
// `direction` (n + 2 components in scaled variables, normalised here) and
// phase reference x_guess; e.g. direction = e_gamma gives the orbit at fixed
// gamma = gamma_guess, and (q, 0, 0) the orbit of given projection on q.
// The branch then proceeds in the sense with <t, direction> > 0.
// Outcomes are statuses; throws std::invalid_argument for bad arguments
// (sizes, T_guess <= 0, non-positive scales or steps).
OrbitBranch ContinuePeriodicOrbits(const SystemFamily& family,
                                   const Eigen::VectorXd& x_guess,
                                   double T_guess,
                                   double gamma_guess,
                                   const Eigen::VectorXd& direction,
                                   const OrbitContinuationOptions& options = {});

}  // namespace covgame
