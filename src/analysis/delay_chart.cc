#include "covgame/analysis/delay_chart.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

namespace covgame {

std::vector<DelayChartColumn> GameDelayChart(const GameParameters& params,
                                             const GameState& equilibrium,
                                             const std::vector<double>& gammas,
                                             double tau_lo,
                                             double tau_hi,
                                             int tau_points,
                                             const DelayScanOptions& options) {
  std::vector<DelayChartColumn> chart;
  for (double gamma : gammas) {
    if (!std::isfinite(gamma) || !(gamma > 0.0)) {
      throw std::invalid_argument("GameDelayChart: gamma must be positive and finite, got " +
                                  std::to_string(gamma));
    }
    GameParameters at = params;
    at.k_p = gamma * params.k_s;
    const DelayBlocks blocks = GameDelayBlocks(at, equilibrium);
    DelayChartColumn column;
    column.gamma = gamma;
    column.re_without_delay =
        RightmostCharacteristicRoots(blocks, 0.0, 0.0, options.roots).front().lambda.real();
    const DelayScan scan = ScanTotalDelay(blocks, tau_lo, tau_hi, tau_points, options);
    if (scan.cancelled) break;
    column.crossings = scan.crossings;
    const bool stable_at_lo = scan.loci.front().roots.front().lambda.real() < 0.0;
    if (stable_at_lo && !scan.crossings.empty() && scan.crossings.front().destabilising) {
      column.critical = scan.crossings.front();
    }
    chart.push_back(std::move(column));
  }
  return chart;
}

bool RefineDelayCrossing(const DelayBlocks& blocks,
                         double& omega,
                         double& tau,
                         const DelayBoundaryOptions& options) {
  using Complex = std::complex<double>;
  const int d = static_cast<int>(blocks.A0.rows());
  const Eigen::MatrixXcd A0 = blocks.A0.cast<Complex>();
  const Eigen::MatrixXcd Ap = blocks.Ap.cast<Complex>();
  const Eigen::MatrixXcd As = blocks.As.cast<Complex>();
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(d, d);
  double w = omega, t = tau;
  for (int iteration = 0; iteration < options.newton_iterations; ++iteration) {
    const Complex i(0.0, 1.0);
    const Complex decay = std::exp(-i * w * t);
    const Eigen::MatrixXcd delta = i * w * I - A0 - Ap * decay - As;
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(delta);
    const Complex t_w = lu.solve(i * (I + t * Ap * decay)).trace();
    const Complex t_t = lu.solve(i * w * Ap * decay).trace();
    // [Re t_w Re t_t; Im t_w Im t_t] [dw; dt] = [-1; 0].
    const double det = t_w.real() * t_t.imag() - t_t.real() * t_w.imag();
    if (!std::isfinite(det) || det == 0.0) return false;
    const double dw = -t_t.imag() / det;
    const double dt = t_w.imag() / det;
    w += dw;
    t += dt;
    if (!std::isfinite(w) || !std::isfinite(t)) return false;
    if (std::hypot(dw, dt) <= options.newton_tol * (1.0 + std::hypot(w, t))) {
      if (!(w > 0.0) || t < 0.0) return false;
      omega = w;
      tau = t;
      return true;
    }
  }
  return false;
}

namespace {

// One branch through `seed` (at gammas[start]) over the grid, both ways.
std::vector<DelayBranchPoint> ContinueBranch(const std::function<DelayBlocks(double)>& blocks_at,
                                             const std::vector<double>& gammas,
                                             std::size_t start,
                                             DelayBranchPoint seed,
                                             const DelayBoundaryOptions& options) {
  std::vector<DelayBranchPoint> up{seed}, down;
  for (const int direction : {+1, -1}) {
    std::vector<DelayBranchPoint>& out = direction > 0 ? up : down;
    std::vector<DelayBranchPoint> path{seed};
    long k = static_cast<long>(start);
    while (true) {
      const long next = k + direction;
      if (next < 0 || next >= static_cast<long>(gammas.size())) break;
      // From the last point towards gammas[next], halving the step on failure.
      const double target = gammas[static_cast<std::size_t>(next)];
      DelayBranchPoint at = path.back();
      double step = target - at.gamma;
      int halvings = 0;
      bool reached = false;
      while (halvings <= options.max_halvings) {
        const bool full = step == target - at.gamma;
        const double gamma = full ? target : at.gamma + step;  // land on the grid exactly
        // Secant prediction in (omega, tau) from the last two points.
        double omega = at.omega, tau = at.tau;
        if (path.size() >= 2) {
          const DelayBranchPoint& before = path[path.size() - 2];
          const double slope = (gamma - at.gamma) / (at.gamma - before.gamma);
          omega += slope * (at.omega - before.omega);
          tau += slope * (at.tau - before.tau);
        }
        if (RefineDelayCrossing(blocks_at(gamma), omega, tau, options)) {
          at = {gamma, tau, omega};
          path.push_back(at);
          if (full) {
            reached = true;
            break;
          }
          step = target - gamma;
        } else {
          step /= 2.0;
          ++halvings;
        }
      }
      if (!reached) break;  // a fold, or the branch left tau >= 0
      out.push_back(path.back());
      k = next;
    }
  }
  std::reverse(down.begin(), down.end());
  down.insert(down.end(), up.begin(), up.end());
  return down;
}

}  // namespace

DelayBoundary TraceDelayBoundary(const std::function<DelayBlocks(double gamma)>& blocks_at,
                                 const std::function<bool(double gamma)>& stable_without_delay,
                                 const std::vector<double>& gammas,
                                 const std::vector<DelayBranchPoint>& seeds,
                                 const DelayBoundaryOptions& options) {
  if (gammas.empty() || !std::is_sorted(gammas.begin(), gammas.end()) ||
      std::adjacent_find(gammas.begin(), gammas.end()) != gammas.end()) {
    throw std::invalid_argument("TraceDelayBoundary: the gamma grid must be increasing");
  }
  DelayBoundary out;
  // Branch values on the grid, for the duplicate test and the boundary.
  std::vector<std::vector<std::optional<DelayBranchPoint>>> on_grid;
  for (const DelayBranchPoint& seed : seeds) {
    const auto it = std::find(gammas.begin(), gammas.end(), seed.gamma);
    if (it == gammas.end()) {
      throw std::invalid_argument("TraceDelayBoundary: seed gamma " + std::to_string(seed.gamma) +
                                  " is not on the grid");
    }
    const std::size_t k = static_cast<std::size_t>(it - gammas.begin());
    DelayBranchPoint start = seed;
    if (!RefineDelayCrossing(blocks_at(seed.gamma), start.omega, start.tau, options)) continue;
    bool known = false;
    for (const auto& branch : on_grid) {
      known =
          known || (branch[k] && std::abs(branch[k]->tau - start.tau) <= 1e-8 * (1.0 + start.tau));
    }
    if (known) continue;
    std::vector<DelayBranchPoint> branch = ContinueBranch(blocks_at, gammas, k, start, options);
    std::vector<std::optional<DelayBranchPoint>> values(gammas.size());
    for (const DelayBranchPoint& point : branch) {
      const auto at = std::find(gammas.begin(), gammas.end(), point.gamma);
      if (at != gammas.end()) values[static_cast<std::size_t>(at - gammas.begin())] = point;
    }
    out.branches.push_back(std::move(branch));
    on_grid.push_back(std::move(values));
  }
  for (std::size_t k = 0; k < gammas.size(); ++k) {
    if (!stable_without_delay(gammas[k])) continue;
    int best = -1;
    for (std::size_t b = 0; b < on_grid.size(); ++b) {
      if (on_grid[b][k] &&
          (best < 0 || on_grid[b][k]->tau < on_grid[static_cast<std::size_t>(best)][k]->tau)) {
        best = static_cast<int>(b);
      }
    }
    if (best < 0) continue;
    out.boundary.push_back(*on_grid[static_cast<std::size_t>(best)][k]);
    out.boundary_branch.push_back(best);
  }
  return out;
}

DelayBoundary GameDelayBoundary(const GameParameters& params,
                                const GameState& equilibrium,
                                const std::vector<double>& coarse_gammas,
                                const std::vector<double>& fine_gammas,
                                double tau_lo,
                                double tau_hi,
                                int tau_points,
                                std::vector<DelayChartColumn>& chart,
                                const DelayScanOptions& options) {
  chart = GameDelayChart(params, equilibrium, coarse_gammas, tau_lo, tau_hi, tau_points, options);
  std::vector<DelayBranchPoint> seeds;
  for (const DelayChartColumn& column : chart) {
    for (const DelayCrossing& crossing : column.crossings) {
      if (crossing.omega > 0.0) seeds.push_back({column.gamma, crossing.tau, crossing.omega});
    }
  }
  // f_p = k_p (C^p - P): the agents' rows of the Jacobian scale with k_p.
  GameParameters unit = params;
  unit.k_p = params.k_s;
  const DelayBlocks at_one = GameDelayBlocks(unit, equilibrium);
  const int agent_dims = 2 * equilibrium.M();
  const auto blocks_at = [&](double gamma) {
    DelayBlocks blocks = at_one;
    blocks.A0.topRows(agent_dims) *= gamma;
    blocks.Ap.topRows(agent_dims) *= gamma;
    blocks.As.topRows(agent_dims) *= gamma;
    return blocks;
  };
  const auto stable = [&](double gamma) {
    return RightmostCharacteristicRoots(blocks_at(gamma), 0.0, 0.0, options.roots)
               .front()
               .lambda.real() < 0.0;
  };
  return TraceDelayBoundary(blocks_at, stable, fine_gammas, seeds);
}

}  // namespace covgame
