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

// The stage nodes c_i of Dormand-Prince 5(4) (the seventh stage, FSAL, is
// at c = 1 too).
constexpr std::array<double, 6> kDopri5Nodes = {0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0};

// Per-step decay of the remembered contraction rate of the overlap
// iteration (as for the stability cap's Lipschitz estimate in
// ode_integrator.cc): a factor 10 takes ~230 accepted steps, so one large
// early ratio does not set the rule for the rest of a long run, while every
// step taken again measures it anew.
constexpr double kContractionMemory = 0.99;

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

// The node values of the continuous extension `dense` of the step
// [t_old, t_new].
HistorySegment MakeSegment(double t_old, double t_new, const OdeDenseOutput& dense, std::size_t n) {
  HistorySegment segment;
  segment.t_old = t_old;
  segment.t_new = t_new;
  const LobattoNodes& nodes = Nodes();
  for (int j = 0; j < kHistoryNodes; ++j) {
    segment.x[j].resize(n);
    const double t = j == kHistoryNodes - 1 ? t_new : t_old + nodes.theta[j] * (t_new - t_old);
    dense(t, segment.x[j]);
  }
  return segment;
}

// x(t): for t up to the last accepted step's end, the initial history
// before t_start (x0, or the caller's function), else the continuous
// extension of the step containing t; past that end (a delayed argument
// inside the step being taken), the current guess of that step: the
// iterate set by SetGuess, or else the last accepted step's polynomial
// continued beyond its end (the predictor).
class DenseHistory {
 public:
  DenseHistory(double t_start, OdeVector x0, const DelayHistory* initial)
      : t_start_(t_start), x0_(std::move(x0)), initial_(initial) {}

  void Add(double t_old, double t_new, const OdeDenseOutput& dense, double keep_after) {
    segments_.push_back(MakeSegment(t_old, t_new, dense, x0_.size()));
    has_guess_ = false;
    // Steps older than every delayed time still to be asked for.
    while (segments_.size() > 1 && segments_.front().t_new < keep_after) segments_.pop_front();
  }

  // The current step's iterate: its continuous extension from the last pass.
  void SetGuess(double t_old, double t_new, const OdeDenseOutput& dense) {
    guess_ = MakeSegment(t_old, t_new, dense, x0_.size());
    has_guess_ = true;
  }
  // Back to the predictor.
  void ClearGuess() { has_guess_ = false; }

  // The last accepted step's length (infinity before the first).
  double LastStepLength() const {
    return segments_.empty() ? std::numeric_limits<double>::infinity()
                             : segments_.back().t_new - segments_.back().t_old;
  }

  // Times up to this one are read from accepted steps (or the initial
  // history): the last step's end, with a few roundings of slack for a
  // t - tau that rounds past it.
  double AcceptedEnd() const {
    const double end = segments_.empty() ? t_start_ : segments_.back().t_new;
    return end + 64.0 * std::numeric_limits<double>::epsilon() * std::abs(end);
  }

  void Evaluate(double t, OdeVector& out) const {
    if (t > AcceptedEnd()) {
      if (has_guess_) {
        Interpolate(guess_, (t - guess_.t_old) / (guess_.t_new - guess_.t_old), out);
      } else if (!segments_.empty()) {
        const HistorySegment& last = segments_.back();
        Interpolate(last, (t - last.t_old) / (last.t_new - last.t_old), out);
      } else {
        out = x0_;
      }
      return;
    }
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
    if (it == segments_.end()) --it;
    Interpolate(*it, (t - it->t_old) / (it->t_new - it->t_old), out);
  }

 private:
  // The degree-5 polynomial through the segment's nodes at theta; for theta
  // outside [0, 1] (the predictor) the same barycentric formula continues
  // it (it is exact for polynomials everywhere).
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
  HistorySegment guess_;
  bool has_guess_ = false;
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

  // A delay that is tiny against the run looks like a typo (see
  // kMaxDelaySteps).
  if ((options.t_end - options.t_start) / tau_min > kMaxDelaySteps) {
    char text[256];
    std::snprintf(text,
                  sizeof(text),
                  "delay integration: the delay %.10g is below (t_end - t_start) / %.0e; use a "
                  "delay >= %.10g, or 0 for none",
                  tau_min,
                  kMaxDelaySteps,
                  (options.t_end - options.t_start) / kMaxDelaySteps);
    throw std::invalid_argument(text);
  }
  DenseHistory history(options.t_start, x0, initial);
  OdeOptions dde_options = options;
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
  // Overlap: an attempt whose first trial h exceeds the smallest delay has
  // stages whose delayed times t - tau_k lie in the step itself, after
  // t_old, where x is known only as the step's guess X (DenseHistory: the
  // predictor, the last accepted step's polynomial continued past its end,
  // on the first pass; the previous pass's extension after). Two ways to
  // read the delayed arguments (docs/delay.md, "Overlapping steps"), chosen
  // per attempt so that all of its stages read alike:
  //  - mixed (tau_min >= kDdeShiftedOverlap h): delayed_k = X(t - tau_k);
  //  - shifted (tau_min < kDdeShiftedOverlap h): delayed_k = Y_i + (X(t -
  //    tau_k) - X(t)) at the stage t = t_old + c_i h with state Y_i, so the
  //    attempt is DOPRI5 applied to the ODE x' = f(x, x + Delta_k(t)),
  //    Delta_k = X(t - tau_k) - X(t), whose solution is the DDE's.
  // The mixed form gives some stages the extension's fourth-order values in
  // the delayed arguments and the stage's own low-order Y_i in the first,
  // which breaks the cancellations the 5(4) pair's order conditions rely
  // on, the more the more stages overlap: on the paper's 3-vs-3 game with
  // tau = 1e-4 it took 2.4 times the ODE's steps at a larger global error.
  // The shifted form takes the ODE's steps there, but its offsets depend on
  // the guess at every stage, so it needs more passes when the overlap is
  // short.
  // Either way the step is solved by fixed-point iteration on the guess.
  // After each pass, `change` = the change, new extension D against guess
  // G, of what the stages read from the guess: X(t - tau_k) where that lies
  // after t_old (mixed), the offsets Delta_k at the stage times (shifted);
  // scaled by atol + rtol |x|, max-norm. With rho the gain of the pass map
  // from the read values to the extension, the extension's distance to the
  // step's fixed point is at most q change, q = rho / (1 - rho). The step
  // stands when q change <= kDdeFixedPointFraction, else it is taken again
  // from the new guess D; after kDdeMaxStepPasses passes it is taken again
  // from the predictor with half the step. rho is measured on the passes
  // taken again: the extension's change over the whole step (its Lobatto
  // nodes) against the previous pass's change of the read values, per unit
  // of overlap (h - tau_min mixed, h shifted: rho ~ L_tau times that for a
  // field with Lipschitz constant L_tau in the delayed arguments). It is the
  // extension, not the read values, that must settle: a shifted pass moves
  // the offsets by about tau / h of what it moves the solution. Per form
  // the largest rate seen is kept, decaying by kContractionMemory per
  // accepted step. Until one is seen, or while rho >= 1/2, q = 1: the read
  // values' own change below the fraction.
  // Attempts with h <= tau_min read accepted history only: the plain method
  // of steps, one pass.
  enum Form { kHistory, kMixed, kShifted };
  Form form = kHistory;
  int passes = 0;
  dde_options.on_step_start = [&](double /*t*/, double dt) {
    // A pass taken again keeps its attempt's form (the iteration is for one
    // map); a new attempt, or one retried shorter, chooses again.
    if (passes > 0) return dt;
    if (dt > tau_min && tau_min < kDdeShiftedOverlap * dt) {
      // Every stage of a shifted attempt reads the guess, whose first pass
      // continues the last step's polynomial: it is kept within
      // kDdeShiftedReach of that step's length past its end.
      dt = std::min(dt, kDdeShiftedReach * history.LastStepLength());
    }
    form = dt <= tau_min ? kHistory : (tau_min < kDdeShiftedOverlap * dt ? kShifted : kMixed);
    return dt;
  };
  double last_change = 0.0;  // the previous pass's change (passes > 0)
  // Per form, the largest rho per unit of overlap seen; < 0: none yet.
  std::array<double, 3> contraction_rate = {-1.0, -1.0, -1.0};
  // Mixed passes taken again read the same accepted history at the stages
  // whose delayed times precede t_old, so those stages repeat bit for bit:
  // the field's results at them are kept for the attempt (`reused` counts
  // the evaluations saved, which are not reported as evaluations).
  struct StageCall {
    double t = 0.0;
    OdeVector x;
    std::vector<OdeVector> delayed;
    OdeVector dxdt;
  };
  std::vector<StageCall> attempt_calls;
  long reused = 0;
  OdeVector guess_at(x0.size());
  OdeVector guess_back(x0.size());
  OdeVector new_at(x0.size());
  OdeVector new_back(x0.size());
  dde_options.step_check = [&](double t_old, double t_new, const OdeDenseOutput& dense) {
    if (form == kHistory) return OdeStepVerdict::kAccept;
    const bool shifted = form == kShifted;
    const double h = t_new - t_old;
    const double overlap = shifted ? h : h - tau_min;
    const double accepted_end = history.AcceptedEnd();
    double change = 0.0;
    for (double c : kDopri5Nodes) {
      if (c == 0.0) continue;  // t_old: accepted
      const double t = t_old + c * h;
      if (shifted) {
        history.Evaluate(t, guess_at);
        dense(t, new_at);
      }
      for (double tau : delays) {
        if (tau == 0.0) continue;
        const double s = t - tau;
        if (!shifted && s <= accepted_end) continue;
        history.Evaluate(s, guess_back);
        if (s > accepted_end) {
          dense(s, new_back);
        } else {
          new_back = guess_back;
        }
        for (std::size_t i = 0; i < new_back.size(); ++i) {
          const double moved = shifted ? (new_back[i] - new_at[i]) - (guess_back[i] - guess_at[i])
                                       : new_back[i] - guess_back[i];
          const double scale = options.atol + options.rtol * std::abs(new_back[i]);
          change = std::max(change, std::abs(moved) / scale);
        }
      }
    }
    double& rate = contraction_rate[form];
    if (passes > 0 && last_change > 0.0) {
      // The guess is the previous pass's extension over this same step.
      double step_change = 0.0;
      for (double theta : Nodes().theta) {
        const double t = t_old + theta * h;
        history.Evaluate(t, guess_at);
        dense(t, new_at);
        for (std::size_t i = 0; i < new_at.size(); ++i) {
          const double scale = options.atol + options.rtol * std::abs(new_at[i]);
          step_change = std::max(step_change, std::abs(new_at[i] - guess_at[i]) / scale);
        }
      }
      rate = std::max(rate, step_change / last_change / overlap);
    }
    const double rho = rate < 0.0 ? 1.0 : rate * overlap;
    const double q = rho < 0.5 ? rho / (1.0 - rho) : 1.0;
    if (!(q * change > kDdeFixedPointFraction)) {
      passes = 0;
      attempt_calls.clear();
      if (rate > 0.0) rate *= kContractionMemory;
      return OdeStepVerdict::kAccept;
    }
    if (++passes >= kDdeMaxStepPasses) {
      passes = 0;
      attempt_calls.clear();
      history.ClearGuess();
      return OdeStepVerdict::kRetryShorter;
    }
    last_change = change;
    history.SetGuess(t_old, t_new, dense);
    return OdeStepVerdict::kRepeat;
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
  OdeVector extension_at(x0.size());
  const OdeField dde = [&](double t, const OdeVector& x, OdeVector& dxdt) {
    const bool shifted = form == kShifted;
    if (shifted) history.Evaluate(t, extension_at);
    for (std::size_t k = 0; k < delays.size(); ++k) {
      if (delays[k] == 0.0) {
        delayed[k] = x;
        continue;
      }
      history.Evaluate(t - delays[k], delayed[k]);
      if (shifted) {
        for (std::size_t i = 0; i < x.size(); ++i) delayed[k][i] += x[i] - extension_at[i];
      }
    }
    if (form != kMixed) {
      field(t, x, delayed, dxdt);
      return;
    }
    for (const StageCall& call : attempt_calls) {
      if (call.t == t && call.x == x && call.delayed == delayed) {
        dxdt = call.dxdt;
        ++reused;
        return;
      }
    }
    field(t, x, delayed, dxdt);
    attempt_calls.push_back({t, x, delayed, dxdt});
  };
  OdeSummary summary = IntegrateDormandPrince(dde, x0, dde_options, on_sample, on_step);
  summary.field_evaluations -= reused;
  return summary;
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
