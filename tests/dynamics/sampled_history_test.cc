// Tests of the sampled initial history (sampled_history.h): the C1 cubic
// Hermite interpolant with three-point slopes reproduces quadratics, has
// third order within its error bound, carries its samples as breaks, and
// refuses bad samples; a delayed run from a sampled smooth history
// converges at that order to the solution by steps.
#include "covgame/dynamics/sampled_history.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace covgame {
namespace {

// Rounding of values O(1) through the interpolant's few operations.
constexpr double kExact = 1e-13;

struct Samples {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
};

Samples Sample(double (*f)(double), const std::vector<double>& t) {
  Samples samples;
  samples.t = t;
  for (double time : t) samples.x.push_back(Eigen::VectorXd::Constant(1, f(time)));
  return samples;
}

std::vector<double> UniformTimes(double from, double to, int pieces) {
  std::vector<double> t;
  for (int k = 0; k <= pieces; ++k) t.push_back(from + (to - from) * k / pieces);
  return t;
}

double At(const DelayHistory& history, double s) {
  OdeVector x;
  history.value(s, x);
  EXPECT_EQ(x.size(), 1u);
  return x[0];
}

double Quadratic(double t) { return 3.0 * t * t - 2.0 * t + 1.0; }

TEST(SampledDelayHistory, ReproducesQuadratics) {
  // The three-point slopes are exact for a parabola, and so is cubic
  // Hermite interpolation with exact slopes; uneven spacing on purpose.
  const Samples samples = Sample(Quadratic, {-2.0, -1.7, -1.0, -0.9, -0.35, 0.0});
  const DelayHistory history = SampledDelayHistory(samples.t, samples.x, 0.0, 2.0);
  for (double s = -2.0; s <= 0.0; s += 0.01) EXPECT_NEAR(At(history, s), Quadratic(s), kExact) << s;
}

TEST(SampledDelayHistory, ThirdOrderWithinTheBound) {
  // sin: |x'''|, |x''''| <= 1, so |phi - x| <= h^3 / 12 + h^4 / 384
  // (sampled_history.h); halving h divides the error by about 8.
  // Measured for h = 0.2, 0.1, 0.05: 5.0e-4, 6.4e-5, 8.0e-6 against the
  // bounds 6.7e-4, 8.4e-5, 1.0e-5 (the end slopes, error h^2 / 3 at t = 0
  // where |x'''| = 1, make the bound nearly sharp).
  std::vector<double> errors;
  for (int pieces : {10, 20, 40}) {
    const double h = 2.0 / pieces;
    const Samples samples =
        Sample([](double t) { return std::sin(t); }, UniformTimes(-2.0, 0.0, pieces));
    const DelayHistory history = SampledDelayHistory(samples.t, samples.x, 0.0, 2.0);
    double error = 0.0;
    for (int k = 0; k <= 2000; ++k) {
      const double s = -2.0 + 2.0 * k / 2000;
      error = std::max(error, std::abs(At(history, s) - std::sin(s)));
    }
    EXPECT_LE(error, h * h * h / 12.0 + h * h * h * h / 384.0) << "h = " << h;
    errors.push_back(error);
  }
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
    const double ratio = errors[k] / errors[k + 1];
    EXPECT_GT(ratio, 6.0) << k;
    EXPECT_LT(ratio, 10.0) << k;
  }
}

TEST(SampledDelayHistory, StartsAtTheSampleAndBreaksAtTheSamples) {
  // t0 = 1 inside the samples: the run's t = 0 is the file's t = 1, the
  // start is that sample exactly, the breaks are the samples up to it, and
  // the later samples only shape the slopes.
  const Samples samples = Sample([](double t) { return std::exp(t); }, {-0.5, 0.0, 0.4, 1.0, 1.5});
  const DelayHistory history = SampledDelayHistory(samples.t, samples.x, 1.0, 1.5);
  EXPECT_EQ(At(history, 0.0), std::exp(1.0));
  EXPECT_EQ(At(history, -0.6), std::exp(0.4));
  const std::vector<double> expected = {-1.5, -1.0, -0.6, 0.0};
  ASSERT_EQ(history.breaks.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_DOUBLE_EQ(history.breaks[k], expected[k]);
  }
  // Continuous at a knot, with matching one-sided slopes (C1): differences
  // h = 1e-6 on either side of the file's t = 0.4 (the run's -0.6) agree to
  // O(h) times the jump of phi'' there.
  const double h = 1e-6;
  const double left = (At(history, -0.6) - At(history, -0.6 - h)) / h;
  const double right = (At(history, -0.6 + h) - At(history, -0.6)) / h;
  EXPECT_NEAR(left, right, 1e-4);
}

TEST(SampledDelayHistory, RefusesBadSamples) {
  const std::vector<double> t = {0.0, 0.5, 1.0};
  const std::vector<Eigen::VectorXd> x(3, Eigen::VectorXd::Ones(2));
  EXPECT_NO_THROW(SampledDelayHistory(t, x, 1.0, 1.0));
  // Does not reach back the delay, or starts after the samples.
  EXPECT_THROW(SampledDelayHistory(t, x, 1.0, 1.5), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory(t, x, 1.2, 0.1), std::invalid_argument);
  // Times not strictly increasing, not finite.
  EXPECT_THROW(SampledDelayHistory({0.0, 0.5, 0.5}, x, 0.5, 0.1), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory({0.0, 0.7, 0.5}, x, 0.5, 0.1), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory({0.0, std::nan(""), 1.0}, x, 1.0, 0.1), std::invalid_argument);
  // A NaN state value, a state of another size, a count mismatch, too few.
  std::vector<Eigen::VectorXd> bad = x;
  bad[1][1] = std::nan("");
  EXPECT_THROW(SampledDelayHistory(t, bad, 1.0, 1.0), std::invalid_argument);
  bad = x;
  bad[2] = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(SampledDelayHistory(t, bad, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory({0.0, 1.0}, x, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory({1.0}, {x[0]}, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(SampledDelayHistory(t, x, 1.0, -1.0), std::invalid_argument);
}

// x' = -x(t - 1) from phi = cos t, t <= 0, on [0, 2] (dde_integrator_test.cc
// derives it): x = 1 - sin 1 - sin(t - 1) on [0, 1], then
// 1 - sin 1 + (sin 1 - 1)(t - 1) + cos 1 - cos(t - 2).
double CosHistorySolution(double t) {
  const double x1 = 1.0 - std::sin(1.0);
  if (t <= 1.0) return x1 - std::sin(t - 1.0);
  return x1 + (std::sin(1.0) - 1.0) * (t - 1.0) + std::cos(1.0) - std::cos(t - 2.0);
}

TEST(SampledDelayHistory, DelayedRunConvergesWithinTheHistoryBound) {
  // cos sampled every h on [-1, 0]. The run's error e solves
  // e' = -e(t - 1) with e = phi - cos before 0 and e(0) = 0, so
  // |e| <= 2 max |phi - cos| on [0, 2]: the bound of ThirdOrderWithinTheBound,
  // doubled. It is not sharp: e integrates phi - cos, and the slopes' h^3
  // terms cancel in pairs (a node's slope error enters its two pieces with
  // weights of integral h^2 / 12 and -h^2 / 12), so the run's error is fourth
  // order. Measured 7.6e-6, 4.9e-7, 3.1e-8 for h = 1/8, 1/16, 1/32
  // (ratios 15.6, 15.8); the integrator's own error (tol 1e-12) is far below.
  std::vector<double> errors;
  for (int pieces : {8, 16, 32}) {
    const Samples samples =
        Sample([](double t) { return std::cos(t); }, UniformTimes(-1.0, 0.0, pieces));
    const DelayHistory history = SampledDelayHistory(samples.t, samples.x, 0.0, 1.0);
    OdeOptions options;
    options.t_end = 2.0;
    options.output_dt = 0.05;
    options.rtol = options.atol = 1e-12;
    double error = 0.0;
    const OdeSummary summary = IntegrateDelayed(
        [](double, const OdeVector&, const std::vector<OdeVector>& delayed, OdeVector& dxdt) {
          dxdt[0] = -delayed[0][0];
        },
        {1.0},
        history,
        options,
        [&](double t, const OdeVector& x) {
          error = std::max(error, std::abs(x[0] - CosHistorySolution(t)));
        });
    ASSERT_EQ(summary.status, OdeStatus::kTEnd) << summary.reason;
    const double h = 1.0 / pieces;
    EXPECT_LE(error, 2.0 * (h * h * h / 12.0 + h * h * h * h / 384.0)) << "h = " << h;
    errors.push_back(error);
  }
  for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
    const double ratio = errors[k] / errors[k + 1];
    EXPECT_GT(ratio, 12.0) << k;
    EXPECT_LT(ratio, 20.0) << k;
  }
}

}  // namespace
}  // namespace covgame
