// Pieces of PeriodicOrbitSolution shared by the shooting (private to the analysis group)
// (analysis/periodic_orbit.cc) and the continuation (analysis/continuation.cc).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "covgame/analysis/periodic_orbit.h"

namespace covgame::internal {

// Reciprocal-condition threshold of the bordered Newton matrices (3) and (5):
// below it the step carries no correct digit (cf. kSingularRcond in
// equilibrium.h).
inline constexpr double kBorderedRcond = 1e-14;

// Multipliers (eigenvalues of the monodromy, by decreasing modulus), the
// trivial one (closest to 1) and the orbital stability of `solution`.
void AnalyzeMonodromy(const Eigen::MatrixXd& monodromy, PeriodicOrbitSolution& solution);

// Stores the samples of one period (the last repeats the first) with the
// amplitude (half the peak-to-peak range, x included) and the time average
// of each coordinate.
void SetOrbitSamples(const std::vector<Eigen::VectorXd>& samples,
                     const Eigen::VectorXd& x,
                     PeriodicOrbitSolution& orbit);

}  // namespace covgame::internal
