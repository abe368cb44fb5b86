// Delay differential equations with constant delays,
//
//   x'(t) = f(t, x(t), x(t - tau_1), ..., x(t - tau_m)),   t > t_start,
//   x(t)  = x0                                              for t <= t_start,
//
// by the method of steps on IntegrateDormandPrince (ode_integrator.h): the
// same Dormand-Prince 5(4) pair, the same error control, stability cap,
// output sampling and stopping rules. The delayed values come from the
// integrator's own continuous extension (Boost.Odeint's dopri5 calc_state,
// a polynomial of degree 5 in the step fraction theta), kept per accepted
// step as its values at six Chebyshev-Lobatto nodes of the step. Six nodes
// determine a degree-5 polynomial, so the barycentric interpolant through
// them reproduces calc_state exactly up to rounding: the history is the
// dense output itself, not a further approximation of it.
//
// Method of steps: every step is at most tau_min = min{tau_k > 0} long, so a
// stage at t_n + c h <= t_n + tau_min needs x only at times <= t_n, already
// in the history (no iteration). Breaking points: the constant initial
// history has x'(t_start^-) = 0 != x'(t_start^+), and that jump reappears in
// x^{(q+1)} at t_start + sum_k n_k tau_k, sum_k n_k = q. Steps end on every
// such point with q <= kDdeBreakingOrder, so that no step of the fifth-order
// method straddles a jump in a derivative of order <= 5 (Bellen and Zennaro,
// "Numerical Methods for Delay Differential Equations", OUP 2003, Sec. 3.2
// and 4.1; Hairer-Norsett-Wanner I, Sec. II.17).
//
// Delays equal to 0 are allowed and read x(t). With every delay 0 the call
// is IntegrateDormandPrince on f(t, x, x, ..., x): the ODE run, bit for bit.
#pragma once

#include <functional>
#include <vector>

#include "covgame/dynamics/ode_integrator.h"

namespace covgame {

// Breaking points are placed up to this order q (see above): x^{(q+1)} jumps
// at order q, and DOPRI5's local error involves derivatives up to order 6.
inline constexpr int kDdeBreakingOrder = 5;

// Most steps a delayed run may need, (t_end - t_start) / tau_min: 10^7
// steps of the 3-vs-3 game take about an hour.
inline constexpr double kMaxDelaySteps = 1e7;

// f(t, x, delayed, dxdt): delayed[k] = x(t - tau_k) (the delays as given to
// IntegrateDelayed, in order). Same exception contract as OdeField.
using DelayedOdeField = std::function<void(
    double t, const OdeVector& x, const std::vector<OdeVector>& delayed, OdeVector& dxdt)>;

// The breaking points t_start + sum_k n_k tau_k, 1 <= sum_k n_k <= order,
// inside (t_start, t_end), sorted and without duplicates (points closer than
// kStepUnderflowUlps ulps of t_end are merged). Delays equal to 0 add none.
std::vector<double> DelayBreakingPoints(const std::vector<double>& delays,
                                        double t_start,
                                        double t_end,
                                        int order = kDdeBreakingOrder);

// Integrates the DDE above with constant initial history x0. `options` as
// for IntegrateDormandPrince; its max_dt is lowered to tau_min and its
// breaking points replaced by DelayBreakingPoints (the on_dense_step hook is
// taken). Throws std::invalid_argument for a negative or non-finite delay,
// a positive delay below (t_end - t_start) / kMaxDelaySteps, and as
// IntegrateDormandPrince for invalid options.
OdeSummary IntegrateDelayed(const DelayedOdeField& field,
                            const std::vector<double>& delays,
                            const OdeVector& x0,
                            const OdeOptions& options,
                            const OdeSampleObserver& on_sample,
                            const OdeStepObserver& on_step = nullptr);

}  // namespace covgame
