// The parts of `covgame reproduce` (covgame/experiments/reproduce.h) shared
// by its files (not installed): reproduce.cc runs the pipeline and Section
// 5.1, reproduce_reduced_game.cc the claims of Section 4,
// reproduce_3v1.cc those of Section 5.2, reproduce_figures.cc the figures
// that compare two runs.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "covgame/experiments/reproduce.h"
#include "covgame/geometry/types.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/analysis_figures.h"
#include "covgame/render/gnuplot.h"
#include "internal/number_format.h"

namespace covgame::internal {

// A number in a report cell: `digits` significant digits (%g).
inline std::string Fmt(double value, int digits = 4) { return FormatSignificant(value, digits); }

// A number in a report cell with `decimals` digits after the point (%f).
std::string Fixed(double value, int decimals);

ClaimRow Row(std::string id,
             std::string section,
             std::string claim,
             std::string paper,
             std::string covgame,
             std::string criterion,
             bool agrees,
             std::string note = "");

// One line "covgame reproduce: STAGE" on stderr when options.progress.
void Progress(const ReproduceOptions& options, const std::string& stage);

// The scenario options.examples_dir/FILE. Throws ScenarioError when it is
// missing or invalid.
Scenario LoadExample(const ReproduceOptions& options, const std::string& file);

// max |v_k| (0 for an empty vector).
double MaxNorm(const Eigen::VectorXd& v);

// The largest distance between paper[k] and ours[perm[k]] minimised over the
// permutations (the paper does not say which agent is which).
double MatchedMaxDistance(const Points& paper, const Points& ours);

// The rows of Section 4: the reduced 1-D game (reproduce_reduced_game.cc).
void ReducedGameRows(std::vector<ClaimRow>& rows);

// The rows of Section 5.2, the 3-vs-1 game at sigma = 20 and 60
// (reproduce_3v1.cc), and what its figures need: per case the run, its
// Hessian-block eigenvalues and a title naming its Nash class.
struct Nash3v1 {
  std::vector<RunData> runs;
  std::vector<std::pair<Scenario, SimulationResult>> simulations;  // kept as run directories
  std::vector<HessianBlockSeries> hessian_series;
  std::vector<std::string> titles;
};
Nash3v1 NashRows3v1(const ReproduceOptions& options, std::vector<ClaimRow>& rows);

// max_i |c^p_i - p_i| and max_j |c^s_j - s_j| of the gamma = 1 and gamma = 3
// runs on one log axis: "distance" with distance_gamma1.dat and
// distance_gamma3.dat.
GnuplotFigure DistanceComparisonFigure(const RunData& run1, const RunData& run3);

// H(t) of both runs on one log axis (paper, Fig. H): "payoff" with
// payoff_gamma1.dat and payoff_gamma3.dat.
GnuplotFigure PayoffComparisonFigure(const RunData& run1, const RunData& run3);

}  // namespace covgame::internal
