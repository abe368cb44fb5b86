#include "covgame/dynamics/dde_integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// Nodes per stored step: the dopri5 continuous extension has degree 5 in
// theta, so six nodes determine it.
constexpr int kHistoryNodes = 6;

// Chebyshev-Lobatto nodes theta_j = (1 - cos(j pi / 5)) / 2 on [0, 1] and
// their barycentric weights (-1)^j delta_j, delta = 1/2 at the ends
// (Berrut and Trefethen, SIAM Review 46 (2004), eq. (5.4)): the
// interpolant's Lebesgue constant is below 2, so a node value's rounding is
// amplified by less than 2.
struct LobattoNodes {
  std::array<double, kHistoryNodes> theta{};
  std::array<double, kHistoryNodes> weight{};
  LobattoNodes() {
    const double pi = std::acos(-1.0);
    for (int j = 0; j < kHistoryNodes; ++j) {
      theta[j] = 0.5 * (1.0 - std::cos(j * pi / (kHistoryNodes - 1)));
      weight[j] = ((j % 2 == 0) ? 1.0 : -1.0) * ((j == 0 || j == kHistoryNodes - 1) ? 0.5 : 1.0);
    }
    theta[0] = 0.0;
    theta[kHistoryNodes - 1] = 1.0;
  }
};

const LobattoNodes& Nodes() {
  static const LobattoNodes nodes;
  return nodes;
}

// One accepted step's continuous extension, by its node values.
struct HistorySegment {
  double t_old = 0.0;
  double t_new = 0.0;
  std::array<OdeVector, kHistoryNodes> x;
};

// x(t) for t <= the last accepted step's end: the initial history before
// t_start (x0, or the caller's function), else the continuous extension of
// the step containing t.
class DenseHistory {
 public:
  DenseHistory(double t_start, OdeVector x0, const DelayHistory* initial)
      : t_start_(t_start), x0_(std::move(x0)), initial_(initial) {}

  void Add(double t_old, double t_new, const OdeDenseOutput& dense, double keep_after) {
    HistorySegment segment;
    segment.t_old = t_old;
    segment.t_new = t_new;
    const LobattoNodes& nodes = Nodes();
    for (int j = 0; j < kHistoryNodes; ++j) {
      segment.x[j].resize(x0_.size());
      const double t = j == kHistoryNodes - 1 ? t_new : t_old + nodes.theta[j] * (t_new - t_old);
      dense(t, segment.x[j]);
    }
    segments_.push_back(std::move(segment));
    // Steps older than every delayed time still to be asked for.
    while (segments_.size() > 1 && segments_.front().t_new < keep_after) segments_.pop_front();
  }

  void Evaluate(double t, OdeVector& out) const {
    if (t <= t_start_ || segments_.empty()) {
      // Before the first step a t past t_start (rounding of t - tau) reads
      // x(t_start) = x0.
      if (initial_ != nullptr && t < t_start_) {
        initial_->value(t, out);
        if (out.size() != x0_.size()) {
          throw std::logic_error(
              "delay integration: the initial history at t = " + std::to_string(t) + " has size " +
              std::to_string(out.size()) + ", the state " + std::to_string(x0_.size()));
        }
      } else {
        out = x0_;
      }
      return;
    }
    // The first segment with t_new >= t; a t past the last one (by rounding
    // of t - tau) is read from the last one.
    auto it = std::lower_bound(
        segments_.begin(), segments_.end(), t, [](const HistorySegment& segment, double time) {
          return segment.t_new < time;
        });
    if (it == segments_.end()) {
      const HistorySegment& last = segments_.back();
      const double slack = 64.0 * std::numeric_limits<double>::epsilon() *
                           std::max(std::abs(t), std::abs(last.t_new));
      if (t - last.t_new > slack) {
        throw std::logic_error("delay integration: x(" + std::to_string(t) +
                               ") asked for beyond the history, which ends at " +
                               std::to_string(last.t_new));
      }
      --it;
    }
    Interpolate(*it, (t - it->t_old) / (it->t_new - it->t_old), out);
  }

 private:
  static void Interpolate(const HistorySegment& segment, double theta, OdeVector& out) {
    const LobattoNodes& nodes = Nodes();
    std::array<double, kHistoryNodes> c{};
    double denominator = 0.0;
    for (int j = 0; j < kHistoryNodes; ++j) {
      const double d = theta - nodes.theta[j];
      if (d == 0.0) {
        out = segment.x[j];
        return;
      }
      c[j] = nodes.weight[j] / d;
      denominator += c[j];
    }
    out.assign(segment.x[0].size(), 0.0);
    for (int j = 0; j < kHistoryNodes; ++j) {
      const double w = c[j] / denominator;
      for (std::size_t i = 0; i < out.size(); ++i) out[i] += w * segment.x[j][i];
    }
  }

  double t_start_;
  OdeVector x0_;
  const DelayHistory* initial_;  // nullptr: the constant x0
  std::deque<HistorySegment> segments_;
};

void CheckHistoryBreaks(const std::vector<double>& breaks, double t_start) {
  for (double b : breaks) {
    if (!std::isfinite(b) || b > t_start) {
      throw std::invalid_argument(
          "delay integration: a history break must be finite and <= " + std::string("t_start = ") +
          std::to_string(t_start) + ", got " + std::to_string(b));
    }
  }
}

}  // namespace

std::vector<double> DelayBreakingPoints(const std::vector<double>& delays,
                                        double t_start,
                                        double t_end,
                                        int order,
                                        const std::vector<double>& history_breaks) {
  CheckHistoryBreaks(history_breaks, t_start);
  std::vector<double> positive;
  for (double tau : delays) {
    if (tau > 0.0 && std::find(positive.begin(), positive.end(), tau) == positive.end()) {
      positive.push_back(tau);
    }
  }
  // The sources of jumps: t_start first (its points are pushed exactly as
  // without a history), then the history's breaks that can reach past
  // t_start, b + order tau_max > t_start.
  const double tau_max =
      positive.empty() ? 0.0 : *std::max_element(positive.begin(), positive.end());
  std::vector<double> sources = {t_start};
  for (double b : history_breaks) {
    if (b + order * tau_max > t_start) sources.push_back(b);
  }
  // sums[q] = { sum_k n_k tau_k : sum_k n_k = q }, built level by level.
  std::vector<double> points;
  std::vector<double> level = {0.0};
  for (int q = 1; q <= order && !positive.empty(); ++q) {
    std::vector<double> next;
    for (double base : level) {
      for (double tau : positive) next.push_back(base + tau);
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    for (double source : sources) {
      for (double offset : next) points.push_back(source + offset);
    }
    level = std::move(next);
  }
  std::sort(points.begin(), points.end());
  const double merge = kStepUnderflowUlps * std::numeric_limits<double>::epsilon() *
                       std::max(std::abs(t_start), std::abs(t_end));
  std::vector<double> result;
  for (double t : points) {
    if (!(t > t_start + merge) || !(t < t_end - merge)) continue;
    if (!result.empty() && t - result.back() <= merge) continue;
    result.push_back(t);
  }
  return result;
}

namespace {

// Both IntegrateDelayed: `initial` nullptr for the constant history x0.
OdeSummary IntegrateDelayedFrom(const DelayedOdeField& field,
                                const std::vector<double>& delays,
                                const OdeVector& x0,
                                const DelayHistory* initial,
                                const OdeOptions& options,
                                const OdeSampleObserver& on_sample,
                                const OdeStepObserver& on_step) {
  double tau_min = std::numeric_limits<double>::infinity();
  double tau_max = 0.0;
  for (std::size_t k = 0; k < delays.size(); ++k) {
    if (!std::isfinite(delays[k]) || delays[k] < 0.0) {
      throw std::invalid_argument("delay integration: delay " + std::to_string(k) +
                                  " must be finite and >= 0, got " + std::to_string(delays[k]));
    }
    if (delays[k] > 0.0) tau_min = std::min(tau_min, delays[k]);
    tau_max = std::max(tau_max, delays[k]);
  }
  std::vector<OdeVector> delayed(delays.size());
  if (tau_max == 0.0) {
    // No delay: the ODE x' = f(t, x, x, ..., x), through the ODE integrator.
    const OdeField ode = [&](double t, const OdeVector& x, OdeVector& dxdt) {
      for (OdeVector& value : delayed) value = x;
      field(t, x, delayed, dxdt);
    };
    return IntegrateDormandPrince(ode, x0, options, on_sample, on_step);
  }

  // Steps are at most tau_min long: a delay that is tiny against the run
  // would take more steps than any run can (and looks like a typo).
  if ((options.t_end - options.t_start) / tau_min > kMaxDelaySteps) {
    char text[256];
    std::snprintf(text,
                  sizeof(text),
                  "delay integration: the delay %.10g needs more than %.0e steps over the run "
                  "(steps are at most one delay long); use a delay >= %.10g, or 0 for none",
                  tau_min,
                  kMaxDelaySteps,
                  (options.t_end - options.t_start) / kMaxDelaySteps);
    throw std::invalid_argument(text);
  }
  DenseHistory history(options.t_start, x0, initial);
  OdeOptions dde_options = options;
  dde_options.max_dt = std::min(options.max_dt, tau_min);
  dde_options.breaking_points =
      initial == nullptr
          ? DelayBreakingPoints(delays, options.t_start, options.t_end)
          : DelayBreakingPoints(
                delays, options.t_start, options.t_end, kDdeBreakingOrder, initial->breaks);
  dde_options.on_dense_step = [&](double t_old, double t_new, const OdeDenseOutput& dense) {
    // Kept: everything from t_old - tau_max on (the secant above reads it).
    history.Add(t_old, t_new, dense, t_old - tau_max);
    if (options.on_dense_step) options.on_dense_step(t_old, t_new, dense);
  };
  std::vector<OdeVector> before(delays.size());
  std::vector<OdeVector> after(delays.size());
  dde_options.other_argument_distance = [&](double t_old, double t_new) {
    double distance = 0.0;
    for (std::size_t k = 0; k < delays.size(); ++k) {
      if (delays[k] == 0.0) continue;
      history.Evaluate(t_old - delays[k], before[k]);
      history.Evaluate(t_new - delays[k], after[k]);
      double sum = 0.0;
      for (std::size_t i = 0; i < before[k].size(); ++i) {
        sum += (after[k][i] - before[k][i]) * (after[k][i] - before[k][i]);
      }
      distance = std::max(distance, std::sqrt(sum));
    }
    return distance;
  };
  const OdeField dde = [&](double t, const OdeVector& x, OdeVector& dxdt) {
    for (std::size_t k = 0; k < delays.size(); ++k) {
      if (delays[k] == 0.0) {
        delayed[k] = x;
      } else {
        history.Evaluate(t - delays[k], delayed[k]);
      }
    }
    field(t, x, delayed, dxdt);
  };
  return IntegrateDormandPrince(dde, x0, dde_options, on_sample, on_step);
}

}  // namespace

OdeSummary IntegrateDelayed(const DelayedOdeField& field,
                            const std::vector<double>& delays,
                            const OdeVector& x0,
                            const OdeOptions& options,
                            const OdeSampleObserver& on_sample,
                            const OdeStepObserver& on_step) {
  return IntegrateDelayedFrom(field, delays, x0, nullptr, options, on_sample, on_step);
}

OdeSummary IntegrateDelayed(const DelayedOdeField& field,
                            const std::vector<double>& delays,
                            const DelayHistory& history,
                            const OdeOptions& options,
                            const OdeSampleObserver& on_sample,
                            const OdeStepObserver& on_step) {
  if (!history) throw std::invalid_argument("delay integration: the history has no value function");
  OdeVector x0;
  history.value(options.t_start, x0);
  if (x0.empty()) throw std::invalid_argument("delay integration: the history's state is empty");
  // Checked before integrating, also for a run without delays.
  CheckHistoryBreaks(history.breaks, options.t_start);
  return IntegrateDelayedFrom(field, delays, x0, &history, options, on_sample, on_step);
}

}  // namespace covgame
