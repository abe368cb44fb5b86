#include "covgame/dynamics/ode_integrator.h"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace covgame {
namespace {

namespace odeint = boost::numeric::odeint;

using Dopri5 = odeint::runge_kutta_dopri5<OdeVector>;

// The real stability interval of DOPRI5 is [-3.307, 0] (stability function
// R(z) = sum_{k<=5} z^k/k! + z^6/600); along rays up to 100 degrees from the
// negative real axis the stability radius stays above 2.9.
constexpr double kDopri5StabilityRadius = 3.3;
// The step cap keeps h * L at this fraction of the stability radius, where
// |R(z)| <= 0.3 on the real axis and <= 0.8 on rays up to 100 degrees: the
// fastest mode is damped by every step instead of being held at the
// tolerance level.
constexpr double kStableStepFraction = 0.8;
// Per-step decay of the remembered Lipschitz estimate: the cap follows a
// Jacobian that shrinks along the trajectory, but slowly enough (a factor 10
// takes ~230 steps) that it does not release the fast mode between two
// steps that see it.
constexpr double kLipschitzMemory = 0.99;

// Grows the trial landing step by this factor before comparing with t_end:
// a step that would leave less than 1% of itself before t_end is stretched to
// land on t_end instead of leaving a sliver step behind.
constexpr double kLandingStretch = 1.01;

// Constants of the starting-step heuristic, Hairer-Norsett-Wanner I, II.4,
// algorithm (a)-(f): when the scaled state or field is tiny (below
// kStartNormFloor) take the fixed guess kStartTinyStep; otherwise
// h0 = kStartFraction * |x0| / |f0|, refined by the second-derivative
// estimate so that h^5 * max(|f0|, |f'|) ~ kStartFraction, and never more
// than kStartGrowthCap * h0.
constexpr double kStartNormFloor = 1e-5;
constexpr double kStartTinyStep = 1e-6;
constexpr double kStartFraction = 0.01;
constexpr double kStartGrowthCap = 100.0;

std::string FormatTime(double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", t);
  return buffer;
}

double MaxNorm(const OdeVector& v) {
  double norm = 0.0;
  for (double value : v) {
    if (std::isnan(value)) return value;  // a NaN field never passes a "< tol" test
    norm = std::max(norm, std::abs(value));
  }
  return norm;
}

bool AllFinite(const OdeVector& v) {
  return std::all_of(v.begin(), v.end(), [](double value) { return std::isfinite(value); });
}

// Root-mean-square norm of v scaled componentwise by atol + rtol |x0|
// (Hairer-Norsett-Wanner I, eq. (4.11)).
double ScaledRmsNorm(const OdeVector& v, const OdeVector& x0, double atol, double rtol) {
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double scale = atol + rtol * std::abs(x0[i]);
    sum += (v[i] / scale) * (v[i] / scale);
  }
  return std::sqrt(sum / static_cast<double>(v.size()));
}

void ValidateOptions(const OdeOptions& options, const OdeVector& x0) {
  auto positive_finite = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (x0.empty()) {
    throw std::invalid_argument("ODE integration: the initial state is empty");
  }
  if (!std::isfinite(options.t_start) || !std::isfinite(options.t_end) ||
      !(options.t_end > options.t_start)) {
    throw std::invalid_argument("ODE integration: t_end (" + FormatTime(options.t_end) +
                                ") must be finite and greater than t_start (" +
                                FormatTime(options.t_start) + ")");
  }
  if (!positive_finite(options.output_dt)) {
    throw std::invalid_argument("ODE integration: output_dt must be positive and finite, got " +
                                FormatTime(options.output_dt));
  }
  if ((options.t_end - options.t_start) / options.output_dt >= kMaxOutputSamples) {
    throw std::invalid_argument("ODE integration: output_dt = " + FormatTime(options.output_dt) +
                                " gives more than " + FormatTime(kMaxOutputSamples) +
                                " samples over [t_start, t_end]; choose output_dt >= (t_end - "
                                "t_start) / " +
                                FormatTime(kMaxOutputSamples));
  }
  if (!positive_finite(options.rtol) || !positive_finite(options.atol)) {
    throw std::invalid_argument(
        "ODE integration: rtol and atol must be positive and finite, got "
        "rtol = " +
        FormatTime(options.rtol) + ", atol = " + FormatTime(options.atol));
  }
  if (!std::isfinite(options.convergence_tol) || options.convergence_tol < 0.0) {
    throw std::invalid_argument("ODE integration: convergence_tol must be finite and >= 0, got " +
                                FormatTime(options.convergence_tol));
  }
  if (!(options.max_dt > 0.0)) {
    throw std::invalid_argument("ODE integration: max_dt must be positive, got " +
                                FormatTime(options.max_dt));
  }
  for (std::size_t k = 0; k < options.breaking_points.size(); ++k) {
    const double b = options.breaking_points[k];
    if (!std::isfinite(b) || (k > 0 && !(b > options.breaking_points[k - 1]))) {
      throw std::invalid_argument(
          "ODE integration: the breaking points must be finite and increasing");
    }
  }
  if (!std::isfinite(options.initial_dt) || options.initial_dt < 0.0) {
    throw std::invalid_argument("ODE integration: initial_dt must be finite and >= 0, got " +
                                FormatTime(options.initial_dt));
  }
}

// The field as odeint wants it, counting evaluations and remembering the
// last (x, f(x)) pair: Dormand-Prince is FSAL, so after an accepted step the
// last evaluation is f(t_n, x_n) and the convergence test can reuse it.
// odeint copies the system object around, so the bookkeeping lives in a
// separate struct the functor points to.
struct FieldRecord {
  const OdeField* field = nullptr;
  long evaluations = 0;
  double last_t = 0.0;
  OdeVector last_x;
  OdeVector last_f;
  // A step taken again (OdeOptions::step_check) restarts the stepper, which
  // asks for f at the step's start once more: the FSAL value held here is
  // handed back instead (no evaluation).
  bool replay = false;
  double replay_t = 0.0;
  OdeVector replay_x;
  OdeVector replay_f;
};

struct CountingSystem {
  FieldRecord* record;
  void operator()(const OdeVector& x, OdeVector& dxdt, double t) const {
    if (record->replay) {
      record->replay = false;
      if (t == record->replay_t && x == record->replay_x) {
        dxdt = record->replay_f;
        return;
      }
    }
    ++record->evaluations;
    record->last_t = t;
    (*record->field)(t, x, dxdt);
    record->last_x = x;
    record->last_f = dxdt;
  }
};

// f(t, x), reusing the recorded evaluation when it is exactly at (t, x).
const OdeVector& FieldAt(CountingSystem system, double t, const OdeVector& x) {
  FieldRecord& record = *system.record;
  if (record.last_t != t || record.last_x != x) {
    OdeVector dxdt(x.size());
    system(x, dxdt, t);
  }
  return record.last_f;
}

// Hairer-Norsett-Wanner I, II.4, starting step size algorithm. Costs one
// field evaluation (the Euler predictor).
double StartingStep(CountingSystem system,
                    double t0,
                    const OdeVector& x0,
                    const OdeVector& f0,
                    const OdeOptions& options) {
  constexpr int kOrder = 5;
  const double d0 = ScaledRmsNorm(x0, x0, options.atol, options.rtol);
  const double d1 = ScaledRmsNorm(f0, x0, options.atol, options.rtol);
  const double h0 =
      (d0 < kStartNormFloor || d1 < kStartNormFloor) ? kStartTinyStep : kStartFraction * d0 / d1;
  OdeVector x1(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) x1[i] = x0[i] + h0 * f0[i];
  OdeVector f1(x0.size());
  system(x1, f1, t0 + h0);
  OdeVector df(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) df[i] = f1[i] - f0[i];
  const double d2 = ScaledRmsNorm(df, x0, options.atol, options.rtol) / h0;
  const double d_max = std::max(d1, d2);
  const double h1 = d_max <= 1e-15 ? std::max(kStartTinyStep, h0 * 1e-3)
                                   : std::pow(kStartFraction / d_max, 1.0 / kOrder);
  const double h = std::min(kStartGrowthCap * h0, h1);
  return std::isfinite(h) && h > 0.0 ? h : kStartTinyStep;
}

// odeint's default step adjuster (step factor 0.9 err^{-1/5}, limited to
// [1/5, 5]) with a mutable upper bound, the stability cap. A trial step above
// the cap is refused before any evaluation (check_step_size_limit) and
// retried at the cap, and no increase goes past it. The cap is owned by
// IntegrateDormandPrince and updated after each accepted step.
class StabilityCappedStepAdjuster : public odeint::default_step_adjuster<double, double> {
 public:
  using Base = odeint::default_step_adjuster<double, double>;
  explicit StabilityCappedStepAdjuster(const double* cap = nullptr) : cap_(cap) {}

  double decrease_step(double dt, double error, int error_order) const {
    return std::min(Base::decrease_step(dt, error, error_order), Cap());
  }
  double increase_step(double dt, double error, int stepper_order) const {
    return std::min(Base::increase_step(dt, error, stepper_order), Cap());
  }
  // The landing step onto t_end may exceed the cap by kLandingStretch.
  bool check_step_size_limit(double dt) const { return dt <= kLandingStretch * Cap(); }
  double get_max_dt() const { return Cap(); }

 private:
  double Cap() const { return cap_ != nullptr ? *cap_ : std::numeric_limits<double>::infinity(); }
  const double* cap_;
};

using ErrorChecker = odeint::
    default_error_checker<Dopri5::value_type, Dopri5::algebra_type, Dopri5::operations_type>;
using ControlledDopri5 =
    odeint::controlled_runge_kutta<Dopri5, ErrorChecker, StabilityCappedStepAdjuster>;
using DenseDopri5 = odeint::dense_output_runge_kutta<ControlledDopri5>;

double Distance(const OdeVector& a, const OdeVector& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

}  // namespace

const char* ToString(OdeStatus status) {
  switch (status) {
    case OdeStatus::kConverged:
      return "converged";
    case OdeStatus::kTEnd:
      return "t_end";
    case OdeStatus::kFailed:
      return "failed";
    case OdeStatus::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

namespace {

// The stability cap after an accepted step that moved the arguments by dx
// and the field by df: the secant L = df / dx, remembered with decay
// kLipschitzMemory, caps the step at kStableStepFraction of DOPRI5's
// stability radius over L (never above max_cap).
void UpdateStepCap(
    double df, double dx, double max_cap, double& lipschitz_estimate, double& step_cap) {
  const double secant = dx > 0.0 ? df / dx : 0.0;
  lipschitz_estimate = std::max(secant, kLipschitzMemory * lipschitz_estimate);
  if (std::isfinite(lipschitz_estimate) && lipschitz_estimate > 0.0) {
    step_cap = std::min(max_cap, kStableStepFraction * kDopri5StabilityRadius / lipschitz_estimate);
  }
}

// The first trial step from (t, x) with f = f(t, x): `initial_dt`, or when it
// is 0 the Hairer-Norsett-Wanner heuristic; if its Euler predictor leaves the
// field's domain, a small fraction of `span` (the controller and the failure
// handling deal with the rest).
double FirstTrialStep(CountingSystem system,
                      double t,
                      const OdeVector& x,
                      const OdeVector& f,
                      const OdeOptions& options,
                      double initial_dt,
                      double span) {
  if (initial_dt != 0.0) return initial_dt;
  try {
    return StartingStep(system, t, x, f, options);
  } catch (const std::invalid_argument&) {
    return kStartTinyStep * span;
  }
}

// One step of `stepper` from t_prev and the checks that every accepted step
// of IntegrateDormandPrince and OdeSliceIntegrator passes: the field defined
// at every stage, a step-size adjustment that succeeds, then rule 1 (a finite
// state) and rule 2 (no step-size underflow). A step ending within
// time_tolerance of `t_snap` is taken to end exactly there (the landing on
// t_end; NaN: never). `accepted` says whether the stepper took the step
// (it may still fail rules 1 and 2); `failure` is empty when every check
// passed.
struct CheckedStep {
  bool accepted = false;
  double t_n = 0.0;
  std::string failure;
};

CheckedStep TakeCheckedStep(DenseDopri5& stepper,
                            CountingSystem system,
                            double t_prev,
                            double t_snap,
                            double time_tolerance) {
  CheckedStep step;
  try {
    stepper.do_step(system);
  } catch (const std::invalid_argument& e) {
    step.failure = "the field is undefined at t = " + FormatTime(system.record->last_t) +
                   " (in the step from t = " + FormatTime(t_prev) + "): " + e.what();
    return step;
  } catch (const odeint::step_adjustment_error& e) {
    step.failure = "step size adjustment failed at t = " + FormatTime(t_prev) + ": " + e.what();
    return step;
  }
  step.accepted = true;
  const double t_new = stepper.current_time();
  step.t_n = std::abs(t_new - t_snap) <= time_tolerance ? t_snap : t_new;
  if (!AllFinite(stepper.current_state())) {
    step.failure = "the state became non-finite in the step from t = " + FormatTime(t_prev) +
                   " to t = " + FormatTime(step.t_n);
  } else if (const double h = step.t_n - t_prev; !(h > time_tolerance)) {
    step.failure =
        "step size underflow at t = " + FormatTime(t_prev) + " (h = " + FormatTime(h) + ")";
  }
  return step;
}

}  // namespace

// One function on purpose: the step loop and its five stop checks (non-finite
// state, step underflow, convergence, end time, cancel) share the stepper,
// the output-grid bookkeeping and the `finish` closure that delivers the
// closing sample; split up, each piece would take all of that as arguments
// and the order of the checks, which decides the reported status, would be
// spread over several functions.
OdeSummary IntegrateDormandPrince(const OdeField& field,
                                  const OdeVector& x0,
                                  const OdeOptions& options,
                                  const OdeSampleObserver& on_sample,
                                  const OdeStepObserver& on_step) {
  ValidateOptions(options, x0);
  const double t_start = options.t_start;
  const double t_end = options.t_end;

  FieldRecord record;
  record.field = &field;
  const CountingSystem system{&record};

  OdeSummary summary;
  summary.t_final = t_start;
  summary.x_final = x0;

  // Times closer than this are the same time: kStepUnderflowUlps roundings of
  // the largest time of the run.
  const double time_tolerance = kStepUnderflowUlps * std::numeric_limits<double>::epsilon() *
                                std::max(std::abs(t_start), std::abs(t_end));

  // ---- Output bookkeeping ----
  long next_sample = 0;  // index k of the next grid time t_start + k output_dt
  bool have_sample = false;
  double last_sample_t = t_start;
  OdeVector last_sample_x;
  auto grid_time = [&](long k) { return t_start + static_cast<double>(k) * options.output_dt; };
  auto deliver = [&](double t, const OdeVector& x) {
    if (on_sample) on_sample(t, x);
    have_sample = true;
    last_sample_t = t;
    last_sample_x = x;
  };
  // Ends the run at (t, x) and delivers the closing sample at t unless the
  // grid already did. If that sample cannot be evaluated the run has failed
  // and ends at the last delivered sample.
  auto finish = [&](OdeStatus status, double t, const OdeVector& x, std::string reason = {}) {
    summary.status = status;
    summary.reason = std::move(reason);
    summary.t_final = t;
    summary.x_final = x;
    if (have_sample && last_sample_t == t) return;
    try {
      deliver(t, x);
    } catch (const std::invalid_argument& e) {
      const std::string why =
          "output sample at t = " + FormatTime(t) + " could not be evaluated: " + e.what();
      summary.reason = summary.status == OdeStatus::kFailed ? summary.reason + "; " + why : why;
      summary.status = OdeStatus::kFailed;
      if (have_sample) {
        summary.t_final = last_sample_t;
        summary.x_final = last_sample_x;
      }
    }
  };
  auto counters = [&]() {
    summary.field_evaluations = record.evaluations;
    return summary;
  };

  // ---- Initial state ----
  if (!AllFinite(x0)) {
    summary.reason = "the initial state is not finite";
    return counters();
  }
  OdeVector f0(x0.size());
  try {
    system(x0, f0, t_start);
    deliver(t_start, x0);
    ++next_sample;
  } catch (const std::invalid_argument& e) {
    summary.reason = "the field is undefined at the initial state (t = " + FormatTime(t_start) +
                     "): " + e.what();
    return counters();
  }
  if (!AllFinite(f0)) {
    summary.status = OdeStatus::kFailed;
    summary.reason =
        "the field is not finite at the initial state (t = " + FormatTime(t_start) + ")";
    return counters();
  }
  if (options.convergence_tol > 0.0 && MaxNorm(f0) < options.convergence_tol) {
    finish(OdeStatus::kConverged, t_start, x0);
    return counters();
  }

  // ---- Stepper ----
  // What make_dense_output(atol, rtol, Dopri5()) builds -- odeint's default
  // error checker around the 5(4) pair, wrapped for dense output (FSAL
  // variant) -- with the stability-capped step adjuster in place of the
  // default one (make_dense_output cannot take a custom adjuster).
  // The user's bound max_dt holds for the landing steps too, which may
  // stretch the cap by kLandingStretch.
  const double max_cap = options.max_dt / kLandingStretch;
  double step_cap = max_cap;
  double lipschitz_estimate = 0.0;
  const bool capped = options.stability_cap || std::isfinite(max_cap);
  DenseDopri5 stepper(ControlledDopri5(ErrorChecker(options.atol, options.rtol),
                                       StabilityCappedStepAdjuster(capped ? &step_cap : nullptr)));
  const double dt0 =
      FirstTrialStep(system, t_start, x0, f0, options, options.initial_dt, t_end - t_start);
  stepper.initialize(x0, t_start, std::min({dt0, t_end - t_start, max_cap}));
  std::size_t next_break = 0;  // first breaking point not yet reached

  double t_prev = t_start;
  OdeVector x_prev = x0;
  OdeVector f_prev = f0;
  OdeVector x_dense(x0.size());
  while (true) {
    // Land the last step on t_end (re-initializing costs one evaluation, once
    // per run, and keeps the field from being evaluated beyond t_end).
    const double t = stepper.current_time();
    if (t_end - t <= time_tolerance) {
      finish(OdeStatus::kTEnd, t_end, x_prev);
      return counters();
    }
    // Likewise land on the next breaking point (none for an ODE).
    while (next_break < options.breaking_points.size() &&
           options.breaking_points[next_break] <= t + time_tolerance) {
      ++next_break;
    }
    const double target = next_break < options.breaking_points.size()
                              ? std::min(t_end, options.breaking_points[next_break])
                              : t_end;
    if (t + kLandingStretch * std::min(stepper.current_time_step(), step_cap) >= target) {
      stepper.initialize(x_prev, t, target - t);
    }

    if (options.on_step_start) {
      const double dt = stepper.current_time_step();
      const double limited = options.on_step_start(t, dt);
      if (limited < dt) {
        // A shorter first trial, from the same start and its FSAL derivative.
        stepper.initialize(x_prev, t_prev, limited);
        record.replay = true;
        record.replay_t = t_prev;
        record.replay_x = x_prev;
        record.replay_f = f_prev;
      }
    }
    // The step, and rules 1 (non-finite state) and 2 (step size underflow).
    const CheckedStep step = TakeCheckedStep(stepper, system, t_prev, t_end, time_tolerance);
    if (step.accepted) ++summary.steps_accepted;
    if (!step.failure.empty()) {
      finish(OdeStatus::kFailed, t_prev, x_prev, step.failure);
      return counters();
    }
    if (options.step_check) {
      const OdeDenseOutput dense = [&stepper](double t_dense, OdeVector& x_out) {
        stepper.calc_state(t_dense, x_out);
      };
      const OdeStepVerdict verdict =
          options.step_check(stepper.previous_time(), stepper.current_time(), dense);
      if (verdict != OdeStepVerdict::kAccept) {
        // Not a step after all: start it again from (t_prev, x_prev), whose
        // derivative f_prev the stepper asks for first.
        --summary.steps_accepted;
        const double h = stepper.current_time() - stepper.previous_time();
        stepper.initialize(x_prev, t_prev, verdict == OdeStepVerdict::kRepeat ? h : 0.5 * h);
        record.replay = true;
        record.replay_t = t_prev;
        record.replay_x = x_prev;
        record.replay_f = f_prev;
        continue;
      }
    }
    const OdeVector& x_n = stepper.current_state();
    const double t_n = step.t_n;
    const bool landed = t_n == t_end;

    if (options.on_dense_step) {
      const OdeDenseOutput dense = [&stepper](double t_dense, OdeVector& x_out) {
        stepper.calc_state(t_dense, x_out);
      };
      options.on_dense_step(stepper.previous_time(), stepper.current_time(), dense);
    }

    // Dense output for the grid times inside (t_prev, t_n].
    long samples_in_step = 0;
    try {
      for (double t_k = grid_time(next_sample); t_k <= t_n + time_tolerance;
           t_k = grid_time(++next_sample)) {
        const double t_eval = std::min(t_k, t_n);
        stepper.calc_state(t_eval, x_dense);
        deliver(t_eval, x_dense);
        // A step spanning many grid times delivers them all before the next
        // poll of on_step; poll inside such a step too.
        if (++samples_in_step % kSamplesPerCancelPoll == 0 && on_step && on_step(t_eval)) {
          finish(OdeStatus::kInterrupted, t_eval, x_dense);
          return counters();
        }
      }
    } catch (const std::invalid_argument& e) {
      // Samples before the failing one were delivered; end at the last one.
      summary.status = OdeStatus::kFailed;
      summary.reason = "output sample at t = " + FormatTime(grid_time(next_sample)) +
                       " could not be evaluated: " + e.what();
      summary.t_final = last_sample_t;
      summary.x_final = last_sample_x;
      return counters();
    }

    // f(t_n, x_n) is the FSAL stage of the accepted step: free.
    OdeVector f_n;
    try {
      f_n = FieldAt(system, stepper.current_time(), x_n);
    } catch (const std::invalid_argument& e) {
      finish(OdeStatus::kFailed,
             t_n,
             x_n,
             "the field is undefined at t = " + FormatTime(t_n) + ": " + e.what());
      return counters();
    }
    // 3. Convergence.
    if (options.convergence_tol > 0.0 && MaxNorm(f_n) < options.convergence_tol) {
      finish(OdeStatus::kConverged, t_n, x_n);
      return counters();
    }
    // Stability cap from the secant Lipschitz estimate
    // L_n = |f_n - f_{n-1}| / |x_n - x_{n-1}| (a lower bound of |J| that
    // picks up the mode that moves the state; once a fast mode starts to be
    // amplified it dominates the secant).
    if (options.stability_cap) {
      double dx = Distance(x_n, x_prev);
      if (options.other_argument_distance) {
        dx = std::max(dx, options.other_argument_distance(t_prev, t_n));
      }
      UpdateStepCap(Distance(f_n, f_prev), dx, max_cap, lipschitz_estimate, step_cap);
    }
    // 4. End time.
    if (landed) {
      finish(OdeStatus::kTEnd, t_end, x_n);
      return counters();
    }
    // 5. Caller's cancel.
    if (on_step && on_step(t_n)) {
      finish(OdeStatus::kInterrupted, t_n, x_n);
      return counters();
    }
    t_prev = t_n;
    x_prev = x_n;
    f_prev = std::move(f_n);
  }
}

// ---- OdeSliceIntegrator ----

struct OdeSliceIntegrator::Impl {
  Impl(OdeField f, const OdeOptions& o)
      : field(std::move(f)),
        options(o),
        max_cap(o.max_dt / kLandingStretch),
        step_cap(max_cap),
        stepper(ControlledDopri5(
            ErrorChecker(o.atol, o.rtol),
            StabilityCappedStepAdjuster(o.stability_cap || std::isfinite(max_cap) ? &step_cap
                                                                                  : nullptr))) {
    record.field = &field;
  }

  OdeField field;
  OdeOptions options;
  FieldRecord record;  // points to `field`; Impl never moves (held by unique_ptr)
  const double max_cap;
  double step_cap;  // read by the stepper's adjuster
  double lipschitz_estimate = 0.0;
  DenseDopri5 stepper;
  bool started = false;    // the stepper holds the step ending at (t_n, x_n)
  bool converged = false;  // a later Advance() returns kConverged at once
  double initial_dt = 0.0;
  double t = 0.0;  // the caller's state: the last slice's end
  OdeVector x;
  double t_n = 0.0;  // the last accepted step's end (== stepper.current_time())
  OdeVector x_n, f_n;
  double last_step = 0.0;

  CountingSystem System() { return CountingSystem{&record}; }
};

OdeSliceIntegrator::OdeSliceIntegrator(OdeField field,
                                       double t0,
                                       const OdeVector& x0,
                                       const OdeOptions& options) {
  OdeOptions checked = options;
  checked.t_start = std::isfinite(t0) ? t0 : 0.0;
  checked.t_end = checked.t_start + 1.0;
  checked.output_dt = 1.0;
  ValidateOptions(checked, x0);
  impl_ = std::make_unique<Impl>(std::move(field), options);
  Reset(t0, x0, options.initial_dt);
}

OdeSliceIntegrator::~OdeSliceIntegrator() = default;

void OdeSliceIntegrator::Reset(double t, const OdeVector& x, double initial_dt) {
  if (!std::isfinite(t) || x.empty() || !AllFinite(x) || !std::isfinite(initial_dt) ||
      initial_dt < 0.0) {
    throw std::invalid_argument(
        "ODE integration: a restart needs a finite time, a non-empty finite state and "
        "initial_dt >= 0");
  }
  Impl& m = *impl_;
  m.t = t;
  m.x = x;
  m.initial_dt = initial_dt;
  m.started = false;
  m.converged = false;
  m.lipschitz_estimate = 0.0;
  m.step_cap = m.max_cap;
}

double OdeSliceIntegrator::t() const { return impl_->t; }
const OdeVector& OdeSliceIntegrator::x() const { return impl_->x; }
double OdeSliceIntegrator::step_size() const { return impl_->last_step; }
long OdeSliceIntegrator::field_evaluations() const { return impl_->record.evaluations; }

// The step loop of IntegrateDormandPrince, with the slice's end taken from
// dense output instead of a landing step; see that function for the checks.
OdeSummary OdeSliceIntegrator::Advance(double t_end,
                                       double output_dt,
                                       const OdeSampleObserver& on_sample) {
  Impl& m = *impl_;
  if (!std::isfinite(t_end) || !(t_end > m.t)) {
    throw std::invalid_argument("ODE integration: a slice must end after t = " + FormatTime(m.t) +
                                ", got t_end = " + FormatTime(t_end));
  }
  if (!(std::isfinite(output_dt) && output_dt > 0.0) ||
      (t_end - m.t) / output_dt >= kMaxOutputSamples) {
    throw std::invalid_argument("ODE integration: output_dt = " + FormatTime(output_dt) +
                                " must be positive, with fewer than " +
                                FormatTime(kMaxOutputSamples) + " samples in the slice");
  }
  const CountingSystem system = m.System();
  const long evaluations_before = m.record.evaluations;
  const double t_slice = m.t;
  const double time_tolerance = kStepUnderflowUlps * std::numeric_limits<double>::epsilon() *
                                std::max(std::abs(t_slice), std::abs(t_end));
  OdeSummary summary;
  auto end = [&](OdeStatus status, double t, const OdeVector& x, std::string reason = {}) {
    summary.status = status;
    summary.reason = std::move(reason);
    summary.t_final = m.t = t;
    summary.x_final = m.x = x;
    summary.field_evaluations = m.record.evaluations - evaluations_before;
    if (status == OdeStatus::kFailed) m.started = false;  // the next slice restarts at (t, x)
    if (status == OdeStatus::kConverged) m.converged = true;
    return summary;
  };
  if (m.converged) return end(OdeStatus::kConverged, m.t, m.x);

  if (!m.started) {
    OdeVector f0(m.x.size());
    try {
      system(m.x, f0, m.t);
    } catch (const std::invalid_argument& e) {
      return end(OdeStatus::kFailed,
                 m.t,
                 m.x,
                 "the field is undefined at t = " + FormatTime(m.t) + ": " + e.what());
    }
    if (!AllFinite(f0)) {
      return end(OdeStatus::kFailed, m.t, m.x, "the field is not finite at t = " + FormatTime(m.t));
    }
    if (m.options.convergence_tol > 0.0 && MaxNorm(f0) < m.options.convergence_tol) {
      return end(OdeStatus::kConverged, m.t, m.x);
    }
    const double dt0 = FirstTrialStep(system, m.t, m.x, f0, m.options, m.initial_dt, t_end - m.t);
    m.stepper.initialize(m.x, m.t, std::min(dt0, m.max_cap));
    m.t_n = m.t;
    m.x_n = m.x;
    m.f_n = std::move(f0);
    m.started = true;
  }

  long next_sample = 1;
  OdeVector x_dense(m.x.size());
  const auto grid_time = [&](long k) { return t_slice + static_cast<double>(k) * output_dt; };
  // The grid times below t_end up to `limit`, inside the stepper's last
  // step [previous_time, t_n] (none before the first step: t_n = t_slice).
  const auto samples_until = [&](double limit) {
    for (double t_k = grid_time(next_sample); t_k < t_end - time_tolerance && t_k <= limit;
         t_k = grid_time(++next_sample)) {
      m.stepper.calc_state(t_k, x_dense);
      if (on_sample) on_sample(t_k, x_dense);
    }
  };
  while (true) {
    if (m.t_n >= t_end - time_tolerance) {
      samples_until(t_end);
      if (std::abs(m.t_n - t_end) <= time_tolerance) {
        x_dense = m.x_n;
      } else {
        m.stepper.calc_state(t_end, x_dense);
      }
      if (on_sample) on_sample(t_end, x_dense);
      return end(OdeStatus::kTEnd, t_end, x_dense);
    }
    samples_until(m.t_n);
    // No landing: a slice's end comes from dense output.
    const CheckedStep step = TakeCheckedStep(m.stepper, system, m.t_n, NAN, time_tolerance);
    if (step.accepted) ++summary.steps_accepted;
    if (!step.failure.empty()) return end(OdeStatus::kFailed, m.t_n, m.x_n, step.failure);
    const OdeVector& x_new = m.stepper.current_state();
    const double t_new = step.t_n;
    OdeVector f_new;
    try {
      f_new = FieldAt(system, t_new, x_new);  // the FSAL stage: free
    } catch (const std::invalid_argument& e) {
      return end(OdeStatus::kFailed,
                 m.t_n,
                 m.x_n,
                 "the field is undefined at t = " + FormatTime(t_new) + ": " + e.what());
    }
    if (m.options.convergence_tol > 0.0 && MaxNorm(f_new) < m.options.convergence_tol) {
      samples_until(t_new);
      m.last_step = t_new - m.t_n;
      return end(OdeStatus::kConverged, t_new, x_new);
    }
    if (m.options.stability_cap) {
      UpdateStepCap(Distance(f_new, m.f_n),
                    Distance(x_new, m.x_n),
                    m.max_cap,
                    m.lipschitz_estimate,
                    m.step_cap);
    }
    m.last_step = t_new - m.t_n;
    m.t_n = t_new;
    m.x_n = x_new;
    m.f_n = std::move(f_new);
  }
}

OdeVector IntegrateDormandPrinceFixedStep(
    const OdeField& field, OdeVector x0, double t0, double h, int n_steps) {
  if (!(std::isfinite(h) && h > 0.0) || n_steps < 0) {
    throw std::invalid_argument("fixed-step integration: need h > 0 and n_steps >= 0");
  }
  Dopri5 stepper;
  auto system = [&field](const OdeVector& x, OdeVector& dxdt, double t) { field(t, x, dxdt); };
  for (int n = 0; n < n_steps; ++n) {
    // t_n = t0 + n h (multiplied, not accumulated, so no drift in t).
    stepper.do_step(system, x0, t0 + n * h, h);
  }
  return x0;
}

OdeHorizonSummary IntegrateDormandPrinceToHorizon(const OdeField& field,
                                                  OdeVector& x,
                                                  double T,
                                                  int samples,
                                                  const OdeHorizonOptions& options,
                                                  const OdeHorizonObserver& on_sample) {
  OdeHorizonSummary summary;
  const auto rhs = [&field](const OdeVector& y, OdeVector& dydt, double t) { field(t, y, dydt); };
  auto stepper = odeint::make_controlled<Dopri5>(options.atol, options.rtol);
  double t = 0.0;
  double dt = T / 100.0;  // first trial; the controller adapts it at once
  try {
    for (int k = 1; k <= samples; ++k) {
      const double t_target = T * k / samples;
      while (t < t_target) {
        if (++summary.steps > options.max_steps) {
          summary.reason = "more than " + std::to_string(options.max_steps) +
                           " step attempts (stiff or blowing up?)";
          return summary;
        }
        // Land exactly on t_target (within a few ulps).
        double h = std::min(dt, t_target - t);
        const bool last = h >= t_target - t;
        const double t_before = t;
        if (stepper.try_step(rhs, x, t, h) == odeint::success) {
          if (last) t = t_target;
          if (!AllFinite(x)) {
            summary.reason = "non-finite state at t = " + std::to_string(t);
            return summary;
          }
          dt = last ? std::max(dt, h) : h;
        } else {
          t = t_before;
          dt = h;
          if (dt < kStepUnderflowUlps * std::numeric_limits<double>::epsilon() * T) {
            summary.reason = "step size underflow at t = " + std::to_string(t);
            return summary;
          }
        }
      }
      if (on_sample) on_sample(k, x);
    }
  } catch (const std::invalid_argument& error) {
    summary.reason = std::string("field failed at t = ") + std::to_string(t) + ": " + error.what();
    return summary;
  } catch (const std::domain_error& error) {
    summary.reason = std::string("field failed at t = ") + std::to_string(t) + ": " + error.what();
    return summary;
  }
  summary.ok = true;
  return summary;
}

}  // namespace covgame
