// The bifurcation directory written by `covgame bifurcate --out DIR`:
// DIR/equilibrium_branch.csv, DIR/hopf_points.csv, DIR/cycle_branch.csv and
// DIR/seed_branch.csv (columns in docs/bifurcation.md). Each function returns
// the text of one file; numbers are written by FormatShortest, so they read
// back to the same doubles.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "covgame/analysis/bifurcation.h"
#include "covgame/analysis/continuation.h"

namespace covgame {

inline constexpr const char* kEquilibriumBranchFileName = "equilibrium_branch.csv";
inline constexpr const char* kHopfPointsFileName = "hopf_points.csv";
inline constexpr const char* kCycleBranchFileName = "cycle_branch.csv";
inline constexpr const char* kSeedBranchFileName = "seed_branch.csv";

// The payoff H at a state of the game (gain-independent), evaluated over the
// orbit samples of each cycle for the H_min and H_max columns.
using OrbitPayoff = std::function<double(const Eigen::VectorXd&)>;

// equilibrium_branch.csv: header "gamma,max_re,unstable,stable,
// eigenvalues_re_im", one row per point of d.equilibrium_branch; max_re is
// the real part of the first (largest) eigenvalue, stable is 1 when no
// eigenvalue is unstable, eigenvalues_re_im lists "re im" pairs separated by
// spaces.
std::string EquilibriumBranchCsv(const BifurcationDiagram& d);

// hopf_points.csv: header "index,gamma,omega,period_at_hopf,l1,criticality,
// alpha_prime,cycle_side,radius_coefficient", one row per Hopf point with
// period_at_hopf = 2 pi / omega and criticality = CriticalityName.
std::string HopfPointsCsv(const BifurcationDiagram& d);

// cycle_branch.csv: header kCycleBranchHeader, one row per point of every
// cycle branch of `d` (hopf_index = the branch's Hopf point), with the
// predicted amplitude max_k PredictedAmplitude. H_min and H_max are the
// range of `payoff` over the orbit samples, NaN when there are none or when
// `payoff` throws.
std::string CycleBranchCsv(const BifurcationDiagram& d, const OrbitPayoff& payoff);

// seed_branch.csv: the columns of cycle_branch.csv for a branch continued
// from a simulated cycle, hopf_index -1 and predicted_amplitude_max NaN.
std::string SeedBranchCsv(const std::vector<ContinuationPoint>& points, const OrbitPayoff& payoff);

// The header line of cycle_branch.csv and seed_branch.csv (no line break):
// hopf_index, gamma, period, amplitude_max, predicted_amplitude_max, H_min,
// H_max, trivial_multiplier_error, max_nontrivial_multiplier, stable (0/1),
// unstable_multipliers, fold (0/1), stability_change (ToString), arclength,
// tangent_gamma (the gamma component of the unit tangent),
// newton_iterations, multipliers_re_im ("re im" pairs separated by spaces).
inline constexpr const char* kCycleBranchHeader =
    "hopf_index,gamma,period,amplitude_max,predicted_amplitude_max,H_min,H_max,"
    "trivial_multiplier_error,max_nontrivial_multiplier,stable,unstable_multipliers,fold,"
    "stability_change,arclength,tangent_gamma,newton_iterations,multipliers_re_im";

}  // namespace covgame
