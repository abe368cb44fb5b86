// An initial history for a delayed run (DelayHistory, dde_integrator.h) from
// a sampled trajectory: the times and states of trajectory.csv, path.csv or
// a RunData (io/run_directory.h), e.g. to continue an earlier run, delayed
// or not, with its past as the history.
//
// The samples hold states only, not the (delayed) field, so the slopes come
// from the samples: phi is the C1 piecewise cubic Hermite interpolant
// through (t_k, x_k) with slopes d_k from the parabola through three
// neighbouring samples (h_k = t_{k+1} - t_k, delta_k = (x_{k+1} - x_k) / h_k):
//
//   d_k = (h_k delta_{k-1} + h_{k-1} delta_k) / (h_{k-1} + h_k)  (inside),
//   d_0 = delta_0 - h_0 (delta_1 - delta_0) / (h_0 + h_1),
//   d_{K-1} = delta_{K-2} + h_{K-2} (delta_{K-2} - delta_{K-3}) / (h_{K-3} + h_{K-2}),
//
// (d = delta_0 for two samples). On [t_k, t_{k+1}], with theta = (t - t_k) / h_k,
//
//   phi = (2 theta^3 - 3 theta^2 + 1) x_k + (3 theta^2 - 2 theta^3) x_{k+1}
//         + h_k (theta (1 - theta)^2 d_k - theta^2 (1 - theta) d_{k+1}).
//
// Error (docs/derivations.md, "A sampled initial history"): for a solution
// with |x'''| <= M3 and |x''''| <= M4 (per coordinate) and spacing h,
// |phi - x| <= h^3 M3 / 12 + h^4 M4 / 384: third order (the slopes are
// second-order accurate, h^2 M3 / 6 inside and h^2 M3 / 3 at the ends, and
// enter phi with weight h theta (1 - theta) <= h / 4; exact slopes would
// leave the h^4 M4 / 384 of cubic Hermite interpolation). phi is C1; its
// second derivative jumps at the samples, which are the history's breaks.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "covgame/dynamics/dde_integrator.h"

namespace covgame {

// The history phi(s) = interpolant(t0 + s) for s <= 0, in the time of the
// run that starts at t0 (its t = 0), with breaks t_k - t0 for the samples
// t_k <= t0. `t` strictly increasing and finite, at least two samples; `x`
// one state per time, all of the same size >= 1 and finite. The samples
// must cover [t0 - reach, t0] (reach = the run's largest delay, >= 0);
// samples after t0 are allowed and only shape the slopes near it. The run
// starts from phi(0), which is x_k exactly when t0 = t_k. Outside the
// samples the end pieces are continued (the integrator asks only inside,
// up to rounding). Throws std::invalid_argument with a one-line message
// (the sample's number, from 1, and time) for anything else.
DelayHistory SampledDelayHistory(const std::vector<double>& t,
                                 const std::vector<Eigen::VectorXd>& x,
                                 double t0,
                                 double reach);

}  // namespace covgame
