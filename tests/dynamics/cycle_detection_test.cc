// Tests of the limit-cycle detector (cycle_detection.h): analytic oscillators with a
// known period, non-periodic trajectories that must not be reported, and the
// on-line hook in Simulate.
#include "covgame/dynamics/cycle_detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "covgame/dynamics/ode_integrator.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/io/scenario.h"

namespace covgame {
namespace {

// Tolerances.
// Period from refined crossings on samples h = 0.05 of a smooth orbit with
// period ~ 2 pi: cubic interpolation error in tau is O(h^4 |x''''| / |x'|),
// about 1e-6 here; 1e-5 leaves a margin of 10 and still rejects a crossing
// located only to the sample spacing (error up to h = 5e-2).
constexpr double kPeriodTol = 1e-5;
// Amplitude from parabola-refined sampled extrema: error O(h^3), ~1e-4.
constexpr double kAmplitudeTol = 1e-3;

struct Trajectory {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  std::vector<double> H;
};

// x(t) = (a cos(w t + phase), a sin(w t + phase)), H = x_1^2 (period 2 pi / w).
Trajectory Harmonic(double a, double w, double h, int n, double phase = 0.3) {
  Trajectory tr;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    Eigen::VectorXd x(2);
    x << a * std::cos(w * t + phase), a * std::sin(w * t + phase);
    tr.t.push_back(t);
    tr.x.push_back(x);
    tr.H.push_back(x[0] * x[0]);
  }
  return tr;
}

// Van der Pol x'' - mu (1 - x^2) x' + x = 0 sampled by the covgame integrator.
Trajectory VanDerPol(double mu, double t_end, double h) {
  const OdeField field = [mu](double, const OdeVector& x, OdeVector& dxdt) {
    dxdt[0] = x[1];
    dxdt[1] = mu * (1.0 - x[0] * x[0]) * x[1] - x[0];
  };
  OdeOptions options;
  options.t_end = t_end;
  options.output_dt = h;
  options.rtol = 1e-11;
  options.atol = 1e-11;
  Trajectory tr;
  IntegrateDormandPrince(field, OdeVector{0.5, 0.0}, options, [&](double t, const OdeVector& x) {
    tr.t.push_back(t);
    tr.x.push_back(Eigen::Vector2d(x[0], x[1]));
    tr.H.push_back(x[0]);
  });
  return tr;
}

TEST(DetectCycleTest, HarmonicOscillatorPeriodAndAmplitude) {
  const double w = 1.3;
  const Trajectory tr = Harmonic(2.0, w, 0.05, 2000);
  const auto orbit = DetectCycle(tr.t, tr.x, tr.H);
  ASSERT_TRUE(orbit.has_value());
  EXPECT_NEAR(orbit->period, 2.0 * std::numbers::pi / w, kPeriodTol);
  EXPECT_EQ(orbit->multiplicity, 1);
  EXPECT_NEAR(orbit->amplitude[0], 2.0, kAmplitudeTol);
  EXPECT_NEAR(orbit->amplitude[1], 2.0, kAmplitudeTol);
  EXPECT_NEAR(orbit->H_min, 0.0, kAmplitudeTol);
  EXPECT_NEAR(orbit->H_max, 4.0, kAmplitudeTol);
  EXPECT_LT(orbit->return_residual, 1e-6);
}

TEST(DetectCycleTest, ChosenCoordinateGivesSamePeriod) {
  const Trajectory tr = Harmonic(1.0, 0.7, 0.05, 4000);
  CycleDetectorOptions options;
  options.coordinate = 1;
  const auto orbit = DetectCycle(tr.t, tr.x, tr.H, options);
  ASSERT_TRUE(orbit.has_value());
  EXPECT_EQ(orbit->coordinate, 1);
  EXPECT_NEAR(orbit->period, 2.0 * std::numbers::pi / 0.7, kPeriodTol);
}

TEST(DetectCycleTest, VanDerPolRelaxationCycle) {
  // Reference period of the mu = 1 van der Pol cycle: T = 6.663286859323130
  // (Grasman, Asymptotic Methods for Relaxation Oscillations, Table 3.1;
  // also J. Guckenheimer's tabulated value 6.6632868593).
  const Trajectory tr = VanDerPol(1.0, 200.0, 0.05);
  const auto orbit = DetectCycle(tr.t, tr.x, tr.H);
  ASSERT_TRUE(orbit.has_value());
  EXPECT_NEAR(orbit->period, 6.663286859323130, kPeriodTol);
  // Amplitude of x on the mu = 1 cycle: 2.00861986 (same references).
  EXPECT_NEAR(orbit->amplitude[0], 2.00861986, kAmplitudeTol);
}

TEST(DetectCycleTest, PeriodTwoWaveformHasMultiplicityTwo) {
  // x_1(t) = sin t + 0.9 sin(2 t + 1) + 3 sin 3t crosses its mean three
  // times upwards per 2 pi, at different values of x_2 = cos t, so the
  // return map closes only after m > 1 crossings.
  Trajectory tr;
  for (int k = 0; k < 4000; ++k) {
    const double t = 0.02 * k;
    Eigen::VectorXd x(2);
    x << std::sin(t) + 0.9 * std::sin(2.0 * t + 1.0) + 3.0 * std::sin(3.0 * t), std::cos(t);
    tr.t.push_back(t);
    tr.x.push_back(x);
    tr.H.push_back(0.0);
  }
  const auto orbit = DetectCycle(tr.t, tr.x, tr.H);
  ASSERT_TRUE(orbit.has_value());
  EXPECT_NEAR(orbit->period, 2.0 * std::numbers::pi, kPeriodTol);
  EXPECT_GT(orbit->multiplicity, 1);
}

TEST(DetectCycleTest, DecayingOscillationIsNotACycle) {
  // Damped x = e^{-0.05 t} cos t: return points shrink by e^{-0.1 pi} ~ 27% per
  // period, far above return_tol.
  Trajectory tr;
  for (int k = 0; k < 4000; ++k) {
    const double t = 0.05 * k;
    Eigen::VectorXd x(2);
    x << std::exp(-0.05 * t) * std::cos(t) + 5.0, std::exp(-0.05 * t) * std::sin(t);
    tr.t.push_back(t);
    tr.x.push_back(x);
    tr.H.push_back(0.0);
  }
  EXPECT_FALSE(DetectCycle(tr.t, tr.x, tr.H).has_value());
}

TEST(DetectCycleTest, EquilibriumIsNotACycle) {
  Trajectory tr;
  for (int k = 0; k < 1000; ++k) {
    tr.t.push_back(0.1 * k);
    tr.x.push_back(Eigen::Vector2d(1.0, 2.0 + 1e-9 * std::sin(0.1 * k)));
    tr.H.push_back(0.0);
  }
  EXPECT_FALSE(DetectCycle(tr.t, tr.x, tr.H).has_value());
}

TEST(DetectCycleTest, RejectsBadInput) {
  std::vector<double> t = {0.0, 1.0, 0.5, 2.0};
  std::vector<Eigen::VectorXd> x(4, Eigen::VectorXd::Zero(2));
  std::vector<double> H(4, 0.0);
  EXPECT_THROW(DetectCycle(t, x, H), std::invalid_argument);
  t = {0.0, 1.0, 2.0, 3.0};
  CycleDetectorOptions options;
  options.coordinate = 2;
  EXPECT_THROW(DetectCycle(t, x, H, options), std::invalid_argument);
  H.pop_back();
  EXPECT_THROW(DetectCycle(t, x, H), std::invalid_argument);
}

TEST(CycleDetectorTest, OnlineConfirmsHarmonicAndStaysConfirmed) {
  const Trajectory tr = Harmonic(1.0, 1.0, 0.1, 3000);
  CycleDetector detector;
  int confirmed_at = -1;
  for (int k = 0; k < 3000; ++k) {
    if (detector.Add(tr.t[k], tr.x[k], tr.H[k])) {
      confirmed_at = k;
      break;
    }
  }
  ASSERT_GE(confirmed_at, 0);
  // Needs m + confirm_returns + 1 = 5 crossings, about 5 periods (~315
  // samples), plus at most kCheckInterval samples of delay.
  EXPECT_LT(confirmed_at, 63 * 5 + 63 + CycleDetector::kCheckInterval);
  ASSERT_TRUE(detector.orbit().has_value());
  EXPECT_NEAR(detector.orbit()->period, 2.0 * std::numbers::pi, kPeriodTol);
  EXPECT_TRUE(detector.Add(1e9, tr.x[0], 0.0));
}

// The game: the paper's 3v3 case. With gamma = k_p / k_s = 1 the agents and
// adversaries chase each other around the square (paper, Fig. trajectories
// (a)); with gamma = 3 the run converges to an equilibrium.
Scenario PaperScenario(const char* name) {
  return LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/" + name);
}

TEST(GameCycleTest, Gamma3RunIsNotPeriodic) {
  Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  SimulationOptions options = scenario.simulation;
  options.t_end = 150.0;
  options.detect_cycles = true;
  const SimulationResult result = Simulate(scenario.params, scenario.initial, options);
  EXPECT_NE(result.status, SimulationStatus::kPeriodic);
  EXPECT_FALSE(result.cycle.has_value());
  EXPECT_NE(result.status, SimulationStatus::kFailed) << result.reason;
}

TEST(GameCycleTest, Gamma1ChaseEvasionIsPeriodicAndTheOrbitCloses) {
  // The chase settles on a cycle of period ~80 within a few turns; the
  // detector needs m + confirm_returns + 1 = 5 crossings (t ~ 400).
  Scenario scenario = PaperScenario("paper_3v3_gamma1.toml");
  SimulationOptions options = scenario.simulation;
  options.t_end = 1200.0;
  options.detect_cycles = true;
  const SimulationResult result = Simulate(scenario.params, scenario.initial, options);
  ASSERT_EQ(result.status, SimulationStatus::kPeriodic) << result.reason;
  ASSERT_TRUE(result.cycle.has_value());
  const DetectedCycle& orbit = *result.cycle;
  EXPECT_GT(orbit.H_max, orbit.H_min);

  // Closure, independent of the detector: integrating from the section
  // point for one period returns to it, and for half a period does not.
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  const GameState on_orbit = GameState::Unflatten(orbit.section_point, M, N);
  const double size = 2.0 * orbit.amplitude.maxCoeff();
  auto flow = [&](double duration) {
    SimulationOptions flow_options = scenario.simulation;
    flow_options.t_end = duration;
    flow_options.output_dt = duration;
    flow_options.convergence_tol = 0.0;
    return Simulate(scenario.params, on_orbit, flow_options).final_state.Flatten();
  };
  // 1e-3: ten times the detector's return_tol, which bounds the scatter of
  // return points after one period.
  EXPECT_LT((flow(orbit.period) - orbit.section_point).cwiseAbs().maxCoeff() / size, 1e-3);
  EXPECT_GT((flow(0.5 * orbit.period) - orbit.section_point).cwiseAbs().maxCoeff() / size, 1e-2);
}

}  // namespace
}  // namespace covgame
