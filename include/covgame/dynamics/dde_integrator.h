// Delay differential equations with constant delays,
//
//   x'(t) = f(t, x(t), x(t - tau_1), ..., x(t - tau_m)),   t > t_start,
//   x(t)  = phi(t)                                          for t <= t_start,
//
// with the initial history phi either the constant x0 (the default) or a
// function given by the caller (DelayHistory), by the method of steps on
// IntegrateDormandPrince (ode_integrator.h): the
// same Dormand-Prince 5(4) pair, the same error control, stability cap,
// output sampling and stopping rules. The delayed values come from the
// integrator's own continuous extension (Boost.Odeint's dopri5 calc_state,
// a polynomial of degree 5 in the step fraction theta), kept per accepted
// step as its values at six Chebyshev-Lobatto nodes of the step. Six nodes
// determine a degree-5 polynomial, so the barycentric interpolant through
// them reproduces calc_state exactly up to rounding: the history is the
// dense output itself, not a further approximation of it.
//
// Method of steps with overlap (Bellen and Zennaro, "Numerical Methods for
// Delay Differential Equations", OUP 2003, the overlapping case): steps are
// chosen by the error control as for the ODE, not bounded by the delays. A
// step no longer than every delay reads x(t_n + c h - tau_k) from the
// history (accepted steps only). A longer one has stages whose delayed time
// lies in the step being taken; it is solved by fixed-point iteration of
// the step: the first pass reads those values from the predictor (the last
// accepted step's polynomial continued past its end), each further pass
// from the previous pass's continuous extension, until the step's extension
// is within kDdeFixedPointFraction of the tolerance of its fixed point (see
// there); a step that does not settle within kDdeMaxStepPasses passes is
// taken again from the predictor with half the step. How the stages read
// the delayed values then depends on the overlap (kDdeShiftedOverlap): a
// delay much shorter than the step is read as the stage's own state plus
// the extension's increment over the delay (the shifted form), which keeps
// the pair's error estimate as for the ODE; otherwise as the extension's
// value (the mixed form).
//
// Breaking points (Bellen and Zennaro, "Numerical Methods for Delay
// Differential Equations", OUP 2003, Sec. 3.2 and 4.1; Hairer-Norsett-Wanner
// I, Sec. II.17). Say x^{(m)} jumps at a time b <= t_start (and the lower
// derivatives are continuous there). For t > t_start, x'(t) = f(..., x(t -
// tau_k), ...) is a smooth function of the delayed values, so x' inherits
// the jump of x^{(m)} at b + tau_k: x^{(m+1)} jumps there. By induction a
// jump of x^{(m)} at b reappears in x^{(m+q)} at b + sum_k n_k tau_k,
// sum_k n_k = q >= 1. Two sources of such b:
//  - t_start, with m = 1: phi'(t_start^-) differs from
//    x'(t_start^+) = f(t_start, phi(t_start), phi(t_start - tau_k)...) in
//    general (always for the constant history, whose slope is 0; a history
//    taken from an earlier run of the same equation may match, which is not
//    detected: the point is kept);
//  - the breaks of a DelayHistory, where phi or a low derivative jumps
//    (the knots of an interpolant: m = 2 for a C1 piecewise cubic).
// Steps end on every b + sum_k n_k tau_k inside (t_start, t_end) with
// 1 <= q <= kDdeBreakingOrder, for every source b. So no step of the
// fifth-order method straddles a jump in a derivative of order <= 5 coming
// from t_start, and of order <= kDdeBreakingOrder + m from a history break
// (the same q for every source: conservative for m >= 2, and the constant
// history then gives exactly the points it always had). A history break b
// with b + kDdeBreakingOrder tau_max <= t_start adds no point.
//
// Delays equal to 0 are allowed and read x(t). With every delay 0 the call
// is IntegrateDormandPrince on f(t, x, x, ..., x): the ODE run, bit for bit
// (the history then only gives x0 = phi(t_start)).
#pragma once

#include <functional>
#include <vector>

#include "covgame/dynamics/ode_integrator.h"

namespace covgame {

// Breaking points are placed up to this order q (see above): x^{(q+1)} jumps
// at order q, and DOPRI5's local error involves derivatives up to order 6.
inline constexpr int kDdeBreakingOrder = 5;

// A positive delay below (t_end - t_start) / kMaxDelaySteps is refused as a
// typo (0 means no delay). Steps may be longer than a delay, but the
// breaking points crowd within kDdeBreakingOrder tau of t_start and each
// overlapping step is iterated.
inline constexpr double kMaxDelaySteps = 1e7;

// A step whose delayed arguments lie inside itself (overlap, see above)
// stands when its continuous extension is within this fraction of the
// tolerance atol + rtol |x| (max-norm) of the step's fixed point, by the
// contraction estimate of dde_integrator.cc: the iteration then adds a small
// fraction to the local error the 5(4) pair allows (up to one tolerance).
inline constexpr double kDdeFixedPointFraction = 0.1;

// An overlapping attempt (first trial h > tau_min) reads its delayed
// arguments in the shifted form when tau_min < kDdeShiftedOverlap h, else in
// the mixed form (dde_integrator.cc, docs/delay.md). Below c_2 h = 0.2 h
// every stage after the first reads inside the step, so the shifted form's
// offsets are increments of one polynomial; 0.1 leaves a margin. Larger
// thresholds (0.2-1) cost up to 30% more field evaluations on the paper's
// 3-vs-3 game at tau_p = 0.5 and 1.7-2.8x more steps on the delayed spiral
// tests; with 0.1 no measured case costs more than the mixed form alone
// (docs/delay.md has the table).
inline constexpr double kDdeShiftedOverlap = 0.1;

// A shifted attempt's first trial is at most this many times the last
// accepted step: its first pass reads the predictor at every stage, and a
// polynomial continued further than its own step is off by more than the
// tolerance, which the error test would take for a local error.
inline constexpr double kDdeShiftedReach = 2.0;

// Passes of one step before it is taken again with half the step size.
inline constexpr int kDdeMaxStepPasses = 5;

// f(t, x, delayed, dxdt): delayed[k] = x(t - tau_k) (the delays as given to
// IntegrateDelayed, in order). Same exception contract as OdeField.
using DelayedOdeField = std::function<void(
    double t, const OdeVector& x, const std::vector<OdeVector>& delayed, OdeVector& dxdt)>;

// An initial history x(t) = phi(t) for t <= t_start that is not constant:
// e.g. the past of an earlier run (SampledDelayHistory,
// sampled_history.h), or a formation already moving.
struct DelayHistory {
  // phi(t, x): assigns phi(t) to x (resizing it) for any t <= t_start, and
  // the integrator asks only for t in [t_start - tau_max, t_start]. The
  // run starts from x(t_start) = phi(t_start). Must be deterministic; it may
  // throw as an OdeField may (std::invalid_argument ends the run with
  // kFailed).
  std::function<void(double t, OdeVector& x)> value;
  // The times b <= t_start where phi or one of its derivatives of order
  // <= kDdeBreakingOrder jumps (the knots of an interpolant), in any order.
  // Empty for a smooth phi.
  std::vector<double> breaks;

  // True when a history is given (value set).
  explicit operator bool() const { return static_cast<bool>(value); }
};

// The breaking points b + sum_k n_k tau_k, 1 <= sum_k n_k <= order, for b
// = t_start and each b in history_breaks (see above), inside (t_start,
// t_end), sorted and without duplicates (points closer than
// kStepUnderflowUlps ulps of max(|t_start|, |t_end|) are merged). Delays
// equal to 0 add none. With no history breaks: the points of the constant
// history. Throws std::invalid_argument for a history break that is not
// finite or lies after t_start.
std::vector<double> DelayBreakingPoints(const std::vector<double>& delays,
                                        double t_start,
                                        double t_end,
                                        int order = kDdeBreakingOrder,
                                        const std::vector<double>& history_breaks = {});

// Integrates the DDE above with constant initial history x0. `options` as
// for IntegrateDormandPrince; its breaking points are replaced by
// DelayBreakingPoints (the on_dense_step hook is taken, and step_check is
// the overlap iteration above). field_evaluations counts every pass. Throws std::invalid_argument
// for a negative or non-finite delay, a positive delay below (t_end - t_start) / kMaxDelaySteps,
// and as IntegrateDormandPrince for invalid options.
OdeSummary IntegrateDelayed(const DelayedOdeField& field,
                            const std::vector<double>& delays,
                            const OdeVector& x0,
                            const OdeOptions& options,
                            const OdeSampleObserver& on_sample,
                            const OdeStepObserver& on_step = nullptr);

// The same from the history `history` (x(t) = history.value(t) for
// t <= t_start, x0 = history.value(t_start)): the breaking points also
// hold those of history.breaks (DelayBreakingPoints). The constant history
// x0 with no breaks gives IntegrateDelayed(field, delays, x0, ...) bit for
// bit. Throws std::invalid_argument as above, for an empty history.value,
// a value of size 0 or of a size other than x0's, and for bad breaks.
OdeSummary IntegrateDelayed(const DelayedOdeField& field,
                            const std::vector<double>& delays,
                            const DelayHistory& history,
                            const OdeOptions& options,
                            const OdeSampleObserver& on_sample,
                            const OdeStepObserver& on_step = nullptr);

}  // namespace covgame
