// Tests of the delay integrator (dde_integrator.h) on delay equations with
// known solutions: the scalar x' = -a x(t - 1) solved by steps, the
// observed order, tau -> 0 against the ODE, breaking points, bad delays.
#include "covgame/dynamics/dde_integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace covgame {
namespace {

struct Sample {
  double t;
  double x;
};

// x' = -a x(t - tau), x = 1 for t <= 0.
DelayedOdeField LinearDelayField(double a) {
  return [a](double, const OdeVector&, const std::vector<OdeVector>& delayed, OdeVector& dxdt) {
    dxdt[0] = -a * delayed[0][0];
  };
}

// The solution by steps for tau = 1: on [n - 1, n],
//   x(t) = sum_{k=0}^{n} (-a)^k (t - k + 1)^k / k!,
// (each step integrates the previous polynomial shifted by 1; for k >= 1 the
// term vanishes at t = k - 1, so the pieces join continuously).
double LinearDelaySolution(double a, double t) {
  if (t <= 0.0) return 1.0;
  const int n = static_cast<int>(std::ceil(t));
  double sum = 0.0;
  double factorial = 1.0;
  for (int k = 0; k <= n; ++k) {
    if (k > 0) factorial *= k;
    sum += std::pow(-a, k) * std::pow(t - k + 1.0, k) / factorial;
  }
  return sum;
}

std::vector<Sample> RunLinear(double a,
                              double tau,
                              double t_end,
                              double tol,
                              double output_dt = 0.25,
                              double max_dt = std::numeric_limits<double>::infinity()) {
  OdeOptions options;
  options.t_end = t_end;
  options.output_dt = output_dt;
  options.rtol = tol;
  options.atol = tol;
  options.max_dt = max_dt;
  std::vector<Sample> samples;
  const OdeSummary summary = IntegrateDelayed(
      LinearDelayField(a), {tau}, {1.0}, options, [&](double t, const OdeVector& x) {
        samples.push_back({t, x[0]});
      });
  EXPECT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  return samples;
}

double MaxError(double a, const std::vector<Sample>& samples) {
  double error = 0.0;
  for (const Sample& s : samples) {
    error = std::max(error, std::abs(s.x - LinearDelaySolution(a, s.t)));
  }
  return error;
}

TEST(LinearDelaySolution, SatisfiesTheEquationByDifferences) {
  // x'(t) = -a x(t - 1) by a central difference (h = 1e-5: truncation
  // ~h^2 x''' ~ 1e-10, rounding ~eps/h ~ 1e-11), away from the integers.
  const double a = 1.3;
  const double h = 1e-5;
  for (double t : {0.3, 1.7, 2.5, 4.2, 7.9}) {
    const double derivative =
        (LinearDelaySolution(a, t + h) - LinearDelaySolution(a, t - h)) / (2.0 * h);
    EXPECT_NEAR(derivative, -a * LinearDelaySolution(a, t - 1.0), 1e-8) << t;
  }
}

TEST(IntegrateDelayed, MatchesTheSolutionByStepsToTheTolerance) {
  // Error control as for the ODE: the global error stays within a small
  // multiple of the tolerance (here 1e-10 over 10 delays, where the
  // solution is O(1)): 50 tol allows for the error accumulated over ~100
  // steps, each controlled to tol.
  const double a = 1.0;
  const std::vector<Sample> samples = RunLinear(a, 1.0, 10.0, 1e-10);
  ASSERT_EQ(samples.size(), 41u);
  EXPECT_LT(MaxError(a, samples), 50 * 1e-10);
}

TEST(IntegrateDelayed, PolynomialPiecesAreExactBeforeDegreeSix) {
  // On [0, 4] the solution is a polynomial of degree <= 4 on each interval
  // between breaking points; DOPRI5 and its continuous extension (degree 5)
  // reproduce it exactly, so only rounding remains, even with loose
  // tolerances. Missing a breaking point would leave an O(h^2) error.
  const double a = 2.0;
  const std::vector<Sample> samples = RunLinear(a, 1.0, 4.0, 1e-3, 0.1);
  EXPECT_LT(MaxError(a, samples), 1e-12);
}

TEST(IntegrateDelayed, ObservedOrderOfFixedSteps) {
  // Steps bounded by h with tolerances that never reject: the largest
  // error over t in [0, 20] (pieces of degree up to 20, so truncation
  // errors are present) must fall like h^5, DOPRI5's order (the continuous
  // extension is one order lower locally, which keeps the global order 5).
  // Measured: 4.7 and 5.4 between h = 1/2, 1/4, 1/8; the steps are not
  // exactly uniform next to the breaking points, hence the band.
  const double a = 1.5;
  std::vector<double> errors;
  for (int m : {2, 4, 8}) {
    const double h = 1.0 / m;
    const std::vector<Sample> samples = RunLinear(a, 1.0, 20.0, 1e3, 0.5, h);
    errors.push_back(MaxError(a, samples));
  }
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
    const double order = std::log2(errors[k] / errors[k + 1]);
    EXPECT_GT(order, 4.5) << "h = 1/" << (4 << k) << " -> 1/" << (8 << k);
    EXPECT_LT(order, 5.8);
  }
}

TEST(IntegrateDelayed, ZeroDelayIsTheOdeRunBitForBit) {
  OdeOptions options;
  options.t_end = 5.0;
  options.output_dt = 0.5;
  std::vector<double> dde;
  std::vector<double> ode;
  IntegrateDelayed(LinearDelayField(0.7), {0.0}, {1.0}, options, [&](double, const OdeVector& x) {
    dde.push_back(x[0]);
  });
  IntegrateDormandPrince([](double, const OdeVector& x, OdeVector& dxdt) { dxdt[0] = -0.7 * x[0]; },
                         {1.0},
                         options,
                         [&](double, const OdeVector& x) { ode.push_back(x[0]); });
  ASSERT_EQ(dde.size(), ode.size());
  for (std::size_t k = 0; k < dde.size(); ++k) EXPECT_EQ(dde[k], ode[k]);
}

TEST(IntegrateDelayed, SmallDelaysConvergeToTheOdeAtFirstOrder) {
  // x' = -x(t - tau): x(t; tau) = e^{-t} (1 + c(t) tau + O(tau^2)), so the
  // difference to e^{-t} at t = 3 shrinks by 10 per decade of tau.
  std::vector<double> differences;
  for (double tau : {1e-2, 1e-3}) {
    const std::vector<Sample> samples = RunLinear(1.0, tau, 3.0, 1e-12, 3.0);
    differences.push_back(std::abs(samples.back().x - std::exp(-3.0)));
  }
  const double ratio = differences[0] / differences[1];
  EXPECT_GT(ratio, 9.0);
  EXPECT_LT(ratio, 11.0);
}

// x'(t) = B x(t - tau) in the plane with B = M e^{M tau}, M = [[alpha,
// -omega], [omega, alpha]] (B commutes with M): from the history
// x(t) = e^{M t} (1, 0) for t <= 0 the solution is that same spiral,
// x(t) = e^{alpha t} (cos omega t, sin omega t), for all t.
struct DelayedSpiral {
  double alpha = -0.1;
  double omega = 2.0;
  double tau = 0.01;

  OdeVector Exact(double t) const {
    return {std::exp(alpha * t) * std::cos(omega * t), std::exp(alpha * t) * std::sin(omega * t)};
  }
  DelayedOdeField Field() const {
    // B = e^{alpha tau} [[alpha c - omega s, -(alpha s + omega c)],
    //                    [alpha s + omega c, alpha c - omega s]],
    // c = cos omega tau, s = sin omega tau.
    const double c = std::cos(omega * tau);
    const double s = std::sin(omega * tau);
    const double g = std::exp(alpha * tau);
    const double b11 = g * (alpha * c - omega * s);
    const double b21 = g * (alpha * s + omega * c);
    return [b11, b21](
               double, const OdeVector&, const std::vector<OdeVector>& delayed, OdeVector& dxdt) {
      const OdeVector& y = delayed[0];
      dxdt[0] = b11 * y[0] - b21 * y[1];
      dxdt[1] = b21 * y[0] + b11 * y[1];
    };
  }
  DelayHistory History() const {
    DelayHistory history;
    history.value = [*this](double t, OdeVector& x) { x = Exact(t); };
    return history;
  }
};

// The run of a spiral test on t in [0, 10] at tol 1e-10 from its exact
// history, with the largest error against its exact solution at the
// output samples.
template <typename Spiral>
OdeSummary RunSpiral(const Spiral& spiral, const OdeOptions& options, double& error) {
  error = 0.0;
  return IntegrateDelayed(
      spiral.Field(), {spiral.tau}, spiral.History(), options, [&](double t, const OdeVector& x) {
        const OdeVector exact = spiral.Exact(t);
        error = std::max({error, std::abs(x[0] - exact[0]), std::abs(x[1] - exact[1])});
      });
}

OdeOptions SpiralOptions() {
  OdeOptions options;
  options.t_end = 10.0;
  options.output_dt = 0.05;
  options.rtol = options.atol = 1e-10;
  return options;
}

TEST(IntegrateDelayed, DelayFarBelowTheStepIsIteratedToTheTolerance) {
  // tau = 0.01 while the smooth spiral allows steps of ~0.1-0.3 at tol
  // 1e-10: almost every stage reads x inside its own step (overlap), so the
  // step is iterated to its fixed point. Error control as for the ODE: the
  // global error stays within 50 tol over the run (as for the solution by
  // steps above: ~100 steps, each controlled to tol, on an O(1) solution
  // that decays). A single pass from the predictor (the last step's
  // polynomial continued) is off by far more than the tolerance.
  const DelayedSpiral spiral;
  const OdeOptions options = SpiralOptions();
  double error = 0.0;
  const OdeSummary summary = RunSpiral(spiral, options, error);
  ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  EXPECT_LT(error, 50 * 1e-10);
  // Steps of at most tau would be t_end / tau = 1000; the overlapping steps
  // are about five times longer (measured: 191 steps).
  EXPECT_LT(summary.steps_accepted, options.t_end / spiral.tau / 4);
}

// x'(t) = a x(t) + B x(t - tau) in the plane, with a real and B = (mu - a)
// e^{mu tau} as a rotation-scaling matrix (mu = alpha + i omega): the spiral
// x(t) = e^{alpha t} (cos omega t, sin omega t) solves it (mu e^{mu t} =
// a e^{mu t} + (mu - a) e^{mu tau} e^{mu (t - tau)}), from that history. With
// a = -5 the field depends on x(t) as strongly as on x(t - tau).
struct CoupledDelayedSpiral {
  double alpha = -0.1;
  double omega = 2.0;
  double a = -5.0;
  double tau = 1e-3;

  OdeVector Exact(double t) const {
    return {std::exp(alpha * t) * std::cos(omega * t), std::exp(alpha * t) * std::sin(omega * t)};
  }
  // (mu - a) e^{mu tau} as (real, imaginary).
  std::pair<double, double> B() const {
    const double g = std::exp(alpha * tau);
    const double c = g * std::cos(omega * tau);
    const double s = g * std::sin(omega * tau);
    const double re = alpha - a;
    return {re * c - omega * s, re * s + omega * c};
  }
  DelayedOdeField Field() const {
    const double br = B().first;
    const double bi = B().second;
    const double a_ = a;
    return [a_, br, bi](
               double, const OdeVector& x, const std::vector<OdeVector>& delayed, OdeVector& dxdt) {
      const OdeVector& y = delayed[0];
      dxdt[0] = a_ * x[0] + br * y[0] - bi * y[1];
      dxdt[1] = a_ * x[1] + bi * y[0] + br * y[1];
    };
  }
  DelayHistory History() const {
    DelayHistory history;
    history.value = [*this](double t, OdeVector& x) { x = Exact(t); };
    return history;
  }
};

TEST(IntegrateDelayed, TinyDelayTakesTheStepsOfTheOde) {
  // With tau = 1e-3 against steps of ~0.1, every stage of a step reads its
  // delayed argument inside the step. The shifted form (dde_integrator.cc)
  // makes such a step DOPRI5 on an ODE, so it takes about the steps of the
  // undelayed x' = (a + B) x, whose solution is as smooth. Reading the
  // delayed values from the step's extension alone (the mixed form) took
  // 2.4 times the ODE's steps on the paper's game at tau = 1e-4.
  const CoupledDelayedSpiral spiral;
  const OdeOptions options = SpiralOptions();
  double error = 0.0;
  const OdeSummary dde = RunSpiral(spiral, options, error);
  ASSERT_EQ(dde.status, OdeStatus::kTEnd) << dde.reason;
  // Error control as for the ODE (see the test above).
  EXPECT_LT(error, 50 * 1e-10);
  const double br = spiral.B().first;
  const double bi = spiral.B().second;
  const double a = spiral.a;
  const OdeField ode_field = [a, br, bi](double, const OdeVector& x, OdeVector& dxdt) {
    dxdt[0] = (a + br) * x[0] - bi * x[1];
    dxdt[1] = bi * x[0] + (a + br) * x[1];
  };
  const OdeSummary ode = IntegrateDormandPrince(
      ode_field, spiral.Exact(0.0), options, [](double, const OdeVector&) {});
  ASSERT_EQ(ode.status, OdeStatus::kTEnd) << ode.reason;
  EXPECT_LT(dde.steps_accepted, 1.25 * ode.steps_accepted)
      << "ODE steps " << ode.steps_accepted << ", delayed " << dde.steps_accepted;
}

TEST(DelayBreakingPoints, SumsOfDelaysUpToTheOrder) {
  const std::vector<double> points = DelayBreakingPoints({1.0, 1.5, 0.0}, 0.0, 4.2, 3);
  // 1, 1.5, 2, 2.5, 3 (1+1+1 and 1.5+1.5), 3.5 (1+1+1.5), 4 (1+1.5+1.5);
  // 4.5 is past t_end.
  const std::vector<double> expected = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0};
  ASSERT_EQ(points.size(), expected.size());
  for (std::size_t k = 0; k < points.size(); ++k) EXPECT_DOUBLE_EQ(points[k], expected[k]);
  EXPECT_TRUE(DelayBreakingPoints({0.0}, 0.0, 10.0).empty());
}

TEST(IntegrateDelayed, RejectsBadDelays) {
  OdeOptions options;
  const auto observer = [](double, const OdeVector&) {};
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {-1.0}, {1.0}, options, observer),
               std::invalid_argument);
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {std::nan("")}, {1.0}, options, observer),
               std::invalid_argument);
  // A delay below 1e-7 of the run (kMaxDelaySteps), most likely a typo.
  options.t_end = 100.0;
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {1e-6}, {1.0}, options, observer),
               std::invalid_argument);
}

// ---- a given initial history ----

// x' = -x(t - 1) from the history phi for t <= 0, sampled on [0, t_end].
std::vector<Sample> RunFromHistory(const DelayHistory& history,
                                   double t_end,
                                   double tol,
                                   double output_dt = 0.25,
                                   double max_dt = std::numeric_limits<double>::infinity(),
                                   std::vector<double>* step_ends = nullptr) {
  OdeOptions options;
  options.t_end = t_end;
  options.output_dt = output_dt;
  options.rtol = tol;
  options.atol = tol;
  options.max_dt = max_dt;
  if (step_ends != nullptr) {
    options.on_dense_step = [step_ends](double, double t_new, const OdeDenseOutput&) {
      step_ends->push_back(t_new);
    };
  }
  std::vector<Sample> samples;
  const OdeSummary summary = IntegrateDelayed(
      LinearDelayField(1.0), {1.0}, history, options, [&](double t, const OdeVector& x) {
        samples.push_back({t, x[0]});
      });
  EXPECT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
  return samples;
}

DelayHistory ScalarHistory(double (*phi)(double), std::vector<double> breaks = {}) {
  DelayHistory history;
  history.value = [phi](double t, OdeVector& x) { x.assign(1, phi(t)); };
  history.breaks = std::move(breaks);
  return history;
}

// The solutions by steps of x' = -x(t - 1) on [0, 2] (x(t) = phi(t), t <= 0):
//  phi = t:       x = t - t^2 / 2 on [0, 1] (x' = 1 - t);
//                 x = 1/2 - (t - 1)^2 / 2 + (t - 1)^3 / 6 on [1, 2].
//  phi = cos t:   x = 1 - sin 1 - sin(t - 1) on [0, 1] (x' = -cos(t - 1));
//                 x = 1 - sin 1 + (sin 1 - 1)(t - 1) + cos 1 - cos(t - 2) on [1, 2].
double IdentityHistorySolution(double t) {
  if (t <= 0.0) return t;
  if (t <= 1.0) return t - 0.5 * t * t;
  const double u = t - 1.0;
  return 0.5 - 0.5 * u * u + u * u * u / 6.0;
}
double CosHistorySolution(double t) {
  if (t <= 0.0) return std::cos(t);
  const double x1 = 1.0 - std::sin(1.0);
  if (t <= 1.0) return x1 - std::sin(t - 1.0);
  return x1 + (std::sin(1.0) - 1.0) * (t - 1.0) + std::cos(1.0) - std::cos(t - 2.0);
}

double MaxHistoryError(double (*exact)(double), const std::vector<Sample>& samples) {
  double error = 0.0;
  for (const Sample& s : samples) error = std::max(error, std::abs(s.x - exact(s.t)));
  return error;
}

TEST(HistorySolutions, SatisfyTheEquationByDifferences) {
  // Central differences (h = 1e-5: truncation ~1e-10, rounding ~1e-11)
  // away from the breaking points 0, 1, 2.
  const double h = 1e-5;
  for (double t : {0.3, 0.8, 1.2, 1.9}) {
    EXPECT_NEAR((IdentityHistorySolution(t + h) - IdentityHistorySolution(t - h)) / (2.0 * h),
                -IdentityHistorySolution(t - 1.0),
                1e-8)
        << t;
    EXPECT_NEAR((CosHistorySolution(t + h) - CosHistorySolution(t - h)) / (2.0 * h),
                -CosHistorySolution(t - 1.0),
                1e-8)
        << t;
  }
  // Continuous at the joins.
  EXPECT_NEAR(CosHistorySolution(1.0 + 1e-12), CosHistorySolution(1.0), 1e-11);
  EXPECT_NEAR(IdentityHistorySolution(1.0 + 1e-12), IdentityHistorySolution(1.0), 1e-11);
}

TEST(IntegrateDelayed, LinearHistoryGivesPolynomialPiecesExactly) {
  // phi = t: the solution is a polynomial of degree <= 3 between the
  // breaking points 0, 1, 2, which DOPRI5 reproduces up to rounding even at
  // a loose tolerance; reading the constant x0 instead of phi, or missing
  // the point 1, leaves an error of order one or h^2.
  const std::vector<Sample> samples =
      RunFromHistory(ScalarHistory([](double t) { return t; }), 2.0, 1e-3, 0.1);
  ASSERT_EQ(samples.size(), 21u);
  EXPECT_LT(MaxHistoryError(IdentityHistorySolution, samples), 1e-13);
}

TEST(IntegrateDelayed, SmoothHistoryMatchesTheSolutionToTheTolerance) {
  // phi = cos t on [0, 2]: 20 steps or so at tol 1e-10; the global error
  // stays within a small multiple of the tolerance, as for the constant
  // history (MatchesTheSolutionByStepsToTheTolerance).
  const double tol = 1e-10;
  const std::vector<Sample> samples =
      RunFromHistory(ScalarHistory([](double t) { return std::cos(t); }), 2.0, tol, 0.1);
  EXPECT_LT(MaxHistoryError(CosHistorySolution, samples), 50 * tol);
}

TEST(IntegrateDelayed, SmoothHistoryObservedOrderOfFixedSteps) {
  // Steps bounded by h with tolerances that never reject, phi = cos t:
  // the error on [0, 2] falls at least like h^5 (measured: 6.8e-5, 5.0e-7,
  // 7.0e-9 for h = 1, 1/2, 1/4, orders 7.1 and 6.2: still above the
  // asymptotic 5, the leading error term of this smooth solution being
  // small). At h = 1/8 the error (1.1e-9) no longer follows the order: the
  // steps are cut unevenly around the breaking points, so the comparison
  // stops at 1/4.
  std::vector<double> errors;
  for (int m : {1, 2, 4}) {
    const std::vector<Sample> samples = RunFromHistory(
        ScalarHistory([](double t) { return std::cos(t); }), 2.0, 1e3, 0.25, 1.0 / m);
    errors.push_back(MaxHistoryError(CosHistorySolution, samples));
  }
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
    const double order = std::log2(errors[k] / errors[k + 1]);
    EXPECT_GT(order, 4.5) << "h = 1/" << (1 << k) << " -> 1/" << (2 << k);
    EXPECT_LT(order, 8.0);
  }
}

// phi = |t + 1/2|, a kink at b = -1/2.
double KinkedHistory(double t) { return std::abs(t + 0.5); }
// By steps: x(0) = 1/2; on [0, 1/2] x' = t - 1/2, on [1/2, 1] x' = 1/2 - t.
double KinkedHistorySolution(double t) {
  if (t <= 0.0) return KinkedHistory(t);
  if (t <= 0.5) return 0.5 - 0.5 * t + 0.5 * t * t;
  return 0.375 + 0.5 * (t - 0.5) - 0.5 * (t * t - 0.25);
}

TEST(DelayBreakingPoints, HistoryBreaksShiftedBySumsOfDelays) {
  // Sources t_start = 0 and b = -0.5: 1, 2 and 0.5, 1.5, 2.5 (order 3,
  // t_end 3); b = -10 cannot reach past t_start (-10 + 3 < 0).
  const std::vector<double> points = DelayBreakingPoints({1.0}, 0.0, 3.0, 3, {-0.5, -10.0});
  const std::vector<double> expected = {0.5, 1.0, 1.5, 2.0, 2.5};
  ASSERT_EQ(points.size(), expected.size());
  for (std::size_t k = 0; k < points.size(); ++k) EXPECT_DOUBLE_EQ(points[k], expected[k]);
  // No history breaks: the constant history's points, exactly.
  EXPECT_EQ(DelayBreakingPoints({1.0, 1.5}, 0.0, 9.0, 5, {}),
            DelayBreakingPoints({1.0, 1.5}, 0.0, 9.0));
  EXPECT_THROW(DelayBreakingPoints({1.0}, 0.0, 3.0, 3, {0.5}), std::invalid_argument);
  EXPECT_THROW(DelayBreakingPoints({1.0}, 0.0, 3.0, 3, {std::nan("")}), std::invalid_argument);
}

TEST(IntegrateDelayed, KinkedHistoryBreakIsAStepEnd) {
  // x'' jumps at b + tau = 0.5: a step ends there, and the pieces (degree
  // 2) are then exact at a loose tolerance. Without the break the step
  // across 0.5 carries an O(h^2) error.
  std::vector<double> step_ends;
  const std::vector<Sample> samples =
      RunFromHistory(ScalarHistory(KinkedHistory, {-0.5}), 1.0, 1e-3, 0.05, 0.3, &step_ends);
  EXPECT_NE(std::find(step_ends.begin(), step_ends.end(), 0.5), step_ends.end());
  EXPECT_LT(MaxHistoryError(KinkedHistorySolution, samples), 1e-13);
  // Without the break the integrator steps across it (step ends near 0.5
  // only by chance) and the error is far above rounding.
  const std::vector<Sample> unbroken =
      RunFromHistory(ScalarHistory(KinkedHistory), 1.0, 1e-3, 0.05, 0.3);
  EXPECT_GT(MaxHistoryError(KinkedHistorySolution, unbroken), 1e-9);
}

TEST(IntegrateDelayed, ConstantHistoryIsTheDefaultBitForBit) {
  // The history x0 with no breaks takes the same steps with the same
  // values as the constant initial history.
  OdeOptions options;
  options.t_end = 6.0;
  options.output_dt = 0.25;
  options.rtol = options.atol = 1e-7;
  std::vector<double> given;
  std::vector<double> constant;
  DelayHistory history;
  history.value = [](double, OdeVector& x) { x.assign(1, 1.0); };
  const OdeSummary a = IntegrateDelayed(
      LinearDelayField(1.3), {1.0}, history, options, [&](double, const OdeVector& x) {
        given.push_back(x[0]);
      });
  const OdeSummary b = IntegrateDelayed(
      LinearDelayField(1.3), {1.0}, {1.0}, options, [&](double, const OdeVector& x) {
        constant.push_back(x[0]);
      });
  EXPECT_EQ(a.steps_accepted, b.steps_accepted);
  EXPECT_EQ(a.field_evaluations, b.field_evaluations);
  ASSERT_EQ(given.size(), constant.size());
  for (std::size_t k = 0; k < given.size(); ++k) EXPECT_EQ(given[k], constant[k]) << k;
}

TEST(IntegrateDelayed, RejectsBadHistories) {
  OdeOptions options;
  const auto observer = [](double, const OdeVector&) {};
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {1.0}, DelayHistory{}, options, observer),
               std::invalid_argument);
  DelayHistory empty;
  empty.value = [](double, OdeVector& x) { x.clear(); };
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {1.0}, empty, options, observer),
               std::invalid_argument);
  DelayHistory late = ScalarHistory([](double t) { return t; }, {1.0});
  EXPECT_THROW(IntegrateDelayed(LinearDelayField(1.0), {1.0}, late, options, observer),
               std::invalid_argument);
}

}  // namespace
}  // namespace covgame
