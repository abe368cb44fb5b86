// Tests of the time integrator (ode_integrator.h) on ODEs with known
// solutions: order, tolerance scaling, dense output, stopping rules.
#include "covgame/dynamics/ode_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace covgame {
namespace {

// Rounding-level agreement: a few hundred ulps of O(1)-O(10) numbers after
// tens of steps, far below any truncation error of the tests below.
constexpr double kRoundoff = 1e-13;

// ---------------------------------------------------------------------------
// Helpers

struct Sample {
  double t;
  OdeVector x;
};

OdeSampleObserver Recorder(std::vector<Sample>* samples) {
  return [samples](double t, const OdeVector& x) { samples->push_back({t, x}); };
}

// x' = p(t) for a polynomial p with the given coefficients (p(t) =
// sum c_k t^k); the exact solution is x(t) = x0 + sum c_k t^{k+1} / (k + 1).
OdeField PolynomialField(std::vector<double> coefficients) {
  return [coefficients](double t, const OdeVector&, OdeVector& dxdt) {
    double value = 0.0;
    for (std::size_t k = coefficients.size(); k-- > 0;) {
      value = value * t + coefficients[k];
    }
    dxdt[0] = value;
  };
}

double PolynomialPrimitive(const std::vector<double>& coefficients, double x0, double t) {
  double value = x0;
  double power = t;
  for (std::size_t k = 0; k < coefficients.size(); ++k) {
    value += coefficients[k] * power / static_cast<double>(k + 1);
    power *= t;
  }
  return value;
}

// x' = -x, x(0) = 1: x(t) = exp(-t).
void Decay(double, const OdeVector& x, OdeVector& dxdt) { dxdt[0] = -x[0]; }

// x' = [[0, 1], [-1, 0]] x, x(0) = (1, 0): x(t) = (cos t, -sin t).
void Rotation(double, const OdeVector& x, OdeVector& dxdt) {
  dxdt[0] = x[1];
  dxdt[1] = -x[0];
}

OdeOptions Options(double t_end, double output_dt, double tol) {
  OdeOptions options;
  options.t_end = t_end;
  options.output_dt = output_dt;
  options.rtol = tol;
  options.atol = tol;
  return options;
}

// ---------------------------------------------------------------------------
// Order

// A method of order 5 integrates x' = p(t), deg p <= 4, exactly (its weights
// are a quadrature rule of order 5). Checked with fixed steps of an
// awkward size so that exactness, not luck with the grid, is tested.
TEST(DormandPrinceOrder, FixedStepExactOnDegreeFourPolynomial) {
  const std::vector<double> p = {0.5, -1.0, 0.75, 2.0, -0.6};  // degree 4
  const double h = 0.37;
  const int n_steps = 7;
  const OdeVector x = IntegrateDormandPrinceFixedStep(PolynomialField(p), {1.0}, 0.0, h, n_steps);
  const double exact = PolynomialPrimitive(p, 1.0, n_steps * h);
  EXPECT_NEAR(x[0], exact, kRoundoff * std::abs(exact));
}

// ... and not on degree 5: the test above could fail.
TEST(DormandPrinceOrder, FixedStepNotExactOnDegreeFivePolynomial) {
  const std::vector<double> p = {0.0, 0.0, 0.0, 0.0, 0.0, 1.0};  // t^5
  const OdeVector x = IntegrateDormandPrinceFixedStep(PolynomialField(p), {0.0}, 0.0, 0.5, 4);
  const double exact = PolynomialPrimitive(p, 0.0, 2.0);
  EXPECT_GT(std::abs(x[0] - exact), 1e3 * kRoundoff * std::abs(exact));
}

// The adaptive driver inherits the exactness at step ends: with a loose
// tolerance the controller takes big steps, and the final value is still
// exact.
TEST(DormandPrinceOrder, AdaptiveExactOnDegreeFourPolynomialAtStepEnds) {
  const std::vector<double> p = {0.5, -1.0, 0.75, 2.0, -0.6};
  std::vector<Sample> samples;
  const OdeSummary summary = IntegrateDormandPrince(
      PolynomialField(p), {1.0}, Options(3.0, 0.5, 1e-3), Recorder(&samples));
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  EXPECT_DOUBLE_EQ(summary.t_final, 3.0);
  const double exact = PolynomialPrimitive(p, 1.0, 3.0);
  EXPECT_NEAR(summary.x_final[0], exact, kRoundoff * std::abs(exact));
}

// Global error of fixed-step DOPRI5 on x' = -x over [0, 2] is C h^5 + O(h^6):
// halving h divides it by 2^5 = 32. The observed ratios must lie within
// [kRatioLow, kRatioHigh] = 32 * [0.8, 1.25], which a fourth- (ratio 16) or
// sixth-order (ratio 64) method would miss. h = 1/8 .. 1/32 is in the
// asymptotic range (coarser steps show ratios ~40 from the O(h^6) term) and
// keeps the error (~3e-9 .. 2e-12) far above rounding (~1e-15).
TEST(DormandPrinceOrder, FixedStepErrorShrinksAtFifthOrder) {
  constexpr double kRatioLow = 0.8 * 32.0;
  constexpr double kRatioHigh = 1.25 * 32.0;
  const double t_end = 2.0;
  std::vector<double> errors;
  for (int n_steps : {16, 32, 64}) {
    const OdeVector x =
        IntegrateDormandPrinceFixedStep(Decay, {1.0}, 0.0, t_end / n_steps, n_steps);
    errors.push_back(std::abs(x[0] - std::exp(-t_end)));
  }
  for (std::size_t k = 1; k < errors.size(); ++k) {
    const double ratio = errors[k - 1] / errors[k];
    EXPECT_GT(ratio, kRatioLow) << "halving #" << k;
    EXPECT_LT(ratio, kRatioHigh) << "halving #" << k;
  }
}

// Tolerance proportionality: the adaptive global error tracks the tolerance.
// Going from tol = 1e-6 to 1e-9 (factor 1000) must cut the error by at least
// kMinGain = 100; a controller that ignored the tolerance would not. Both
// errors must also be below kErrorPerTol times their tolerance (the global
// error of a well-conditioned decaying problem stays of the order of the
// local tolerance).
TEST(DormandPrinceOrder, AdaptiveErrorScalesWithTolerance) {
  constexpr double kMinGain = 100.0;
  constexpr double kErrorPerTol = 10.0;
  const double t_end = 5.0;
  auto error_at = [&](double tol) {
    const OdeSummary summary =
        IntegrateDormandPrince(Decay, {1.0}, Options(t_end, 1.0, tol), nullptr);
    EXPECT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
    return std::abs(summary.x_final[0] - std::exp(-t_end));
  };
  const double loose = error_at(1e-6);
  const double tight = error_at(1e-9);
  EXPECT_LT(loose, kErrorPerTol * 1e-6);
  EXPECT_LT(tight, kErrorPerTol * 1e-9);
  EXPECT_GT(loose / tight, kMinGain) << "loose " << loose << " tight " << tight;
}

// ---------------------------------------------------------------------------
// Dense output

// Samples at every grid time t_k = k output_dt, the last at t_end; each
// interpolated state within kDenseErrorPerTol * tol of exp(-t). The output
// grid (0.1) is much finer than the steps the controller takes at tol = 1e-8
// (~0.2-0.5), so most samples are genuinely interpolated.
TEST(DormandPrinceDenseOutput, DecayMatchesExactSolutionOffGrid) {
  constexpr double kTol = 1e-8;
  constexpr double kDenseErrorPerTol = 10.0;
  std::vector<Sample> samples;
  const OdeSummary summary =
      IntegrateDormandPrince(Decay, {1.0}, Options(3.0, 0.1, kTol), Recorder(&samples));
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  ASSERT_EQ(samples.size(), 31u);
  EXPECT_LT(summary.steps_accepted, 30) << "steps limited to output_dt?";
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR(samples[k].t, 0.1 * static_cast<double>(k), kRoundoff);
    EXPECT_NEAR(samples[k].x[0], std::exp(-samples[k].t), kDenseErrorPerTol * kTol)
        << "t = " << samples[k].t;
  }
  EXPECT_EQ(samples.back().t, 3.0);
}

TEST(DormandPrinceDenseOutput, RotationMatchesExactSolutionOffGrid) {
  constexpr double kTol = 1e-9;
  // The rotation does not damp errors (they accumulate over the ~100 steps
  // of the period); the tolerance-proportional controller keeps the global
  // error at a few times tol all the same.
  constexpr double kDenseErrorPerTol = 10.0;
  std::vector<Sample> samples;
  const double t_end = 2.0 * M_PI;  // off the 0.25 grid: a closing sample
  const OdeSummary summary =
      IntegrateDormandPrince(Rotation, {1.0, 0.0}, Options(t_end, 0.25, kTol), Recorder(&samples));
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  ASSERT_EQ(samples.size(), 27u);  // 0, 0.25, ..., 6.25, then 2 pi
  EXPECT_EQ(samples[26].t, t_end);
  EXPECT_NEAR(samples[25].t, 6.25, kRoundoff);
  for (const Sample& sample : samples) {
    EXPECT_NEAR(sample.x[0], std::cos(sample.t), kDenseErrorPerTol * kTol) << "t = " << sample.t;
    EXPECT_NEAR(sample.x[1], -std::sin(sample.t), kDenseErrorPerTol * kTol) << "t = " << sample.t;
  }
}

// The interpolant of DOPRI5 has order 4: on x' = cubic it is exact between
// step ends too, regardless of tolerance.
TEST(DormandPrinceDenseOutput, ExactOnCubicQuadratureBetweenSteps) {
  const std::vector<double> p = {1.0, -2.0, 0.5, 0.3};  // degree 3
  std::vector<Sample> samples;
  const OdeSummary summary = IntegrateDormandPrince(
      PolynomialField(p), {2.0}, Options(4.0, 0.1, 1e-2), Recorder(&samples));
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  ASSERT_EQ(samples.size(), 41u);
  for (const Sample& sample : samples) {
    const double exact = PolynomialPrimitive(p, 2.0, sample.t);
    EXPECT_NEAR(sample.x[0], exact, kRoundoff * (1.0 + std::abs(exact))) << "t = " << sample.t;
  }
}

// ---------------------------------------------------------------------------
// Status values

// x' = A x with A stable (eigenvalues -1, -2): ||f||_inf = ||A x|| decays like
// e^{-t}; from |x0| ~ 1 it falls below 1e-6 at t ~ ln(1e6) ~ 14 < t_end.
void StableLinear(double, const OdeVector& x, OdeVector& dxdt) {
  dxdt[0] = -x[0] + 0.5 * x[1];
  dxdt[1] = -2.0 * x[1];
}

TEST(DormandPrinceStatus, ConvergesOnStableLinearSystem) {
  constexpr double kConvergenceTol = 1e-6;
  OdeOptions options = Options(100.0, 1.0, 1e-10);
  options.convergence_tol = kConvergenceTol;
  std::vector<Sample> samples;
  long steps_seen = 0;
  const OdeSummary summary =
      IntegrateDormandPrince(StableLinear, {1.0, 1.0}, options, Recorder(&samples), [&](double) {
        return ++steps_seen, false;
      });
  ASSERT_EQ(summary.status, OdeStatus::kConverged) << summary.reason;
  EXPECT_TRUE(summary.reason.empty());
  EXPECT_GT(summary.t_final, 10.0);
  EXPECT_LT(summary.t_final, 20.0);
  OdeVector f(2);
  StableLinear(0.0, summary.x_final, f);
  EXPECT_LT(std::max(std::abs(f[0]), std::abs(f[1])), kConvergenceTol);
  // Closing sample at t_final, off the grid; grid samples before it.
  EXPECT_EQ(samples.back().t, summary.t_final);
  EXPECT_EQ(samples.back().x, summary.x_final);
  EXPECT_NEAR(samples[samples.size() - 2].t, std::floor(summary.t_final), kRoundoff);
  // Counters: the step observer saw every accepted step but the converging
  // one; DOPRI5 costs 6 new evaluations per attempted step (FSAL).
  EXPECT_EQ(steps_seen + 1, summary.steps_accepted);
  EXPECT_GE(summary.field_evaluations, 6 * summary.steps_accepted);
}

TEST(DormandPrinceStatus, StopsAtTEnd) {
  OdeOptions options = Options(1.25, 0.5, 1e-8);
  options.convergence_tol = 1e-12;  // not reached by t = 1.25
  std::vector<Sample> samples;
  const OdeSummary summary =
      IntegrateDormandPrince(StableLinear, {1.0, 1.0}, options, Recorder(&samples));
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  EXPECT_EQ(summary.t_final, 1.25);
  ASSERT_EQ(samples.size(), 4u);  // 0, 0.5, 1.0, 1.25
  EXPECT_EQ(samples[3].t, 1.25);
  EXPECT_EQ(samples[3].x, summary.x_final);
}

TEST(DormandPrinceStatus, FieldNeverEvaluatedBeyondTEnd) {
  const double t_end = 1.7;
  double t_max = 0.0;
  const OdeField field = [&](double t, const OdeVector& x, OdeVector& dxdt) {
    t_max = std::max(t_max, t);
    Decay(t, x, dxdt);
  };
  const OdeSummary summary =
      IntegrateDormandPrince(field, {1.0}, Options(t_end, 0.5, 1e-6), nullptr);
  ASSERT_EQ(summary.status, OdeStatus::kTEnd);
  EXPECT_LE(t_max, t_end);
}

TEST(DormandPrinceStatus, InterruptedByStepObserverKeepsSamples) {
  std::vector<Sample> samples;
  int steps = 0;
  const OdeSummary summary = IntegrateDormandPrince(
      Rotation, {1.0, 0.0}, Options(100.0, 0.1, 1e-8), Recorder(&samples), [&](double) {
        return ++steps == 5;
      });
  ASSERT_EQ(summary.status, OdeStatus::kInterrupted);
  EXPECT_EQ(summary.steps_accepted, 5);
  EXPECT_GT(summary.t_final, 0.0);
  EXPECT_LT(summary.t_final, 100.0);
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples.front().t, 0.0);
  EXPECT_EQ(samples.back().t, summary.t_final);
  EXPECT_EQ(samples.back().x, summary.x_final);
}

// x' = 1 on the "domain" x < 1.5: the field throws once the state passes it,
// as the game does when an agent leaves Omega.
TEST(DormandPrinceStatus, FailsWhenFieldThrows) {
  const OdeField field = [](double, const OdeVector& x, OdeVector& dxdt) {
    if (x[0] > 1.5) throw std::invalid_argument("x left the domain");
    dxdt[0] = 1.0;
  };
  std::vector<Sample> samples;
  OdeSummary summary;
  ASSERT_NO_THROW(summary = IntegrateDormandPrince(
                      field, {0.0}, Options(10.0, 0.25, 1e-8), Recorder(&samples)));
  ASSERT_EQ(summary.status, OdeStatus::kFailed);
  EXPECT_NE(summary.reason.find("x left the domain"), std::string::npos) << summary.reason;
  EXPECT_NE(summary.reason.find("t = "), std::string::npos) << summary.reason;
  EXPECT_LE(summary.x_final[0], 1.5);
  EXPECT_LT(summary.t_final, 1.5 + kRoundoff);
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples.back().t, summary.t_final);
}

TEST(DormandPrinceStatus, FailsAtStartWhenInitialStateIsOutside) {
  const OdeField field = [](double, const OdeVector&, OdeVector&) {
    throw std::invalid_argument("outside");
  };
  std::vector<Sample> samples;
  const OdeSummary summary =
      IntegrateDormandPrince(field, {0.0}, Options(1.0, 0.1, 1e-8), Recorder(&samples));
  EXPECT_EQ(summary.status, OdeStatus::kFailed);
  EXPECT_NE(summary.reason.find("outside"), std::string::npos);
  EXPECT_EQ(summary.t_final, 0.0);
  EXPECT_TRUE(samples.empty());
}

// x' = x^2, x(0) = 1 blows up at t = 1: the controller shrinks the step
// without bound and the run must end as kFailed (non-finite state, step-size
// underflow or odeint giving up), never by throwing or hanging.
TEST(DormandPrinceStatus, FailsOnFiniteTimeBlowUp) {
  const OdeField field = [](double, const OdeVector& x, OdeVector& dxdt) { dxdt[0] = x[0] * x[0]; };
  const OdeSummary summary = IntegrateDormandPrince(field, {1.0}, Options(2.0, 0.1, 1e-8), nullptr);
  ASSERT_EQ(summary.status, OdeStatus::kFailed);
  EXPECT_FALSE(summary.reason.empty());
  // The numerical solution's blow-up time differs from the exact t = 1 by an
  // amount of the order of the tolerance (1e-8); allow 100 times that.
  constexpr double kBlowUpTimeSlack = 1e-6;
  EXPECT_LT(summary.t_final, 1.0 + kBlowUpTimeSlack);
  EXPECT_GT(summary.t_final, 1.0 - kBlowUpTimeSlack);
  EXPECT_TRUE(std::isfinite(summary.x_final[0]));
}

TEST(DormandPrinceStatus, FailsOnNonFiniteField) {
  const OdeField field = [](double t, const OdeVector&, OdeVector& dxdt) {
    dxdt[0] = t < 0.5 ? 1.0 : std::nan("");
  };
  const OdeSummary summary = IntegrateDormandPrince(field, {0.0}, Options(1.0, 0.1, 1e-8), nullptr);
  ASSERT_EQ(summary.status, OdeStatus::kFailed);
  EXPECT_NE(summary.reason.find("non-finite"), std::string::npos) << summary.reason;
  EXPECT_TRUE(std::isfinite(summary.x_final[0]));
}

TEST(DormandPrinceStatus, RejectsInvalidOptions) {
  EXPECT_THROW(IntegrateDormandPrince(Decay, {1.0}, Options(0.0, 0.1, 1e-8), nullptr),
               std::invalid_argument);
  EXPECT_THROW(IntegrateDormandPrince(Decay, {1.0}, Options(1.0, 0.0, 1e-8), nullptr),
               std::invalid_argument);
  EXPECT_THROW(IntegrateDormandPrince(Decay, {1.0}, Options(1.0, 0.1, -1.0), nullptr),
               std::invalid_argument);
  EXPECT_THROW(IntegrateDormandPrince(Decay, {}, Options(1.0, 0.1, 1e-8), nullptr),
               std::invalid_argument);
}

TEST(DormandPrinceStatus, ToStringNamesEveryStatus) {
  EXPECT_STREQ(ToString(OdeStatus::kConverged), "converged");
  EXPECT_STREQ(ToString(OdeStatus::kTEnd), "t_end");
  EXPECT_STREQ(ToString(OdeStatus::kFailed), "failed");
  EXPECT_STREQ(ToString(OdeStatus::kInterrupted), "interrupted");
}

// ---------------------------------------------------------------------------
// Output limits

TEST(DormandPrinceOutput, RejectsMoreThanTheMaximumNumberOfSamples) {
  const OdeOptions options = Options(1.0, 1.0 / kMaxOutputSamples, 1e-8);
  try {
    IntegrateDormandPrince(Decay, {1.0}, options, nullptr);
    FAIL() << "accepted output_dt giving more than kMaxOutputSamples samples";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("output_dt"), std::string::npos) << error.what();
  }
  // 1e-300 was an endless loop holding gigabytes.
  EXPECT_THROW(IntegrateDormandPrince(Decay, {1.0}, Options(1.0, 1e-300, 1e-8), nullptr),
               std::invalid_argument);
  // Just below the limit is accepted.
  std::vector<Sample> samples;
  IntegrateDormandPrince(PolynomialField({0.0}),
                         {1.0},
                         Options(1.0, 2.0 / kMaxOutputSamples, 1e-8),
                         Recorder(&samples));
  EXPECT_EQ(samples.size(), static_cast<std::size_t>(kMaxOutputSamples / 2) + 1);
}

TEST(DormandPrinceOutput, CancelIsHonouredInsideAStepWithManySamples) {
  // x' = 0 from a first step of the whole interval: all 250001 samples
  // fall inside one step. A cancel request must end the run within
  // kSamplesPerCancelPoll samples, not after the step.
  std::vector<Sample> samples;
  long polls = 0;
  OdeOptions options = Options(1.0, 4e-6, 1e-8);
  options.initial_dt = 1.0;  // exact for x' = 0, so accepted
  const OdeSummary summary = IntegrateDormandPrince(
      PolynomialField({0.0}), {1.0}, options, Recorder(&samples), [&polls](double) {
        ++polls;
        return true;
      });
  EXPECT_EQ(summary.status, OdeStatus::kInterrupted);
  EXPECT_EQ(polls, 1);
  EXPECT_EQ(samples.size(), static_cast<std::size_t>(kSamplesPerCancelPoll) + 1);
  EXPECT_EQ(summary.t_final, samples.back().t);
}

// A field that is NaN at the start fails the run: NaN < convergence_tol is
// false, and so must be the run's claim to have converged.
TEST(DormandPrinceOutput, NaNFieldIsNeverConverged) {
  OdeOptions options = Options(1.0, 0.5, 1e-8);
  options.convergence_tol = 1e-9;
  const OdeField nan_field = [](double, const OdeVector&, OdeVector& dxdt) {
    dxdt[0] = std::numeric_limits<double>::quiet_NaN();
  };
  const OdeSummary summary = IntegrateDormandPrince(nan_field, {1.0}, options, nullptr);
  EXPECT_EQ(summary.status, OdeStatus::kFailed);
  EXPECT_NE(summary.reason.find("not finite"), std::string::npos) << summary.reason;
}

// ---- the step check (the delay integrator's overlap iteration) ----

// x' = -x + sin t on [0, 5]: the steps, samples and evaluations of a plain run.
struct CheckedRun {
  std::vector<double> samples;
  std::vector<double> step_ends;
  OdeSummary summary;
};

CheckedRun RunWithCheck(const OdeStepCheck& check) {
  OdeOptions options;
  options.t_end = 5.0;
  options.output_dt = 0.25;
  options.rtol = options.atol = 1e-9;
  options.step_check = check;
  CheckedRun run;
  options.on_dense_step = [&run](double, double t_new, const OdeDenseOutput&) {
    run.step_ends.push_back(t_new);
  };
  const OdeField field = [](double t, const OdeVector& x, OdeVector& dxdt) {
    dxdt[0] = -x[0] + std::sin(t);
  };
  run.summary = IntegrateDormandPrince(
      field, {1.0}, options, [&run](double, const OdeVector& x) { run.samples.push_back(x[0]); });
  EXPECT_EQ(run.summary.status, OdeStatus::kTEnd) << run.summary.reason;
  return run;
}

TEST(DormandPrinceStepCheck, RepeatedStepsAreTheSameStepsAtSixEvaluationsEach) {
  const CheckedRun plain = RunWithCheck(nullptr);
  // Every step is taken twice. The field does not change between the
  // passes, so the repeat is the same step up to rounding: its size is
  // t_new - t_old, which may differ from the stepper's own h in the last
  // bit. The error estimate, a difference of O(1) stage sums of size ~1e-9
  // here, turns such a rounding into a relative change of up to ~1e-7 in
  // it and of ~2e-8 in the next step size (h ~ err^{-1/5}), which adds up
  // over the run's steps; the states, whose error changes only at fifth
  // order in h, agree to 1e-14 (a few hundred roundings). Each repeat costs
  // the six stages only: the derivative at the step's start is reused.
  long repeats = 0;
  bool repeated = false;
  const CheckedRun twice = RunWithCheck([&](double, double, const OdeDenseOutput&) {
    repeated = !repeated;
    if (repeated) ++repeats;
    return repeated ? OdeStepVerdict::kRepeat : OdeStepVerdict::kAccept;
  });
  EXPECT_EQ(twice.summary.steps_accepted, plain.summary.steps_accepted);
  EXPECT_EQ(repeats, plain.summary.steps_accepted);
  EXPECT_EQ(twice.summary.field_evaluations, plain.summary.field_evaluations + 6 * repeats);
  ASSERT_EQ(twice.step_ends.size(), plain.step_ends.size());
  ASSERT_EQ(twice.samples.size(), plain.samples.size());
  for (std::size_t k = 0; k < plain.samples.size(); ++k) {
    EXPECT_NEAR(twice.samples[k], plain.samples[k], 1e-14) << k;
  }
}

TEST(DormandPrinceStepCheck, RetryShorterHalvesTheStep) {
  // The first step is refused once: it is taken again with half its size.
  std::vector<double> checked;
  const CheckedRun run = RunWithCheck([&](double t_old, double t_new, const OdeDenseOutput&) {
    checked.push_back(t_new - t_old);
    return checked.size() == 1 ? OdeStepVerdict::kRetryShorter : OdeStepVerdict::kAccept;
  });
  ASSERT_GE(checked.size(), 2u);
  EXPECT_DOUBLE_EQ(checked[1], 0.5 * checked[0]);
  EXPECT_DOUBLE_EQ(run.step_ends.front(), checked[1]);
}

}  // namespace
}  // namespace covgame
