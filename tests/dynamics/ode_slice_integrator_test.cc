// Tests of OdeSliceIntegrator (ode_integrator.h): N time slices take the
// steps of one uninterrupted run, with no restart cost; accuracy against
// known solutions; convergence, failure, restart and bad arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "covgame/dynamics/ode_integrator.h"

namespace covgame {
namespace {

// Rounding-level agreement: the same steps evaluated in a different order of
// operations (a slice's end time vs a grid time), a few hundred ulps of the
// O(1) states below.
constexpr double kRoundoff = 1e-13;

// Van der Pol, mu = 2: x'' - mu (1 - x^2) x' + x = 0 as a first-order system.
// Nonlinear, with fast and slow phases, so the step size varies a lot.
void VanDerPol(double, const OdeVector& x, OdeVector& dxdt) {
  constexpr double kMu = 2.0;
  dxdt[0] = x[1];
  dxdt[1] = kMu * (1.0 - x[0] * x[0]) * x[1] - x[0];
}

// x' = [[0, 1], [-1, 0]] x: x(t) = R(-t) x(0).
void Rotation(double, const OdeVector& x, OdeVector& dxdt) {
  dxdt[0] = x[1];
  dxdt[1] = -x[0];
}

OdeOptions Tolerances(double tol) {
  OdeOptions options;
  options.rtol = tol;
  options.atol = tol;
  return options;
}

double MaxDifference(const OdeVector& a, const OdeVector& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(OdeSliceIntegrator, SlicesTakeTheStepsOfOneRun) {
  const OdeOptions options = Tolerances(1e-9);
  const OdeVector x0{2.0, 0.0};
  constexpr int kSlices = 160;
  constexpr double kSlice = 0.125;  // binary: slice ends and grid times coincide exactly
  constexpr double kT = kSlices * kSlice;

  // 160 slices.
  OdeSliceIntegrator sliced(VanDerPol, 0.0, x0, options);
  std::vector<OdeVector> ends;
  long sliced_steps = 0;
  for (int k = 1; k <= kSlices; ++k) {
    const OdeSummary s = sliced.Advance(k * kSlice, kSlice, nullptr);
    ASSERT_EQ(s.status, OdeStatus::kTEnd) << s.reason;
    EXPECT_EQ(s.t_final, k * kSlice);
    sliced_steps += s.steps_accepted;
    ends.push_back(s.x_final);
  }

  // One slice over [0, T], sampled every kSlice.
  OdeSliceIntegrator whole(VanDerPol, 0.0, x0, options);
  std::vector<OdeVector> samples;
  const OdeSummary one =
      whole.Advance(kT, kSlice, [&](double, const OdeVector& x) { samples.push_back(x); });
  ASSERT_EQ(one.status, OdeStatus::kTEnd);
  ASSERT_EQ(samples.size(), ends.size());
  double largest = 0.0;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    largest = std::max(largest, MaxDifference(ends[k], samples[k]));
  }
  EXPECT_LE(largest, kRoundoff);
  // The same steps: the same number of accepted steps and field evaluations.
  EXPECT_EQ(sliced_steps, one.steps_accepted);
  EXPECT_EQ(sliced.field_evaluations(), whole.field_evaluations());

  // IntegrateDormandPrince over [0, T]: the same steps but the last, which
  // it shortens to land on T. Before that step the samples agree to
  // rounding (measured: bitwise); at T the landed step and the dense output
  // of the longer one each carry a local error below the tolerance 1e-9
  // (measured difference 5.5e-12); 1e-8 allows ten tolerances.
  std::vector<std::pair<double, OdeVector>> reference;
  OdeOptions run = options;
  run.t_end = kT;
  run.output_dt = kSlice;
  const OdeSummary direct = IntegrateDormandPrince(
      VanDerPol, x0, run, [&](double t, const OdeVector& x) { reference.emplace_back(t, x); });
  ASSERT_EQ(direct.status, OdeStatus::kTEnd);
  ASSERT_EQ(reference.size(), ends.size() + 1);  // and t = 0
  const double last_step = sliced.step_size();
  double before_last = 0.0;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    const auto& [t, x] = reference[k + 1];
    if (t < kT - 2.0 * last_step) before_last = std::max(before_last, MaxDifference(ends[k], x));
  }
  EXPECT_LE(before_last, kRoundoff);
  EXPECT_LE(MaxDifference(ends.back(), direct.x_final), 1e-8);

  // Restarting at every slice, as an integrator without persistent state
  // must (a starting evaluation, then a derivative evaluation and a landing
  // step per slice), costs more evaluations for the same interval.
  long restarted = 0;
  OdeVector x = x0;
  double h = 0.0;
  for (int k = 1; k <= kSlices; ++k) {
    OdeOptions slice = options;
    slice.t_start = (k - 1) * kSlice;
    slice.t_end = k * kSlice;
    slice.output_dt = kSlice;
    slice.initial_dt = h;
    std::vector<double> steps;
    double last_t = slice.t_start;
    const OdeSummary s = IntegrateDormandPrince(VanDerPol, x, slice, nullptr, [&](double t) {
      steps.push_back(t - last_t);
      last_t = t;
      return false;
    });
    ASSERT_EQ(s.status, OdeStatus::kTEnd);
    restarted += s.field_evaluations;
    h = steps.size() >= 2 ? steps[steps.size() - 2] : steps.back();
    x = s.x_final;
  }
  EXPECT_GE(restarted, sliced.field_evaluations() + 2 * (kSlices - 1))
      << "restarted " << restarted << ", persistent " << sliced.field_evaluations();
  std::printf("field evaluations over %d slices of %g: persistent %ld, restarted %ld\n",
              kSlices,
              kSlice,
              sliced.field_evaluations(),
              restarted);
}

TEST(OdeSliceIntegrator, SlicesFollowTheSolution) {
  // Rotation over t in [0, 30] in 100 slices of 0.3 (not binary), samples
  // every 0.1: every sample and slice end within 1e-8 of R(-t) x0. The
  // global error of DOPRI5 at tolerance 1e-10 grows about linearly with the
  // ~5 periods (measured 1.0e-9 up to t = 30); 1e-8 leaves a factor 10 and
  // is far below the error of a slice that went on from a wrong state.
  OdeSliceIntegrator integrator(Rotation, 0.0, {1.0, 0.0}, Tolerances(1e-10));
  double largest = 0.0;
  const auto check = [&](double t, const OdeVector& x) {
    largest = std::max(largest, MaxDifference(x, {std::cos(t), -std::sin(t)}));
  };
  int samples = 0;
  for (int k = 1; k <= 100; ++k) {
    const OdeSummary s = integrator.Advance(0.3 * k, 0.1, [&](double t, const OdeVector& x) {
      check(t, x);
      ++samples;
    });
    ASSERT_EQ(s.status, OdeStatus::kTEnd);
    EXPECT_EQ(integrator.t(), 0.3 * k);
    check(integrator.t(), integrator.x());
  }
  EXPECT_GE(samples, 300);  // 2 grid times and the end per slice, at least
  EXPECT_LE(largest, 1e-8);

  // An edit: restart at t = 30 from (0, 2); the solution is R(-(t - 30)) (0, 2)
  // (measured error at t = 33: 1.3e-10; 2e-9 is 20 tolerances of |x| = 2).
  integrator.Reset(30.0, {0.0, 2.0}, integrator.step_size());
  const OdeSummary s = integrator.Advance(33.0, 1.0, nullptr);
  ASSERT_EQ(s.status, OdeStatus::kTEnd);
  EXPECT_LE(MaxDifference(integrator.x(), {2.0 * std::sin(3.0), 2.0 * std::cos(3.0)}), 2e-9);
}

TEST(OdeSliceIntegrator, ConvergesWhereOneRunDoes) {
  // x' = -x stops once |x| < 1e-3; sliced, at the same step as one run.
  const OdeField decay = [](double, const OdeVector& x, OdeVector& dxdt) { dxdt[0] = -x[0]; };
  OdeOptions options = Tolerances(1e-9);
  options.convergence_tol = 1e-3;
  OdeOptions run = options;
  run.t_end = 100.0;
  run.output_dt = 0.25;
  const OdeSummary direct = IntegrateDormandPrince(decay, {1.0}, run, nullptr);
  ASSERT_EQ(direct.status, OdeStatus::kConverged);
  OdeSliceIntegrator sliced(decay, 0.0, {1.0}, options);
  OdeSummary s;
  for (int k = 1; k <= 400; ++k) {
    s = sliced.Advance(0.25 * k, 0.25, nullptr);
    if (s.status != OdeStatus::kTEnd) break;
  }
  ASSERT_EQ(s.status, OdeStatus::kConverged);
  EXPECT_LE(std::abs(s.t_final - direct.t_final), kRoundoff * direct.t_final);
  EXPECT_LT(std::abs(s.x_final[0]), 1e-3);
  const long evaluations = sliced.field_evaluations();
  const OdeSummary again = sliced.Advance(sliced.t() + 1.0, 0.5, nullptr);
  EXPECT_EQ(again.status, OdeStatus::kConverged);
  EXPECT_EQ(sliced.field_evaluations(), evaluations);
}

TEST(OdeSliceIntegrator, FailureEndsAtTheLastValidStepAndRestarts) {
  // x' = 1, x(0) = 0; the field is undefined for x > 2.2.
  const OdeField bounded = [](double, const OdeVector& x, OdeVector& dxdt) {
    if (x[0] > 2.2) throw std::invalid_argument("outside");
    dxdt[0] = 1.0;
  };
  OdeSliceIntegrator integrator(bounded, 0.0, {0.0}, Tolerances(1e-9));
  OdeSummary s;
  for (int k = 1; k <= 10; ++k) {
    s = integrator.Advance(0.5 * k, 0.5, nullptr);
    if (s.status != OdeStatus::kTEnd) break;
  }
  ASSERT_EQ(s.status, OdeStatus::kFailed);
  EXPECT_NE(s.reason.find("outside"), std::string::npos) << s.reason;
  EXPECT_LE(integrator.t(), 2.2);
  EXPECT_LE(std::abs(integrator.x()[0] - integrator.t()), kRoundoff);
  // Reset to an edited state: the next slice starts there.
  integrator.Reset(integrator.t(), {0.0});
  const double t = integrator.t();
  s = integrator.Advance(t + 1.0, 0.5, nullptr);
  EXPECT_EQ(s.status, OdeStatus::kTEnd);
  EXPECT_LE(std::abs(integrator.x()[0] - 1.0), 1e-12);
}

TEST(OdeSliceIntegrator, RejectsBadArguments) {
  OdeSliceIntegrator integrator(Rotation, 1.0, {1.0, 0.0}, Tolerances(1e-9));
  EXPECT_THROW(integrator.Advance(1.0, 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(integrator.Advance(0.5, 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(integrator.Advance(2.0, 0.0, nullptr), std::invalid_argument);
  EXPECT_THROW(integrator.Advance(std::nan(""), 0.1, nullptr), std::invalid_argument);
  EXPECT_THROW(integrator.Reset(0.0, {}), std::invalid_argument);
  EXPECT_THROW(integrator.Reset(0.0, {std::nan(""), 0.0}), std::invalid_argument);
  EXPECT_THROW(OdeSliceIntegrator(Rotation, 0.0, {}, Tolerances(1e-9)), std::invalid_argument);
  EXPECT_THROW(OdeSliceIntegrator(Rotation, 0.0, {1.0, 0.0}, Tolerances(-1.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace covgame
