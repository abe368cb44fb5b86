#include "covgame/dynamics/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "covgame/dynamics/dde_integrator.h"
#include "covgame/dynamics/ode_integrator.h"
#include "covgame/game/reduced_game.h"
#include "internal/progress_line.h"

namespace covgame {
namespace {

SimulationStatus FromOdeStatus(OdeStatus status) {
  switch (status) {
    case OdeStatus::kConverged:
      return SimulationStatus::kConverged;
    case OdeStatus::kTEnd:
      return SimulationStatus::kTEnd;
    case OdeStatus::kFailed:
      return SimulationStatus::kFailed;
    case OdeStatus::kInterrupted:
      return SimulationStatus::kInterrupted;
  }
  return SimulationStatus::kFailed;
}

Eigen::VectorXd ToEigen(const OdeVector& x) {
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

// Without sample_payoff the samples reach the cycle detector with H = 0: its
// decision (crossings, return-map convergence) never reads H, only the orbit's
// H range does. So when it confirms a cycle the orbit is recomputed by
// DetectCycle on the same history, with the true H on the samples it reads
// (the crossings' interpolation stencils and the last period), and the rows
// equal those of a run with sample_payoff (tests/experiments/sweep_test.cc checks this).
constexpr double kUnsetPayoff = std::numeric_limits<double>::quiet_NaN();

// The drawn path (SimulationOptions::path_tolerance): points offered in time
// order -- every step's end and, inside a step, the halving points where the
// solution bends away from the chord -- are thinned greedily. A run of
// offered points is replaced by the chord from the last kept point (the
// anchor) to the newest one while every point in between stays within the
// tolerance of it; otherwise the point before the newest is kept.
class PathRecorder {
 public:
  PathRecorder(double tolerance, std::vector<TrajectorySample>& path)
      : tolerance_(tolerance), path_(path) {}

  // The path's first point: the run's first sample.
  void Start(double t, const Eigen::VectorXd& x) {
    dim_ = x.size();
    Keep(t, x);
  }

  void Step(double t_old, double t_new, const OdeDenseOutput& dense) {
    if (path_.empty()) return;  // Start comes with the first sample, before any step
    OdeVector x(static_cast<std::size_t>(dim_));
    dense(t_old, x);
    const Eigen::VectorXd a = ToEigen(x);
    dense(t_new, x);
    const Eigen::VectorXd b = ToEigen(x);
    Refine(t_old, a, t_new, b, 0, dense);
    Offer(t_new, b);
  }

  // Ends the path at the run's last state (t_final may lie inside the last
  // step, when the run stopped at a sample); a run without steps has the
  // path from its first sample to its last.
  void Finish(const TrajectorySample& first, double t_final, const Eigen::VectorXd& x_final) {
    if (path_.empty()) Start(first.t, first.x);
    if (x_final.size() != dim_) return;
    while (!pending_.empty() && pending_.back().t > t_final) pending_.pop_back();
    while (path_.size() > 1 && path_.back().t > t_final) path_.pop_back();
    Offer(t_final, x_final);
    if (!pending_.empty()) Keep(pending_.back().t, pending_.back().x);
  }

 private:
  // Halving past this depth stops (2^6 pieces a step): the integrator's
  // steps already follow the solution's curvature, so deeper cuts are never
  // needed at its tolerances; the bound only caps the work of a pathological
  // step.
  static constexpr int kMaxDepth = 6;
  // Points held since the anchor: beyond this many the newest-but-one is
  // kept, which bounds the thinning's work per point.
  static constexpr std::size_t kMaxPending = 64;

  static TrajectorySample Sample(double t, const Eigen::VectorXd& x) {
    TrajectorySample sample;
    sample.t = t;
    sample.x = x;
    sample.H = kUnsetPayoff;
    return sample;
  }

  // Largest distance of a 2-D point of q from its chord a -> b.
  static double Deviation(const Eigen::VectorXd& a,
                          const Eigen::VectorXd& b,
                          const Eigen::VectorXd& q) {
    double worst = 0.0;
    for (Eigen::Index k = 0; k + 1 < q.size(); k += 2) {
      const Eigen::Vector2d u(a[k], a[k + 1]);
      const Eigen::Vector2d d = Eigen::Vector2d(b[k], b[k + 1]) - u;
      const Eigen::Vector2d w = Eigen::Vector2d(q[k], q[k + 1]) - u;
      const double length2 = d.squaredNorm();
      const double s = length2 > 0.0 ? std::clamp(w.dot(d) / length2, 0.0, 1.0) : 0.0;
      worst = std::max(worst, (w - s * d).norm());
    }
    return worst;
  }

  // Offers the halving points inside [ta, tb] where the solution leaves the
  // chord by more than a quarter of the tolerance, in time order.
  void Refine(double ta,
              const Eigen::VectorXd& a,
              double tb,
              const Eigen::VectorXd& b,
              int depth,
              const OdeDenseOutput& dense) {
    const double tm = 0.5 * (ta + tb);
    OdeVector x(static_cast<std::size_t>(dim_));
    dense(tm, x);
    const Eigen::VectorXd m = ToEigen(x);
    if (depth < kMaxDepth && Deviation(a, b, m) > 0.25 * tolerance_) {
      Refine(ta, a, tm, m, depth + 1, dense);
      Offer(tm, m);
      Refine(tm, m, tb, b, depth + 1, dense);
    } else {
      Offer(tm, m);
    }
  }

  void Keep(double t, const Eigen::VectorXd& x) {
    path_.push_back(Sample(t, x));
    pending_.clear();
  }

  void Offer(double t, const Eigen::VectorXd& x) {
    if (t <= (pending_.empty() ? path_.back().t : pending_.back().t)) return;
    bool fits = pending_.size() < kMaxPending;
    for (std::size_t k = 0; fits && k < pending_.size(); ++k) {
      fits = Deviation(path_.back().x, x, pending_[k].x) <= tolerance_;
    }
    if (!fits) {
      const TrajectorySample last = pending_.back();
      Keep(last.t, last.x);
    }
    pending_.push_back(Sample(t, x));
  }

  double tolerance_;
  std::vector<TrajectorySample>& path_;
  std::vector<TrajectorySample> pending_;  // offered since the anchor path_.back()
  Eigen::Index dim_ = 0;
};

// The orbit confirmed by the detector when it had received the first
// `added` samples, with H evaluated where DetectCycle uses it.
std::optional<DetectedCycle> OrbitWithPayoff(const PayoffFunction& payoff,
                                             const SimulationResult& run,
                                             std::size_t added,
                                             const DetectedCycle& placeholder,
                                             const CycleDetectorOptions& options) {
  // The detector's history when it confirmed: CycleDetector::Add keeps the
  // last 2 kMaxWindowSamples samples, cutting back to kMaxWindowSamples.
  std::size_t first = 0;
  std::size_t size = 0;
  constexpr std::size_t kWindow = CycleDetector::kMaxWindowSamples;
  for (std::size_t k = 0; k < added; ++k) {
    if (++size > 2 * kWindow) {
      first += size - kWindow;
      size = kWindow;
    }
  }
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  for (std::size_t k = first; k < added; ++k) {
    t.push_back(run.samples[k].t);
    x.push_back(run.samples[k].x);
  }
  // H on the samples of the last period [t_section - period, t_section] and
  // three before it (the cubic stencil of the opening crossing and the
  // parabola of an extremum at its first sample).
  const double t_open = placeholder.t_section - placeholder.period;
  const std::size_t j_open =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_open) - t.begin());
  std::vector<double> H(t.size(), kUnsetPayoff);
  const auto payoff_from = [&](std::size_t from) {
    for (std::size_t j = from; j < t.size(); ++j) {
      if (std::isnan(H[j])) H[j] = payoff(x[j]).H;
    }
  };
  payoff_from(j_open >= 3 ? j_open - 3 : 0);
  std::optional<DetectedCycle> orbit = DetectCycle(t, x, H, options);
  if (!orbit || !std::isfinite(orbit->H_min) || !std::isfinite(orbit->H_max) ||
      orbit->period != placeholder.period) {
    payoff_from(0);  // cannot happen by the reasoning above; stay correct anyway
    orbit = DetectCycle(t, x, H, options);
  }
  return orbit;
}

}  // namespace

const char* ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kConverged:
      return "converged";
    case SimulationStatus::kTEnd:
      return "t_end";
    case SimulationStatus::kFailed:
      return "failed";
    case SimulationStatus::kInterrupted:
      return "interrupted";
    case SimulationStatus::kPeriodic:
      return "periodic";
  }
  return "unknown";
}

SimulationOptions ReducedGameSimulationOptions() {
  SimulationOptions options;
  options.t_end = 1000.0;
  options.output_dt = 0.1;
  options.rtol = 1e-10;
  options.atol = 1e-10;
  options.convergence_tol = 1e-9;
  return options;
}

namespace {

// Runs one integration (ODE or DDE) with the given observers.
using Integration =
    std::function<OdeSummary(const OdeOptions&, const OdeSampleObserver&, const OdeStepObserver&)>;

SimulationResult SimulateWith(const Integration& integrate,
                              const PayoffFunction& payoff,
                              const SimulationOptions& options,
                              const std::function<bool()>& cancel);

// F's value copied into dxdt, checking its size; a std::domain_error (a
// state outside F's domain) becomes the integrator's failure channel.
template <typename Evaluate>
void CopyField(const Evaluate& evaluate, OdeVector& dxdt) {
  Eigen::VectorXd f;
  try {
    f = evaluate();
  } catch (const std::domain_error& error) {
    throw std::invalid_argument(error.what());
  }
  if (f.size() != static_cast<Eigen::Index>(dxdt.size())) {
    throw std::logic_error("the field returned a vector of size " + std::to_string(f.size()) +
                           " for a state of size " + std::to_string(dxdt.size()));
  }
  std::copy(f.data(), f.data() + f.size(), dxdt.begin());
}

// SimulationOptions::history's contract: the run's start state is the
// history's value at t = 0.
void CheckHistoryStart(const SimulationOptions& options, const Eigen::VectorXd& x0) {
  if (!options.history) return;
  OdeVector at_start;
  options.history.value(0.0, at_start);
  if (at_start.size() != static_cast<std::size_t>(x0.size()) ||
      !std::equal(at_start.begin(), at_start.end(), x0.data())) {
    throw std::invalid_argument(
        "simulation: the start state is not the initial history's value at t = 0 (state size " +
        std::to_string(x0.size()) + ", history size " + std::to_string(at_start.size()) +
        "); start from history.value(0)");
  }
}

}  // namespace

SimulationResult SimulateDelayedSystem(const DelayedSystemField& field,
                                       const PayoffFunction& payoff,
                                       const Eigen::VectorXd& x0,
                                       const SimulationOptions& options,
                                       const std::function<bool()>& cancel) {
  CheckHistoryStart(options, x0);
  const std::vector<double> delays = {options.tau_p, options.tau_s};
  const DelayedOdeField dde = [&](double /*t*/,
                                  const OdeVector& x,
                                  const std::vector<OdeVector>& delayed,
                                  OdeVector& dxdt) {
    CopyField([&] { return field(ToEigen(x), ToEigen(delayed[0]), ToEigen(delayed[1])); }, dxdt);
  };
  const Integration integrate = [&](const OdeOptions& ode_options,
                                    const OdeSampleObserver& on_sample,
                                    const OdeStepObserver& on_step) {
    if (options.history) {
      return IntegrateDelayed(dde, delays, options.history, ode_options, on_sample, on_step);
    }
    return IntegrateDelayed(
        dde, delays, OdeVector(x0.data(), x0.data() + x0.size()), ode_options, on_sample, on_step);
  };
  return SimulateWith(integrate, payoff, options, cancel);
}

SimulationResult SimulateSystem(const AutonomousSystem& system,
                                const PayoffFunction& payoff,
                                const Eigen::VectorXd& x0,
                                const SimulationOptions& options,
                                const std::function<bool()>& cancel) {
  // x' = F(x), autonomous.
  const OdeField field = [&](double /*t*/, const OdeVector& x, OdeVector& dxdt) {
    CopyField([&] { return system.field(ToEigen(x)); }, dxdt);
  };
  const Integration integrate = [&](const OdeOptions& ode_options,
                                    const OdeSampleObserver& on_sample,
                                    const OdeStepObserver& on_step) {
    return IntegrateDormandPrince(
        field, OdeVector(x0.data(), x0.data() + x0.size()), ode_options, on_sample, on_step);
  };
  return SimulateWith(integrate, payoff, options, cancel);
}

namespace {

SimulationResult SimulateWith(const Integration& integrate,
                              const PayoffFunction& payoff,
                              const SimulationOptions& options,
                              const std::function<bool()>& cancel) {
  OdeOptions ode_options;
  ode_options.t_start = 0.0;
  ode_options.t_end = options.t_end;
  ode_options.output_dt = options.output_dt;
  ode_options.rtol = options.rtol;
  ode_options.atol = options.atol;
  ode_options.convergence_tol = options.convergence_tol;

  SimulationResult result;
  if (!(options.path_tolerance >= 0.0) || !std::isfinite(options.path_tolerance)) {
    throw std::invalid_argument("simulation: path_tolerance must be >= 0 and finite");
  }
  PathRecorder path(options.path_tolerance, result.path);
  if (options.path_tolerance > 0.0) {
    ode_options.on_dense_step = [&path](double t_old, double t_new, const OdeDenseOutput& dense) {
      path.Step(t_old, t_new, dense);
    };
  }
  CycleDetector cycle_detector(options.cycle);
  bool cycle_confirmed = false;
  std::size_t confirmed_after = 0;  // samples the detector had when it confirmed
  const OdeSampleObserver on_sample = [&](double t, const OdeVector& x) {
    TrajectorySample sample;
    sample.t = t;
    sample.x = ToEigen(x);
    if (result.samples.empty() && options.path_tolerance > 0.0) path.Start(t, sample.x);
    if (options.sample_payoff) {
      const PayoffSample evaluation = payoff(sample.x);
      sample.H = evaluation.H;
      sample.lyapunov_ratio = evaluation.lyapunov_ratio;
    } else {
      sample.H = kUnsetPayoff;
    }
    if (options.detect_cycles && !cycle_confirmed) {
      cycle_confirmed =
          cycle_detector.Add(sample.t, sample.x, options.sample_payoff ? sample.H : 0.0);
      if (cycle_confirmed) confirmed_after = result.samples.size() + 1;
    }
    result.samples.push_back(std::move(sample));
  };

  internal::ProgressLine progress(options.progress);
  const OdeStepObserver on_step = [&](double t) {
    if (options.progress) {
      char text[64];
      std::snprintf(text, sizeof(text), "t = %.1f / %g", t, options.t_end);
      progress.Update((t - ode_options.t_start) / (options.t_end - ode_options.t_start), text);
    }
    return cycle_confirmed || (cancel && cancel());
  };

  const OdeSummary summary = integrate(ode_options, on_sample, on_step);
  progress.Clear();

  result.status = FromOdeStatus(summary.status);
  if (cycle_confirmed &&
      (summary.status == OdeStatus::kInterrupted || summary.status == OdeStatus::kTEnd)) {
    // The step observer stopped the run because the detector confirmed a
    // cycle (a cancel request in the same step counts as the cycle), or the
    // confirming sample came with the last step.
    result.status = SimulationStatus::kPeriodic;
    result.cycle =
        options.sample_payoff
            ? cycle_detector.orbit()
            : OrbitWithPayoff(
                  payoff, result, confirmed_after, *cycle_detector.orbit(), options.cycle);
  }
  result.reason = summary.reason;
  result.t_final = summary.t_final;
  result.x_final = ToEigen(summary.x_final);
  if (options.path_tolerance > 0.0 && !result.samples.empty()) {
    path.Finish(result.samples.front(), result.t_final, result.x_final);
  }
  result.field_evaluations = summary.field_evaluations;
  result.steps_accepted = summary.steps_accepted;
  return result;
}

}  // namespace

DelayedSystemField DelayedGameField(const GameParameters& params, int M, int N) {
  return [params, M, N](const Eigen::VectorXd& x,
                        const Eigen::VectorXd& x_tau_p,
                        const Eigen::VectorXd& x_tau_s) {
    const Eigen::Index np = 2 * M;
    const Eigen::Index ns = 2 * N;
    // Agents: their own cells (P(t)) weighted by the adversaries' Gaussians
    // as seen tau_p ago.
    Eigen::VectorXd seen_by_agents = x;
    seen_by_agents.tail(ns) = x_tau_p.tail(ns);
    // Adversaries: their own Gaussians (S(t)) over the agents' cells as seen
    // tau_s ago.
    Eigen::VectorXd seen_by_adversaries = x;
    seen_by_adversaries.head(np) = x_tau_s.head(np);
    Eigen::VectorXd f(np + ns);
    f.head(np) = GameField(params, GameState::Unflatten(seen_by_agents, M, N)).head(np);
    f.tail(ns) = GameField(params, GameState::Unflatten(seen_by_adversaries, M, N)).tail(ns);
    // The blocks' own-state terms -k (p - p), -k (s - s) are exact: the
    // velocity k_p (c^p - p_i) is taken with p_i = P(t), and k_s (c^s - s_j)
    // with s_j = S(t), as in seen_by_agents and seen_by_adversaries.
    return f;
  };
}

DelayedSystemField DelayedReducedGameField(const ReducedGameParameters& params) {
  // Validates the parameters (throws std::invalid_argument).
  (void)MakeReducedGameSystem(params.a, params.b, params.sigma, params.k_p, params.k_s);
  return [params](const Eigen::VectorXd& x,
                  const Eigen::VectorXd& x_tau_p,
                  const Eigen::VectorXd& x_tau_s) {
    // c^p depends on s only (seen tau_p ago); c^s on (p seen tau_s ago, s).
    const double c_p =
        EvaluateReducedGame(
            params.a, params.b, params.sigma, params.k_p, params.k_s, x[0], x_tau_p[1])
            .centroid_p;
    const double c_s =
        EvaluateReducedGame(
            params.a, params.b, params.sigma, params.k_p, params.k_s, x_tau_s[0], x[1])
            .centroid_s;
    return Eigen::Vector2d(params.k_p * (c_p - x[0]), params.k_s * (c_s - x[1]));
  };
}

namespace {

bool HasDelay(const SimulationOptions& options) {
  return options.tau_p != 0.0 || options.tau_s != 0.0;
}

}  // namespace

SimulationResult Simulate(const GameParameters& params,
                          const GameState& initial,
                          const SimulationOptions& options,
                          const std::function<bool()>& cancel) {
  const int M = initial.M();
  const int N = initial.N();
  // x' = f(x) = [k_p (C^p - P); k_s (C^s - S)] (eqs. up, us).
  const PayoffFunction payoff = [&](const Eigen::VectorXd& x) {
    const GameEvaluation evaluation = EvaluateGame(params, GameState::Unflatten(x, M, N));
    return PayoffSample{evaluation.H, evaluation.lyapunov_ratio};
  };
  if (!HasDelay(options)) CheckHistoryStart(options, initial.Flatten());
  SimulationResult result =
      HasDelay(options)
          ? SimulateDelayedSystem(
                DelayedGameField(params, M, N), payoff, initial.Flatten(), options, cancel)
          : SimulateSystem(
                MakeGameSystem(params, M, N), payoff, initial.Flatten(), options, cancel);
  result.final_state = GameState::Unflatten(result.x_final, M, N);
  return result;
}

SimulationResult Simulate(const ReducedGameParameters& params,
                          double p0,
                          double s0,
                          const SimulationOptions& options,
                          const std::function<bool()>& cancel) {
  // Validates the parameters (throws std::invalid_argument) before integrating.
  const AutonomousSystem system =
      MakeReducedGameSystem(params.a, params.b, params.sigma, params.k_p, params.k_s);
  const PayoffFunction payoff = [&params](const Eigen::VectorXd& x) {
    try {
      return PayoffSample{
          EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, x[0], x[1])
              .H,
          0.0};
    } catch (const std::domain_error& error) {  // mass underflow: s far outside [a, b]
      throw std::invalid_argument(error.what());
    }
  };
  if (HasDelay(options)) {
    return SimulateDelayedSystem(
        DelayedReducedGameField(params), payoff, Eigen::Vector2d(p0, s0), options, cancel);
  }
  CheckHistoryStart(options, Eigen::Vector2d(p0, s0));
  return SimulateSystem(system, payoff, Eigen::Vector2d(p0, s0), options, cancel);
}

std::optional<Eigen::VectorXd> TrajectoryTailMean(const std::vector<TrajectorySample>& samples,
                                                  double fraction) {
  const std::size_t count = samples.size();
  if (count == 0) return std::nullopt;
  const std::size_t tail =
      std::max<std::size_t>(1, static_cast<std::size_t>(fraction * static_cast<double>(count)));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(samples.back().x.size());
  for (std::size_t k = count - tail; k < count; ++k) sum += samples[k].x;
  return sum / static_cast<double>(tail);
}

Eigen::VectorXd TrajectoryTailHalfRange(const SimulationResult& run, double time_fraction) {
  const double t_tail = run.t_final - time_fraction * run.t_final;
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(run.x_final.size());
  Eigen::VectorXd hi = lo;
  bool first = true;
  for (const TrajectorySample& sample : run.samples) {
    if (sample.t < t_tail) continue;
    if (first) {
      lo = hi = sample.x;
      first = false;
    }
    lo = lo.cwiseMin(sample.x);
    hi = hi.cwiseMax(sample.x);
  }
  return 0.5 * (hi - lo);
}

}  // namespace covgame
