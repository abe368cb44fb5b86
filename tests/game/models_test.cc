// The game with per-agent and per-adversary gains and with speed limits
// (GameParameters::agent_gain_weight, ..., agent_max_speed, ...): the field,
// its analytic Jacobian against finite differences, the Lyapunov
// decomposition and ratio, the integrator's step control across the kink of
// the saturation, and the static importance density (docs/derivations.md,
// "Per-member gains", "Speed limits", "Static importance density").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "covgame/analysis/finite_difference.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"
#include "game/importance.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using testing::PaperState;

using covgame::testing::CompareMatrices;
using covgame::testing::Mode;

constexpr double kSide = 150.0;

// Tolerances, each with its reason.
// kJacobianVsFd: as in derivatives_test.cc: Richardson-extrapolated central
//   differences with step 1e-3 of the shortest length scale are accurate to
//   ~1e-11 of the matrix scale for a smooth field; a missing gain factor or
//   saturation term changes whole rows by O(1), far above 1e-6.
constexpr double kJacobianVsFd = 1e-6;
// kFdFloor: entries below this fraction of the matrix scale are FD noise.
constexpr double kFdFloor = 1e-9;
// kRounding: a product k w b formed in another order differs by a few ulps.
constexpr double kRounding = 1e-15;

ConvexPolygon Square() { return ConvexPolygon({{0, 0}, {kSide, 0}, {kSide, kSide}, {0, kSide}}); }

GameParameters PaperParams(double k_p = 1.0, double k_s = 1.0) {
  return GameParameters{Square(), k_p, k_s, {20.0, 20.0, 20.0}};
}

// A 5-vs-3 state with agents well apart (FD steps never straddle a change
// of the partition's topology).
GameState FiveVersusThree() {
  GameState st;
  st.p = {Vec2(30, 30), Vec2(110, 40), Vec2(70, 80), Vec2(25, 120), Vec2(120, 125)};
  st.s = {Vec2(60, 50), Vec2(100, 100), Vec2(40, 95)};
  return st;
}

GameParameters WeightedParams() {
  GameParameters params{Square(), 1.7, 0.6, {25.0, 18.0, 40.0}};
  params.agent_gain_weight = {1.0, 0.3, 2.5, 0.8, 4.0};
  params.adversary_gain_weight = {0.5, 2.0, 1.25};
  return params;
}

double Payoff(const GameParameters& params, const Eigen::VectorXd& x, int M, int N) {
  return EvaluateGame(params, GameState::Unflatten(x, M, N)).H;
}

// Five-point central difference of g at 0: error O(h^4 g^(5)) + O(eps |g| / h).
template <typename G>
double Derivative5(const G& g, double h) {
  return (-g(2 * h) + 8 * g(h) - 8 * g(-h) + g(-2 * h)) / (12 * h);
}

// FD Jacobian of the field with absolute step 1e-3 of the smallest sigma
// (the relative step of FiniteDifferenceJacobian is scaled by max(1, |x|)).
Eigen::MatrixXd FdJacobian(const GameParameters& params, const GameState& st) {
  const double sigma_min = *std::min_element(params.sigma.begin(), params.sigma.end());
  return FiniteDifferenceJacobian(
      [&](const Eigen::VectorXd& x) {
        return GameField(params, GameState::Unflatten(x, st.M(), st.N()));
      },
      st.Flatten(),
      1e-3 * sigma_min / kSide);
}

TEST(PerMemberGains, EachVelocityHasItsOwnGain) {
  const GameState st = FiveVersusThree();
  const GameParameters weighted = WeightedParams();
  GameParameters plain = weighted;
  plain.agent_gain_weight.clear();
  plain.adversary_gain_weight.clear();
  const GameEvaluation ew = EvaluateGame(weighted, st);
  const GameEvaluation ep = EvaluateGame(plain, st);
  EXPECT_EQ(ew.H, ep.H);  // the payoff does not depend on the gains
  for (int i = 0; i < st.M(); ++i) {
    const Vec2 expected = weighted.agent_gain_weight[i] * ep.velocity_p[i];
    EXPECT_LE((ew.velocity_p[i] - expected).norm(), kRounding * 4 * expected.norm()) << i;
    EXPECT_DOUBLE_EQ(weighted.AgentGain(i), weighted.k_p * weighted.agent_gain_weight[i]);
  }
  for (int j = 0; j < st.N(); ++j) {
    const Vec2 expected = weighted.adversary_gain_weight[j] * ep.velocity_s[j];
    EXPECT_LE((ew.velocity_s[j] - expected).norm(), kRounding * 4 * expected.norm()) << j;
  }
  // Weights of 1 are the unweighted game, bit for bit.
  GameParameters ones = plain;
  ones.agent_gain_weight.assign(st.M(), 1.0);
  ones.adversary_gain_weight.assign(st.N(), 1.0);
  EXPECT_EQ(GameField(ones, st), GameField(plain, st));
  EXPECT_EQ(EvaluateGame(ones, st).lyapunov_ratio, ep.lyapunov_ratio);
  EXPECT_EQ(FieldJacobian(ones, st), FieldJacobian(plain, st));
}

TEST(PerMemberGains, FieldJacobianMatchesFiniteDifferences) {
  const GameState st = FiveVersusThree();
  const GameParameters params = WeightedParams();
  const Eigen::MatrixXd analytic = FieldJacobian(params, st);
  const Eigen::MatrixXd fd = FdJacobian(params, st);
  EXPECT_TRUE(CompareMatrices(
      analytic, fd, kJacobianVsFd, Mode::kRelative, kFdFloor * fd.cwiseAbs().maxCoeff()));
}

// dH/dt along the field is the sum of the two parts, and with k_p / k_s set
// to lyapunov_ratio (the weights kept) it vanishes: the generalised ratio
// sum_j w^s_j W_j |c^s_j - s_j|^2 / sigma_j^2 / (2 sum_i w^p_i m_i |b_i|^2).
TEST(PerMemberGains, LyapunovPartsAndRatio) {
  const GameState st = FiveVersusThree();
  const Eigen::VectorXd x = st.Flatten();
  GameParameters params = WeightedParams();
  const GameEvaluation ev = EvaluateGame(params, st);
  const Eigen::VectorXd f = GameField(params, st);
  const double h = 0.2 / f.norm();  // moves the state by 0.2 length units
  const double fd =
      Derivative5([&](double t) { return Payoff(params, x + t * f, st.M(), st.N()); }, h);
  const double scale = std::abs(ev.dHdt_agents) + std::abs(ev.dHdt_adversaries);
  EXPECT_NEAR(ev.dHdt_agents + ev.dHdt_adversaries, fd, testing::kFiniteDifference * scale);

  const double ratio = ev.lyapunov_ratio;
  ASSERT_GT(ratio, 0.0);
  params.k_p = ratio * params.k_s;
  const GameEvaluation at_ratio = EvaluateGame(params, st);
  EXPECT_NEAR(at_ratio.lyapunov_ratio, ratio, 1e-14 * ratio);  // independent of k_p
  const Eigen::VectorXd f0 = GameField(params, st);
  const double fd0 = Derivative5(
      [&](double t) { return Payoff(params, x + t * f0, st.M(), st.N()); }, 0.2 / f0.norm());
  EXPECT_LT(std::abs(fd0), testing::kFiniteDifference * std::abs(at_ratio.dHdt_adversaries));
  // The unweighted ratio would not zero it: the weights matter.
  GameParameters plain = params;
  plain.agent_gain_weight.clear();
  plain.adversary_gain_weight.clear();
  EXPECT_GT(std::abs(EvaluateGame(plain, st).lyapunov_ratio - ratio), 0.1 * ratio);
}

TEST(PerMemberGains, BadWeightsAreRejected) {
  const GameState st = FiveVersusThree();
  GameParameters params = WeightedParams();
  params.agent_gain_weight.pop_back();
  EXPECT_THROW(EvaluateGame(params, st), std::invalid_argument);
  params = WeightedParams();
  params.adversary_gain_weight[1] = 0.0;
  EXPECT_THROW(EvaluateGame(params, st), std::invalid_argument);
  params = WeightedParams();
  params.agent_gain_weight[0] = std::nan("");
  EXPECT_THROW(EvaluateGame(params, st), std::invalid_argument);
  params = WeightedParams();
  params.agent_gain_weight[0] = 1e300;
  EXPECT_THROW(EvaluateGame(params, st), std::invalid_argument);
}

// The median speed of the unsaturated velocities, so that a limit there
// saturates about half of them.
double MedianSpeed(const Points& velocities) {
  std::vector<double> speeds;
  for (const Vec2& u : velocities) speeds.push_back(u.norm());
  std::sort(speeds.begin(), speeds.end());
  return speeds[speeds.size() / 2];
}

TEST(SpeedLimit, SaturatesEachVelocityToTheLimit) {
  const GameState st = FiveVersusThree();
  const GameParameters free = WeightedParams();
  const GameEvaluation ef = EvaluateGame(free, st);
  GameParameters limited = free;
  limited.agent_max_speed = MedianSpeed(ef.velocity_p);
  limited.adversary_max_speed = MedianSpeed(ef.velocity_s);
  const GameEvaluation el = EvaluateGame(limited, st);
  int saturated = 0;
  for (int i = 0; i < st.M(); ++i) {
    const Vec2& u = ef.velocity_p[i];
    const Vec2& v = el.velocity_p[i];
    if (u.norm() > limited.agent_max_speed) {
      ++saturated;
      EXPECT_NEAR(v.norm(), limited.agent_max_speed, kRounding * 4 * limited.agent_max_speed);
      EXPECT_NEAR(v.dot(u) / (v.norm() * u.norm()), 1.0, kRounding * 4);  // same direction
    } else {
      EXPECT_EQ(v, u);
    }
  }
  EXPECT_GT(saturated, 0);
  EXPECT_LT(saturated, st.M());
  // The payoff and the gradients do not depend on the limit.
  EXPECT_EQ(el.H, ef.H);
  // An unlimited game (+inf) is the plain game bit for bit.
  EXPECT_FALSE(free.HasSpeedLimit());
  EXPECT_TRUE(limited.HasSpeedLimit());
  // Continuity: the saturation is the identity on the limit sphere.
  const Vec2 u(3.0, 4.0);
  EXPECT_EQ(SaturateVelocity(u, 5.0), u);
  EXPECT_LE((SaturateVelocity(u * (1 + 1e-12), 5.0) - u).norm(), 1e-11 * 5.0);
  GameParameters bad = free;
  bad.agent_max_speed = 0.0;
  EXPECT_THROW(EvaluateGame(bad, st), std::invalid_argument);
  bad.agent_max_speed = std::nan("");
  EXPECT_THROW(EvaluateGame(bad, st), std::invalid_argument);
}

// Away from the kink (every speed at least 5 % from the limit, so the FD
// stencil, which moves velocities by far less, stays on one side) the
// analytic Jacobian is the chain rule through the saturation.
TEST(SpeedLimit, FieldJacobianMatchesFiniteDifferences) {
  const GameState st = FiveVersusThree();
  const GameParameters free = WeightedParams();
  const GameEvaluation ef = EvaluateGame(free, st);
  GameParameters limited = free;
  limited.agent_max_speed = MedianSpeed(ef.velocity_p);
  limited.adversary_max_speed = MedianSpeed(ef.velocity_s);
  // Move each limit off any speed it coincides with (the median itself).
  auto clear_of = [](double limit, const Points& velocities) {
    for (int pass = 0; pass < 20; ++pass) {
      bool near = false;
      for (const Vec2& u : velocities) near = near || std::abs(u.norm() / limit - 1.0) < 0.05;
      if (!near) return limit;
      limit *= 1.07;
    }
    return limit;
  };
  limited.agent_max_speed = clear_of(limited.agent_max_speed, ef.velocity_p);
  limited.adversary_max_speed = clear_of(limited.adversary_max_speed, ef.velocity_s);
  int active = 0;
  for (const Vec2& u : ef.velocity_p) active += u.norm() > limited.agent_max_speed ? 1 : 0;
  for (const Vec2& u : ef.velocity_s) active += u.norm() > limited.adversary_max_speed ? 1 : 0;
  ASSERT_GT(active, 1);
  const Eigen::MatrixXd analytic = FieldJacobian(limited, st);
  const Eigen::MatrixXd fd = FdJacobian(limited, st);
  EXPECT_TRUE(CompareMatrices(
      analytic, fd, kJacobianVsFd, Mode::kRelative, kFdFloor * fd.cwiseAbs().maxCoeff()));
  // and it differs from the unlimited one in the saturated rows.
  EXPECT_GT((analytic - FieldJacobian(free, st)).cwiseAbs().maxCoeff(),
            0.01 * fd.cwiseAbs().maxCoeff());

  // dH/dt along the saturated field is the sum of its two parts.
  const Eigen::VectorXd x = st.Flatten();
  const Eigen::VectorXd f = GameField(limited, st);
  const GameEvaluation el = EvaluateGame(limited, st);
  const double fdH = Derivative5(
      [&](double t) { return Payoff(limited, x + t * f, st.M(), st.N()); }, 0.2 / f.norm());
  const double scale = std::abs(el.dHdt_agents) + std::abs(el.dHdt_adversaries);
  EXPECT_NEAR(el.dHdt_agents + el.dHdt_adversaries, fdH, testing::kFiniteDifference * scale);
  EXPECT_GT(std::abs(el.dHdt_agents - ef.dHdt_agents), 1e-3 * std::abs(ef.dHdt_agents));
}

double MinSpeed(const Points& velocities) {
  double speed = std::numeric_limits<double>::infinity();
  for (const Vec2& u : velocities) speed = std::min(speed, u.norm());
  return speed;
}

// Step control across the kink. The saturated field is Lipschitz but its
// derivative jumps where |u| crosses u_max, so a Dormand-Prince step that
// straddles the crossing has a local error of low order; the embedded error
// estimate sees it and shrinks the step there, and the run stays accurate to
// its tolerance. Here the agents start faster than the limit and slow down
// below it on their way to their centroids (every agent crosses the kink);
// the end state at rtol = atol = 1e-7 agrees with a reference at 1e-11 to
// a few hundred times the tolerance (global error grows by the
// contraction/expansion of the flow over the run, here a factor < 1e3).
TEST(SpeedLimit, StepControlAcrossTheKink) {
  GameParameters params = PaperParams(3.0, 1.0);
  const GameState st = PaperState();
  const GameEvaluation e0 = EvaluateGame(params, st);
  params.agent_max_speed = 0.5 * MinSpeed(e0.velocity_p);
  params.adversary_max_speed = 0.5 * MinSpeed(e0.velocity_s);
  for (const Vec2& u : e0.velocity_p) ASSERT_GT(u.norm(), params.agent_max_speed);
  SimulationOptions options;
  options.t_end = 40.0;
  options.output_dt = 0.5;
  options.convergence_tol = 0.0;
  options.sample_payoff = false;
  options.rtol = options.atol = 1e-11;
  const SimulationResult reference = Simulate(params, st, options);
  ASSERT_EQ(reference.status, SimulationStatus::kTEnd) << reference.reason;
  options.rtol = options.atol = 1e-7;
  const SimulationResult coarse = Simulate(params, st, options);
  ASSERT_EQ(coarse.status, SimulationStatus::kTEnd) << coarse.reason;
  // Every agent has crossed the limit sphere by the end.
  const GameEvaluation end = EvaluateGame(params, reference.final_state);
  GameParameters free = params;
  free.agent_max_speed = std::numeric_limits<double>::infinity();
  free.adversary_max_speed = std::numeric_limits<double>::infinity();
  const GameEvaluation end_free = EvaluateGame(free, reference.final_state);
  for (const Vec2& u : end_free.velocity_p) EXPECT_LT(u.norm(), params.agent_max_speed);
  EXPECT_EQ(end.velocity_p, end_free.velocity_p);
  const double error = (coarse.x_final - reference.x_final).cwiseAbs().maxCoeff();
  EXPECT_LT(error, 1e3 * 1e-7 * kSide) << "global error " << error;
  // The tighter run took more steps (the control acts), the limit slowed the
  // agents: the first sample after t = 0 moved by at most u_max dt.
  EXPECT_GT(reference.steps_accepted, coarse.steps_accepted);
  const Eigen::VectorXd step = reference.samples[1].x - reference.samples[0].x;
  for (int i = 0; i < st.M(); ++i) {
    EXPECT_LE(step.segment<2>(2 * i).norm(), params.agent_max_speed * 0.5 * (1 + 1e-6));
  }
}

// ---- static importance density ----

// The uniform part over a rectangle [x0, x1] x [y0, y1] about p factorises
// into 1-D integrals of polynomials: area, (x1-px)^2-(x0-px)^2 over 2, ...
TEST(Importance, UniformRectangleMomentsAreExact) {
  ImportanceDensity importance;
  importance.uniform = 0.37;
  const double x0 = 10, x1 = 55, y0 = -4, y1 = 30;
  const Vec2 p(20, 3);
  for (const Points& cell : {Points{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}},
                             Points{{x0, y1}, {x1, y1}, {x1, y0}, {x0, y0}}}) {  // CCW and CW
    const internal::ImportanceCellIntegrals got = internal::ImportanceOverCell(importance, cell, p);
    const double ax = x0 - p.x(), bx = x1 - p.x(), ay = y0 - p.y(), by = y1 - p.y();
    const double area = (bx - ax) * (by - ay);
    const Vec2 first((bx * bx - ax * ax) / 2 * (by - ay), (by * by - ay * ay) / 2 * (bx - ax));
    const double second = (bx * bx * bx - ax * ax * ax) / 3 * (by - ay) +
                          (by * by * by - ay * ay * ay) / 3 * (bx - ax);
    EXPECT_NEAR(got.m, 0.37 * area, testing::kExact * 0.37 * area);
    EXPECT_LE((got.first_p - 0.37 * first).norm(), testing::kExact * 0.37 * first.norm());
    EXPECT_NEAR(got.m_hat, 0.37 * second, testing::kExact * 0.37 * second);
  }
  // Along a segment: \int_e (q - p)(q - p)^T dl for a horizontal edge.
  const internal::ImportanceEdgeIntegrals e =
      internal::ImportanceAlongEdge(importance, Vec2(x0, y1), Vec2(x1, y1), p);
  const double L = x1 - x0, h = y1 - p.y();
  const double ax = x0 - p.x(), bx = x1 - p.x();
  EXPECT_NEAR(e.e0, 0.37 * L, testing::kExact * L);
  EXPECT_NEAR(e.e1.x(), 0.37 * (bx * bx - ax * ax) / 2, testing::kExact * L * L);
  EXPECT_NEAR(e.e1.y(), 0.37 * L * h, testing::kExact * L * L);
  EXPECT_NEAR(e.e2(0, 0), 0.37 * (bx * bx * bx - ax * ax * ax) / 3, testing::kExact * L * L * L);
  EXPECT_NEAR(e.e2(1, 1), 0.37 * L * h * h, testing::kExact * L * L * L);
  EXPECT_NEAR(e.e2(0, 1), 0.37 * h * (bx * bx - ax * ax) / 2, testing::kExact * L * L * L);
}

// A fixed Gaussian of weight 1 is, for the agents, exactly an adversary
// that does not move: the agents' masses, centroids, velocities and H agree
// with the game that has one more adversary there, and the real
// adversaries' centroids are those of the game without it (their own
// risk terms only).
TEST(Importance, GaussianIsAFrozenAdversaryForTheAgents) {
  const GameState st = FiveVersusThree();
  GameParameters with = WeightedParams();
  with.adversary_gain_weight.clear();
  with.importance.centers = {Vec2(120, 20)};
  with.importance.weights = {1.0};
  with.importance.sigma = {30.0};
  GameParameters extra = with;
  extra.importance = ImportanceDensity{};
  extra.sigma.push_back(30.0);
  GameState st_extra = st;
  st_extra.s.push_back(Vec2(120, 20));
  GameParameters without = extra;
  without.sigma.pop_back();
  const GameEvaluation a = EvaluateGame(with, st);
  const GameEvaluation b = EvaluateGame(extra, st_extra);
  const GameEvaluation c = EvaluateGame(without, st);
  // Same integrals, summed in another order (and skipping bound 1e-16).
  constexpr double kSameSums = 1e-13;
  EXPECT_NEAR(a.H, b.H, kSameSums * b.H);
  for (int i = 0; i < st.M(); ++i) {
    EXPECT_NEAR(a.mass_p[i], b.mass_p[i], kSameSums * b.mass_p[i]) << i;
    EXPECT_LE((a.velocity_p[i] - b.velocity_p[i]).norm(), kSameSums * kSide) << i;
  }
  for (int j = 0; j < st.N(); ++j) {
    EXPECT_EQ(a.centroid_s[j], c.centroid_s[j]) << j;
    EXPECT_EQ(a.weighted_mass_s[j], c.weighted_mass_s[j]) << j;
  }
  // and the importance is not an adversary of the sum: its risk is not ascended.
  EXPECT_EQ(a.velocity_s.size(), st.s.size());
}

GameParameters ImportanceParams() {
  GameParameters params = WeightedParams();
  params.importance.uniform = 2e-5;
  params.importance.centers = {Vec2(120, 20), Vec2(40, 60)};
  params.importance.weights = {0.8, 2.5};
  params.importance.sigma = {30.0, 12.0};
  return params;
}

TEST(Importance, FieldJacobianAndHessianMatchFiniteDifferences) {
  const GameState st = FiveVersusThree();
  const GameParameters params = ImportanceParams();
  const Eigen::MatrixXd analytic = FieldJacobian(params, st);
  const Eigen::MatrixXd fd = FdJacobian(params, st);
  EXPECT_TRUE(CompareMatrices(
      analytic, fd, kJacobianVsFd, Mode::kRelative, kFdFloor * fd.cwiseAbs().maxCoeff()));
  // The Hessian against differences of the gradient (-2 m_i b_i with the
  // importance in m_i, and the adversaries' own gradients).
  const double sigma_min = 12.0;
  const Eigen::MatrixXd hd = FiniteDifferenceJacobian(
      [&](const Eigen::VectorXd& x) {
        const GameEvaluation ev = EvaluateGame(params, GameState::Unflatten(x, st.M(), st.N()));
        Eigen::VectorXd g(2 * (st.M() + st.N()));
        for (int i = 0; i < st.M(); ++i) g.segment<2>(2 * i) = ev.grad_H_p[i];
        for (int j = 0; j < st.N(); ++j) g.segment<2>(2 * (st.M() + j)) = ev.grad_H_s[j];
        return g;
      },
      st.Flatten(),
      1e-3 * sigma_min / kSide);
  const Eigen::MatrixXd hess = HessianH(params, st);
  EXPECT_TRUE(CompareMatrices(
      hess, hd, kJacobianVsFd, Mode::kRelative, kFdFloor * hd.cwiseAbs().maxCoeff()));
  // The gradient itself against differences of H (the importance is in H).
  const Eigen::VectorXd x = st.Flatten();
  const GameEvaluation ev = EvaluateGame(params, st);
  for (int k = 0; k < 2 * st.M(); ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(x.size());
    e[k] = 1.0;
    const double fdk =
        Derivative5([&](double t) { return Payoff(params, x + t * e, st.M(), st.N()); }, 0.1);
    EXPECT_NEAR(
        ev.grad_H_p[k / 2][k % 2], fdk, testing::kFiniteDifference * ev.grad_H_p[k / 2].norm())
        << k;
  }
  // and the importance changes the agents' blocks (the test would see it missing).
  GameParameters plain = params;
  plain.importance = ImportanceDensity{};
  EXPECT_GT((FieldJacobian(plain, st) - analytic).cwiseAbs().maxCoeff(),
            1e-3 * analytic.cwiseAbs().maxCoeff());
}

// Ten agents, one narrow adversary in a corner: the far cells' threat mass
// underflows to 0 (about 38 sigma away), so those agents stop. With w0 > 0
// every cell has mass >= w0 |V_i| > 0, so every agent moves to its centroid.
TEST(Importance, UniformWeightPreventsMassUnderflow) {
  GameParameters params{Square(), 1.0, 1.0, {1.0}};
  GameState st;
  for (int i = 0; i < 10; ++i) st.p.emplace_back(10.0 + 13.0 * i, 20.0 + 11.0 * i);
  st.s = {Vec2(1.0, 1.0)};
  const GameEvaluation bare = EvaluateGame(params, st);
  ASSERT_GT(bare.underflow_cells, 0);
  params.importance.uniform = 1e-12;  // tiny, yet far above the threat mass of the far cells
  const GameEvaluation ev = EvaluateGame(params, st);
  EXPECT_EQ(ev.underflow_cells, 0);
  for (int i = 0; i < st.M(); ++i) {
    EXPECT_GT(ev.mass_p[i], 0.0) << i;
    EXPECT_GT(ev.velocity_p[i].norm(), 0.0) << i;
    EXPECT_TRUE(ev.velocity_p[i].allFinite());
  }
  params.importance.uniform = -1.0;
  EXPECT_THROW(EvaluateGame(params, st), std::invalid_argument);
}

}  // namespace
}  // namespace covgame
