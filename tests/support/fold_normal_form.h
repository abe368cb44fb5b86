// A planar test system shared by the periodic-orbit and Hopf tests.
#pragma once

#include <Eigen/Core>

#include "covgame/analysis/periodic_orbit.h"

namespace covgame::testing {

// Subcritical Hopf with a fold of cycles:
//   x' = x g - omega y,  y' = y g + omega x,  g = mu + 2 r^2 - r^4,
// i.e. r' = r g(r), theta' = omega. Cycles: circles of radius r with
// mu = r^4 - 2 r^2 (g = 0), period 2 pi / omega, nontrivial multiplier
// exp(T r dg/dr) = exp(4 T r^2 (1 - r^2)): unstable for r < 1, stable for
// r > 1, a fold (saddle-node of cycles) at r = 1, mu = -1.
inline AutonomousSystem FoldNormalForm(double mu, double omega, bool analytic_derivative) {
  AutonomousSystem system;
  system.field = [=](const Eigen::VectorXd& v) {
    const double r2 = v.squaredNorm(), g = mu + 2 * r2 - r2 * r2;
    Eigen::VectorXd f(2);
    f << v[0] * g - omega * v[1], v[1] * g + omega * v[0];
    return f;
  };
  system.jacobian = [=](const Eigen::VectorXd& v) {
    const double r2 = v.squaredNorm(), g = mu + 2 * r2 - r2 * r2;
    const double gx = 4 * v[0] * (1 - r2), gy = 4 * v[1] * (1 - r2);
    Eigen::MatrixXd J(2, 2);
    J << g + v[0] * gx, -omega + v[0] * gy,  //
        omega + v[1] * gx, g + v[1] * gy;
    return J;
  };
  if (analytic_derivative) {
    system.parameter_derivative = [](const Eigen::VectorXd& v, const Eigen::VectorXd&) {
      return Eigen::VectorXd(v);  // dF/dmu = (x, y)
    };
  }
  return system;
}

}  // namespace covgame::testing
