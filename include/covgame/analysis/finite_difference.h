// The one finite-difference checker of the library's analytic derivatives
// (in the spirit of Ceres's GradientChecker), for tests and diagnostics, and
// the one Richardson extrapolation step, which the library's numerical
// directional derivatives (the Hopf forms B and C of hopf.cc) share.
//
// All use one Richardson extrapolation of central differences: with
//   D(h) = (g(x + h e_k) - g(x - h e_k)) / (2 h),
//   R(h) = (4 D(h/2) - D(h)) / 3,
// the truncation error of R is O(h^4 |g^{(5)}|) instead of O(h^2 |g'''|), and
// the rounding error is O(eps_g |g| / h), with eps_g the relative accuracy of
// g. The step along coordinate k is h_k = rel_step * max(1, |x_k|).
// Choosing rel_step: balance (h / ell)^4 against eps_g |g| / (h |g'|) with ell
// the length over which g varies; for a field accurate to ~1e-14 this gives
// h ~ 1e-3 ell, and a relative error ~1e-11.
//
// Preconditions: g is smooth (C^5) on the segment x +- h e_k for every k; a
// kink inside the step (for the coverage game, a Voronoi topology change)
// degrades the result to first order in h.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace covgame {

// R(h) = (4 D(h/2) - D(h)) / 3 for a central-difference estimate D(step)
// (any type with vector arithmetic, e.g. an Eigen vector, real or complex).
template <typename Estimate>
auto RichardsonExtrapolation(const Estimate& central_difference, double h)
    -> decltype(central_difference(h)) {
  return (4.0 * central_difference(0.5 * h) - central_difference(h)) / 3.0;
}

// d g / d x (rows: components of g, columns: components of x) at x.
// Cost: 4 x.size() evaluations of g plus one. Throws std::invalid_argument for
// a non-positive or non-finite rel_step.
inline Eigen::MatrixXd FiniteDifferenceJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& g,
    const Eigen::VectorXd& x,
    double rel_step) {
  if (!(rel_step > 0.0) || !std::isfinite(rel_step)) {
    throw std::invalid_argument("FiniteDifferenceJacobian: rel_step must be positive and finite");
  }
  const Eigen::VectorXd g0 = g(x);
  Eigen::MatrixXd jac(g0.size(), x.size());
  auto central = [&](int k, double h) -> Eigen::VectorXd {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    // Use the steps actually representable in floating point.
    return (g(xp) - g(xm)) / (xp[k] - xm[k]);
  };
  for (int k = 0; k < x.size(); ++k) {
    const double h = rel_step * std::max(1.0, std::abs(x[k]));
    jac.col(k) = RichardsonExtrapolation([&](double step) { return central(k, step); }, h);
  }
  return jac;
}

// Hessian d^2 g / dx dx^T of a scalar function at x, from Richardson-
// extrapolated central second differences (diagonal: 3-point rule; off-diagonal:
// 4-point cross rule), symmetrised. Cost: O(x.size()^2) evaluations.
// Rounding error is O(eps_g |g| / h^2), so rel_step must be larger than for
// FiniteDifferenceJacobian (h ~ 1e-2 ell for eps_g ~ 1e-14).
inline Eigen::MatrixXd FiniteDifferenceHessian(
    const std::function<double(const Eigen::VectorXd&)>& g,
    const Eigen::VectorXd& x,
    double rel_step) {
  if (!(rel_step > 0.0) || !std::isfinite(rel_step)) {
    throw std::invalid_argument("FiniteDifferenceHessian: rel_step must be positive and finite");
  }
  const int n = static_cast<int>(x.size());
  const double g0 = g(x);
  Eigen::VectorXd steps(n);
  for (int k = 0; k < n; ++k) steps[k] = rel_step * std::max(1.0, std::abs(x[k]));
  auto second = [&](int a, int b, double scale) {
    const double ha = scale * steps[a];
    const double hb = scale * steps[b];
    if (a == b) {
      Eigen::VectorXd xp = x, xm = x;
      xp[a] += ha;
      xm[a] -= ha;
      return (g(xp) - 2.0 * g0 + g(xm)) / (ha * ha);
    }
    auto at = [&](double sa, double sb) {
      Eigen::VectorXd y = x;
      y[a] += sa * ha;
      y[b] += sb * hb;
      return g(y);
    };
    return (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * ha * hb);
  };
  Eigen::MatrixXd hess(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      hess(a, b) = (4.0 * second(a, b, 0.5) - second(a, b, 1.0)) / 3.0;
      hess(b, a) = hess(a, b);
    }
  }
  return hess;
}

}  // namespace covgame
