// A generic adaptive integrator for autonomous or non-autonomous ODEs
// x' = f(t, x): the embedded Dormand-Prince 5(4) pair (Boost.Odeint's
// runge_kutta_dopri5) under step-size control, with dense output on a fixed
// sampling grid and the stopping rules of covgame's simulations.
//
// This file knows nothing about the game, and it is covgame's one wrapper of
// Boost.Odeint: Simulate() (simulation.h) is built on IntegrateDormandPrince,
// the periodic-orbit flows (analysis/periodic_orbit.h) on
// IntegrateDormandPrinceToHorizon; tests/dynamics/ode_integrator_test.cc
// checks the order on ODEs with known solutions.
//
// References: J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
// formulae", J. Comput. Appl. Math. 6 (1980) 19-26; E. Hairer, S. P. Norsett,
// G. Wanner, Solving Ordinary Differential Equations I, Sec. II.4-II.6
// (step-size control, dense output).
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace covgame {

// The state vector handed to Boost.Odeint (std::vector works with odeint's
// default range algebra without adaptors).
using OdeVector = std::vector<double>;

// The right-hand side: writes dxdt = f(t, x). dxdt has x's size on entry.
// Throwing std::invalid_argument means "x is outside the field's domain of
// definition" (for the game: an agent left Omega, coincident agents); the
// integration then ends with OdeStatus::kFailed. Any other exception
// propagates to the caller.
using OdeField = std::function<void(double t, const OdeVector& x, OdeVector& dxdt)>;

// Called at each output time, in increasing order, with the dense-output
// state there. May throw std::invalid_argument with the same meaning as the
// field.
using OdeSampleObserver = std::function<void(double t, const OdeVector& x)>;

// Called after each accepted step with the step's end time. Returning true
// interrupts the run (OdeStatus::kInterrupted).
using OdeStepObserver = std::function<bool(double t)>;

// The continuous extension of one accepted step [t_old, t_new]: writes x(t)
// for t in [t_old, t_new]. Valid only during the call that hands it out.
using OdeDenseOutput = std::function<void(double t, OdeVector& x)>;

// What a step check (OdeOptions::step_check) makes of a step that passed the
// error test.
enum class OdeStepVerdict {
  kAccept,        // the step stands
  kRepeat,        // take the same step (same t_old and h) again
  kRetryShorter,  // take it again from t_old with half the step size
};

// Called after the error test accepts a step and before anything else sees
// it, with the step's interval and continuous extension (valid only during
// the call). The delay integrator iterates a step whose delayed arguments
// lie inside the step itself this way.
using OdeStepCheck =
    std::function<OdeStepVerdict(double t_old, double t_new, const OdeDenseOutput& dense)>;

// Called after each accepted step (before the output samples inside it and
// before the stop checks 3-5) with the step's interval and its continuous
// extension. The delay integrator (dde_integrator.h) keeps it as history.
using OdeDenseStepObserver =
    std::function<void(double t_old, double t_new, const OdeDenseOutput& dense)>;

enum class OdeStatus {
  kConverged,    // ||f(t_n, x_n)||_inf < convergence_tol after an accepted step
  kTEnd,         // reached t_end
  kFailed,       // the field threw, the state became non-finite, or the step
                 // size underflowed; OdeSummary::reason says which
  kInterrupted,  // the step observer returned true
};

// Most output samples one run may have ((t_end - t_start) / output_dt must
// stay below it). 10^6 samples is 100 times the longest run of the paper's
// cases (t_end 1000 at output_dt 0.1) and about 200 MB of trajectory.csv for
// six sites; more is a mistyped output_dt that would fill memory and disk.
inline constexpr double kMaxOutputSamples = 1e6;

// Inside one accepted step that covers many output times, on_step is polled
// after every this many samples, so that a cancel request (SIGINT) is
// honoured within a fraction of a second even there.
inline constexpr long kSamplesPerCancelPoll = 1024;

struct OdeOptions {
  double t_start = 0.0;
  double t_end = 1.0;      // > t_start
  double output_dt = 0.1;  // > 0; samples at t_start + k output_dt
  double rtol = 1e-8;      // > 0, relative tolerance of the 5(4) pair
  double atol = 1e-8;      // > 0, absolute tolerance (units of x)
  // Stop with kConverged when ||f||_inf falls below this after an accepted
  // step. 0 disables the test.
  double convergence_tol = 0.0;
  // First trial step; 0 selects it from f(t_start, x0) (Hairer-Norsett-Wanner
  // II.4 starting-step heuristic). The controller shrinks it if it is too big.
  double initial_dt = 0.0;
  // Cap the step at 0.8 of DOPRI5's stability radius over a running estimate
  // of the field's Lipschitz constant (see IntegrateDormandPrince). Without
  // it, near a stable equilibrium the accuracy controller lets the step grow
  // to the stability boundary and the solution hovers at the tolerance level
  // (|x - x*| ~ atol + rtol |x|) instead of converging, so a convergence_tol
  // below that level is never met. Off only for tests of that effect.
  bool stability_cap = true;
  // Upper bound on every step (including the landing steps on t_end and on
  // the breaking points). Infinity: no bound (the ODE default).
  double max_dt = std::numeric_limits<double>::infinity();
  // Times in (t_start, t_end), increasing, on which steps must end: the
  // derivative discontinuities of a delay equation. Empty for an ODE.
  std::vector<double> breaking_points;
  // See OdeDenseStepObserver; empty for an ODE.
  OdeDenseStepObserver on_dense_step;
  // For a field that also reads other arguments (a delay equation's delayed
  // states): their 2-norm change between t_old and t_new. The stability
  // cap's secant then divides |f_n - f_{n-1}| by the largest change of any
  // argument, not by |x_n - x_{n-1}| alone, which would credit the change
  // of f due to the delayed states to the Jacobian in x. Empty for an ODE.
  std::function<double(double t_old, double t_new)> other_argument_distance;
  // Called before each step is attempted (also before a step taken again
  // by step_check) with its start t and the first trial size dt; returns
  // the first trial size to use, at most dt (a smaller value restarts the
  // trial from t at no evaluation). The error control may shorten the trial
  // within the attempt. The delay integrator chooses there how the attempt
  // reads its delayed arguments, so that all stages of one attempt read them
  // alike, and how far its guess may reach. Empty for an ODE.
  // IntegrateDormandPrince only (OdeSliceIntegrator ignores it).
  std::function<double(double t, double dt)> on_step_start;
  // See OdeStepCheck; empty for an ODE. A step taken again restarts the
  // stepper at (t_old, x(t_old)) and costs the step's six field evaluations:
  // the derivative at t_old is handed back from the first try, not
  // evaluated again. IntegrateDormandPrince only (OdeSliceIntegrator ignores
  // it).
  OdeStepCheck step_check;
};

struct OdeSummary {
  OdeStatus status = OdeStatus::kFailed;
  std::string reason;    // empty unless kFailed
  double t_final = 0.0;  // time of the last valid state
  OdeVector x_final;     // state at t_final
  long field_evaluations = 0;
  long steps_accepted = 0;
};

// "converged", "t_end", "failed", "interrupted".
const char* ToString(OdeStatus status);

// Integrates x' = f(t, x), x(t_start) = x0, with runge_kutta_dopri5 under
// odeint's step-size controller (make_dense_output(atol, rtol, ...): the local
// error estimate of the 5(4) pair is measured against
// atol + rtol (|x_n| + h |x'_n|) componentwise, in the max-norm) and its dense
// output (the order-4 continuous extension of Dormand-Prince, built from the
// stages of the step; Hairer-Norsett-Wanner I, II.6).
//
// Step-size cap: after each accepted step the secant estimate
// L_n = |f(x_n) - f(x_{n-1})|_2 / |x_n - x_{n-1}|_2 of the Lipschitz constant
// updates L = max(L_n, 0.99 L), and the next steps satisfy h L <= 0.8 * 3.3
// (3.3: the real stability interval of DOPRI5). On non-stiff transients the
// accuracy controller is the binding limit and the cap is inactive; it binds
// only when the step is limited by stability, typically close to a stable
// equilibrium (cf. Hairer-Wanner II, Sec. IV.2, and G. Hall, "Equilibrium
// states of Runge-Kutta schemes", ACM TOMS 11 (1985)). The cap costs no
// field evaluations.
//
// Output: `on_sample` is called at t_k = t_start + k output_dt for every
// t_k <= t_final, each state obtained by dense output (calc_state) inside the
// step that contains t_k -- the step size is not limited by output_dt -- and
// once more at t_final if t_final is not on the grid. So the samples are
// t_start, t_start + output_dt, ..., t_final.
//
// Stopping rules, checked in this order after each accepted step (t_n, x_n):
//   1. x_n not finite                -> kFailed (t_final = t_{n-1});
//   2. t_n - t_{n-1} below kStepUnderflowUlps ulps of max(|t_n|, |t_end|)
//                                    -> kFailed;
//   3. convergence_tol > 0 and ||f(t_n, x_n)||_inf < convergence_tol
//                                    -> kConverged (t_final = t_n); the test
//      reuses the FSAL stage f(t_n, x_n), so it costs no evaluation;
//   4. t_n = t_end                   -> kTEnd (the last step is shortened to
//      land on t_end; the field is never evaluated beyond t_end);
//   5. on_step(t_n) returns true     -> kInterrupted (t_final = t_n);
//      on_step is also called after every kSamplesPerCancelPoll-th sample
//      inside one step, and returning true there ends the run at that sample.
// The convergence test is also applied to x0 (t_final = t_start).
// A std::invalid_argument thrown by `field` or `on_sample`, or odeint giving
// up on finding a step size, ends the run with kFailed; the reason names the
// time and the message. Samples already delivered stay delivered.
//
// Throws std::invalid_argument for invalid options (non-finite or
// non-positive tolerances or output_dt, t_end <= t_start, empty x0, more
// than kMaxOutputSamples samples).
OdeSummary IntegrateDormandPrince(const OdeField& field,
                                  const OdeVector& x0,
                                  const OdeOptions& options,
                                  const OdeSampleObserver& on_sample,
                                  const OdeStepObserver& on_step = nullptr);

// ---- by time slices: the browser playground's integrator ----

// IntegrateDormandPrince's integration advanced slice by slice by a caller
// that shows the state as it goes: the stepper and its controller state --
// the step size, the FSAL derivative f(t_n, x_n), the stability cap and its
// Lipschitz estimate -- persist from one Advance() to the next, and no step
// is shortened to land on a slice's end: the state there is the step's dense
// output (the order-4 continuous extension), and the next slice goes on from
// the step's end, not from that interpolated state. So N slices take exactly
// the steps of one Advance() to their last end time, and the field is
// evaluated six times per accepted step plus once per rejected step, with no
// restart cost per slice. Against IntegrateDormandPrince over the same
// interval the steps are the same but the last (which that function
// shortens to land on t_end), so the states agree at every output time to
// rounding except within the last step, where both are within the
// integrator's tolerance of the solution.
//
// Options used: rtol, atol, convergence_tol, stability_cap, max_dt,
// initial_dt (the first trial step after construction or Reset; 0: the
// Hairer-Norsett-Wanner heuristic, as IntegrateDormandPrince); the other
// fields are ignored. Only autonomous fields should be sliced this way: the
// field is evaluated up to one step beyond a slice's end.
class OdeSliceIntegrator {
 public:
  // Starts at (t0, x0). Throws std::invalid_argument for invalid options,
  // an empty or non-finite x0 or a non-finite t0.
  OdeSliceIntegrator(OdeField field, double t0, const OdeVector& x0, const OdeOptions& options);
  ~OdeSliceIntegrator();
  OdeSliceIntegrator(const OdeSliceIntegrator&) = delete;
  OdeSliceIntegrator& operator=(const OdeSliceIntegrator&) = delete;

  // Restarts from (t, x), an edited state: the next Advance() evaluates the
  // field there and starts from the trial step `initial_dt` (0: the
  // heuristic); the stability cap's estimate starts again. Same throws as
  // the constructor.
  void Reset(double t, const OdeVector& x, double initial_dt = 0.0);

  // Integrates from t() to t_end > t(). on_sample (may be empty) receives
  // the dense-output states at t() + k output_dt, k = 1, 2, ..., below
  // t_end, and the state at t_end last. Returns the slice's summary
  // (field_evaluations and steps_accepted count this slice only):
  //   kTEnd      t() = t_end, x() the state there;
  //   kConverged ||f(t_n, x_n)||_inf < convergence_tol after an accepted step
  //              (or at the starting state): t() = t_n, which may lie up to
  //              one step beyond t_end, as in one uninterrupted run; later
  //              calls return kConverged at once;
  //   kFailed    the field threw std::invalid_argument, the state became
  //              non-finite, or the step size underflowed: t(), x() are the
  //              last accepted step's end (no later than t_end), and the next
  //              Advance() restarts from there as after Reset.
  // Throws std::invalid_argument when t_end <= t(), t_end is not finite or
  // output_dt is not positive and finite.
  OdeSummary Advance(double t_end, double output_dt, const OdeSampleObserver& on_sample);

  double t() const;
  const OdeVector& x() const;
  // The last accepted step's size (0 before the first step).
  double step_size() const;
  // Field evaluations since construction.
  long field_evaluations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// n_steps fixed steps of size h with the Dormand-Prince 5th-order solution
// (no error control, no dense output), starting from (t0, x0); returns
// x(t0 + n_steps h). For convergence-order tests. Exceptions from `field`
// propagate.
OdeVector IntegrateDormandPrinceFixedStep(
    const OdeField& field, OdeVector x0, double t0, double h, int n_steps);

// A step shorter than this many ulps of the time scale counts as step-size
// underflow: t_n + h would no longer be distinguishable from t_n to within
// a few roundings.
inline constexpr double kStepUnderflowUlps = 16.0;

// ---- fixed horizon, no dense output: the periodic-orbit flows ----

struct OdeHorizonOptions {
  double rtol = 1e-11;  // > 0, relative tolerance of the 5(4) pair
  double atol = 1e-11;  // > 0, absolute tolerance (units of x)
  // Step attempts (accepted and rejected) allowed over the whole horizon.
  long max_steps = 200000;
};

struct OdeHorizonSummary {
  bool ok = false;
  std::string reason;  // empty when ok
  long steps = 0;      // step attempts made
};

// Called at each sample time t_k = T k / samples, k = 1..samples, with x(t_k).
using OdeHorizonObserver = std::function<void(int k, const OdeVector& x)>;

// Integrates x' = f(t, x) from t = 0 to t = T in place (x holds x(0) on
// entry and the last valid state on return) with odeint's controlled
// runge_kutta_dopri5 (make_controlled(atol, rtol): its default error checker
// and step adjuster, no stability cap), starting from the trial step T / 100.
// Steps are shortened to land exactly on every sample time t_k, where
// `on_sample` is called; no dense output, so a sample costs a step boundary.
// This is the integrator of the variational equations (periodic_orbit.h),
// whose state carries the monodromy matrix: accuracy over a known horizon,
// with no stopping rule but failure.
//
// Ends with ok = false and a reason when the step attempts exceed max_steps,
// the state becomes non-finite, a rejected step falls below
// kStepUnderflowUlps ulps of T, or `field` throws std::invalid_argument or
// std::domain_error (x outside the field's domain). Other exceptions
// propagate. Preconditions (unchecked): T > 0 finite, samples >= 1, x not
// empty, positive tolerances.
OdeHorizonSummary IntegrateDormandPrinceToHorizon(const OdeField& field,
                                                  OdeVector& x,
                                                  double T,
                                                  int samples,
                                                  const OdeHorizonOptions& options,
                                                  const OdeHorizonObserver& on_sample);

}  // namespace covgame
