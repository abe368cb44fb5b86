// Analytic Jacobian of the field and Hessian of H against finite differences
// of the engine's own field, gradient and payoff (include/covgame/game/derivatives.h).
#include "covgame/game/derivatives.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "covgame/analysis/finite_difference.h"
#include "covgame/game/game.h"
#include "game/hessian_assembly.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using covgame::testing::CompareMatrices;
using covgame::testing::Mode;

constexpr double kSide = 150.0;  // paper's square domain

// Tolerances, each with its reason.
// kJacobianVsFd: Richardson-extrapolated central differences of a field that
//   is accurate to ~1e-14 relative have error (h/ell)^4 + 1e-14 |f| / (h |f'|);
//   with h = 1e-3 ell (see StepFor) both are ~1e-11, so 1e-6 has 5 orders
//   of margin and still catches any missing term (a
//   missing edge or interior term is O(1) of the block).
constexpr double kJacobianVsFd = 1e-6;
// kHessianVsSecondFd: second differences of H lose eps_H |H| / h^2; with
//   h = 2e-2 ell and |H| / (ell^2 |H''|) up to ~1e3 that is ~1e-8 relative,
//   plus (h/ell)^4 ~ 2e-7 truncation of the Richardson-extrapolated rule.
constexpr double kHessianVsSecondFd = 1e-5;
// kSymmetricToRounding: before symmetrisation, [H_pp]_ik and [H_pp]_ki^T
//   come from the two copies of edge e_ik (integrated in V_i and in V_k,
//   with bitwise shared end points); they differ only by the rounding of the
//   edge integrals, ~1e-15 of the matrix scale, while a wrong edge term is
//   O(1) of its block.
constexpr double kSymmetricToRounding = 1e-12;
// kFdFloor: absolute floor, relative to the whole matrix scale, below which
//   entries are FD rounding noise (1e-14 |f| / h ~ 1e-10 of the scale).
constexpr double kFdFloor = 1e-9;
// Voronoi edges shorter than this (length units) make the FD step likely to
//   straddle a topology change, where f is only C^1 and FD is first order.
constexpr double kMinEdgeLength = 0.5;

const double kSigmaMin = kMinSigmaToDiameter * kSide * std::sqrt(2.0);
const double kSigmaMax = kMaxSigmaToDiameter * kSide * std::sqrt(2.0);

ConvexPolygon Square() { return ConvexPolygon({{0, 0}, {kSide, 0}, {kSide, kSide}, {0, kSide}}); }

struct Case {
  GameParameters params;
  GameState state;
};

// Shortest Voronoi edge (between two agents) of the partition.
double ShortestVoronoiEdge(const Case& c) {
  const auto cells = ComputeClippedVoronoi(c.params.domain, c.state.p);
  double shortest = std::numeric_limits<double>::infinity();
  for (const VoronoiCell& cell : cells) {
    const int n = static_cast<int>(cell.vertices.size());
    for (int e = 0; e < n; ++e) {
      if (cell.edge_neighbor[e] == kDomainBoundary) continue;
      shortest = std::min(shortest, (cell.vertices[(e + 1) % n] - cell.vertices[e]).norm());
    }
  }
  return shortest;
}

// Random state: agents uniform in the square, adversaries uniform or (every
// other one when near_boundary) within 1 unit of an edge, sigma per adversary
// drawn from [sigma_lo, sigma_hi]. Rejects partitions with a Voronoi edge
// shorter than kMinEdgeLength (see above).
Case RandomCase(int M, int N, double sigma_lo, double sigma_hi, bool near_boundary, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(1.0, kSide - 1.0);
  std::uniform_real_distribution<double> edge_gap(0.0, 1.0);
  std::uniform_real_distribution<double> sig(sigma_lo, sigma_hi);
  std::uniform_int_distribution<int> side(0, 3);
  for (;;) {
    Case c{GameParameters{Square(), 1.3, 0.7, {}}, GameState{}};
    for (int i = 0; i < M; ++i) c.state.p.emplace_back(coord(rng), coord(rng));
    for (int j = 0; j < N; ++j) {
      Vec2 s(coord(rng), coord(rng));
      if (near_boundary && j % 2 == 0) {
        const double gap = edge_gap(rng);
        switch (side(rng)) {
          case 0:
            s.x() = gap;
            break;
          case 1:
            s.x() = kSide - gap;
            break;
          case 2:
            s.y() = gap;
            break;
          default:
            s.y() = kSide - gap;
            break;
        }
      }
      c.state.s.push_back(s);
      c.params.sigma.push_back(sig(rng));
    }
    if (M == 1 || ShortestVoronoiEdge(c) >= kMinEdgeLength) return c;
  }
}

// FD step (relative to max(1, |x|) ~ kSide) giving an absolute step
// `fraction` times the shortest length scale ell of the state: the smallest
// sigma_j, and the smallest agent separation (two close agents make cells of
// that width, and the field varies on that scale).
double StepFor(const Case& c, double fraction) {
  double ell = *std::min_element(c.params.sigma.begin(), c.params.sigma.end());
  for (int i = 0; i < c.state.M(); ++i) {
    for (int k = i + 1; k < c.state.M(); ++k) {
      ell = std::min(ell, (c.state.p[i] - c.state.p[k]).norm());
    }
  }
  return fraction * ell / kSide;
}

::testing::AssertionResult CompareBlocks(
    const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, int M, int N, double tol) {
  return testing::CompareGameBlocks(actual, expected, M, N, tol, kFdFloor);
}

Eigen::VectorXd Gradient(const GameParameters& params, const GameState& state) {
  return testing::GameGradient(params, state);
}

struct Config {
  std::string name;
  int M, N;
  double sigma_lo, sigma_hi;
  bool near_boundary;
};

// sigma small / medium / large relative to the side 150, mixed per adversary.
const Config kConfigs[] = {
    {"3v3_medium", 3, 3, 20.0, 20.0, false},
    {"10v5_small", 10, 5, 6.0, 10.0, false},
    {"10v5_medium_boundary", 10, 5, 15.0, 30.0, true},
    {"10v5_large", 10, 5, 80.0, 150.0, false},
    {"6v4_mixed_boundary", 6, 4, 6.0, 120.0, true},
    {"1v2_single_cell", 1, 2, 10.0, 40.0, true},
    {"4v1", 4, 1, 25.0, 25.0, false},
    // The ends of the accepted sigma range (game.h: kMinSigmaToDiameter,
    // kMaxSigmaToDiameter of the diameter 150 sqrt 2), where the adversaries'
    // blocks are small differences of large terms.
    {"3v3_sigma_min", 3, 3, kSigmaMin, kSigmaMin, false},
    {"3v3_sigma_max", 3, 3, kSigmaMax, kSigmaMax, false},
};

class DerivativesTest : public ::testing::TestWithParam<Config> {};

TEST_P(DerivativesTest, FieldJacobianMatchesFiniteDifferences) {
  const Config& cfg = GetParam();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Case c = RandomCase(cfg.M,
                              cfg.N,
                              cfg.sigma_lo,
                              cfg.sigma_hi,
                              cfg.near_boundary,
                              1000u * seed + static_cast<unsigned>(cfg.M * 17 + cfg.N));
    const Eigen::MatrixXd analytic = FieldJacobian(c.params, c.state);
    const Eigen::MatrixXd fd = FiniteDifferenceJacobian(
        [&](const Eigen::VectorXd& x) {
          return GameField(c.params, GameState::Unflatten(x, cfg.M, cfg.N));
        },
        c.state.Flatten(),
        StepFor(c, 1e-3));
    EXPECT_TRUE(CompareBlocks(analytic, fd, cfg.M, cfg.N, kJacobianVsFd)) << "seed " << seed;
  }
}

TEST_P(DerivativesTest, HessianMatchesFiniteDifferencesOfGradient) {
  const Config& cfg = GetParam();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Case c = RandomCase(cfg.M,
                              cfg.N,
                              cfg.sigma_lo,
                              cfg.sigma_hi,
                              cfg.near_boundary,
                              2000u * seed + static_cast<unsigned>(cfg.M * 17 + cfg.N));
    const Eigen::MatrixXd analytic = HessianH(c.params, c.state);
    const Eigen::MatrixXd fd = FiniteDifferenceJacobian(
        [&](const Eigen::VectorXd& x) {
          return Gradient(c.params, GameState::Unflatten(x, cfg.M, cfg.N));
        },
        c.state.Flatten(),
        StepFor(c, 1e-3));
    EXPECT_TRUE(CompareBlocks(analytic, fd, cfg.M, cfg.N, kJacobianVsFd)) << "seed " << seed;
    const Eigen::MatrixXd assembled = internal::UnsymmetrisedHessianH(c.params, c.state);
    EXPECT_TRUE(CompareMatrices(assembled, assembled.transpose(), kSymmetricToRounding));
  }
}

INSTANTIATE_TEST_SUITE_P(RandomStates,
                         DerivativesTest,
                         ::testing::ValuesIn(kConfigs),
                         [](const auto& param_info) { return param_info.param.name; });

// Second differences of H itself: independent of the engine's gradient.
TEST(DerivativesTest, HessianMatchesSecondDifferencesOfH) {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    const Case c = RandomCase(4, 3, 15.0, 40.0, seed == 2, 3000u + seed);
    const Eigen::MatrixXd analytic = HessianH(c.params, c.state);
    const Eigen::MatrixXd fd = FiniteDifferenceHessian(
        [&](const Eigen::VectorXd& x) {
          return EvaluateGame(c.params, GameState::Unflatten(x, 4, 3)).H;
        },
        c.state.Flatten(),
        StepFor(c, 2e-2));
    EXPECT_TRUE(CompareBlocks(analytic, fd, 4, 3, kHessianVsSecondFd)) << "seed " << seed;
  }
}

// The paper's 3v3 case (Section 5): agents far from their centroids, so the
// terms the paper drops (valid only at c^p = p) are large here.
TEST(DerivativesTest, PaperThreeVersusThreeNonEquilibrium) {
  Case c{GameParameters{Square(), 1.0, 1.0, {20.0, 20.0, 20.0}},
         GameState{{{33, 17}, {45, 35}, {54, 10}}, {{100, 32}, {45, 33}, {69, 89}}}};
  const Eigen::MatrixXd jac = FieldJacobian(c.params, c.state);
  const Eigen::MatrixXd jac_fd = FiniteDifferenceJacobian(
      [&](const Eigen::VectorXd& x) { return GameField(c.params, GameState::Unflatten(x, 3, 3)); },
      c.state.Flatten(),
      StepFor(c, 1e-3));
  EXPECT_TRUE(CompareBlocks(jac, jac_fd, 3, 3, kJacobianVsFd));
  const Eigen::MatrixXd hess = HessianH(c.params, c.state);
  const Eigen::MatrixXd hess_fd = FiniteDifferenceJacobian(
      [&](const Eigen::VectorXd& x) { return Gradient(c.params, GameState::Unflatten(x, 3, 3)); },
      c.state.Flatten(),
      StepFor(c, 1e-3));
  EXPECT_TRUE(CompareBlocks(hess, hess_fd, 3, 3, kJacobianVsFd));
  // H_pp is symmetric while the paper's -2 m_i (dc^p_i/dp_k - delta I) is not
  // away from equilibrium: check that the dropped product-rule term matters.
  const GameEvaluation ev = EvaluateGame(c.params, c.state);
  const Eigen::MatrixXd J_pp = jac.topLeftCorner(6, 6) / c.params.k_p;  // dC/dP - I
  Eigen::MatrixXd paper_pp(6, 6);
  for (int i = 0; i < 3; ++i) {
    paper_pp.middleRows(2 * i, 2) = -2.0 * ev.mass_p[i] * J_pp.middleRows(2 * i, 2);
  }
  EXPECT_FALSE(CompareMatrices(paper_pp, hess.topLeftCorner(6, 6), 1e-3));
  EXPECT_FALSE(CompareMatrices(paper_pp, paper_pp.transpose(), 1e-3));
}

// One agent, one adversary, a domain so large (12 sigma from s to every edge)
// that the Gaussian tail beyond it (< exp(-11.5^2 / 2) ~ 1e-29) is below
// rounding. Then, with r = p - s and D = 2 sigma^2 + |r|^2,
//   H = D,  c^p = s,  c^s - s = -2 sigma^2 r / D  (whole-plane moments),
// so H_pp = 2I, H_ps = -2I, H_ss = 2I (the last one checks the fourth
// moments: Q = \int w w^T |w - r|^2 phi), and with
// dgamma/dr = -2 sigma^2 (I / D - 2 r r^T / D^2):
//   J_pp = -k_p I, J_ps = k_p I, J_sp = k_s dgamma/dr, J_ss = -k_s dgamma/dr.
TEST(DerivativesTest, SingleAgentWholePlaneClosedForms) {
  constexpr double kSigma = 10.0;
  const Vec2 s(5.0, -3.0);
  const Vec2 r(0.3 * kSigma, -0.2 * kSigma);
  const double half = 12.0 * kSigma;
  Case c{GameParameters{ConvexPolygon({s + Vec2(-half, -half),
                                       s + Vec2(half, -half),
                                       s + Vec2(half, half),
                                       s + Vec2(-half, half)}),
                        1.3,
                        0.7,
                        {kSigma}},
         GameState{{s + r}, {s}}};
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  Eigen::MatrixXd hess_expected(4, 4);
  hess_expected << 2.0 * I, -2.0 * I, -2.0 * I, 2.0 * I;
  EXPECT_TRUE(
      CompareMatrices(HessianH(c.params, c.state), hess_expected, covgame::testing::kExact));
  const double D = 2.0 * kSigma * kSigma + r.squaredNorm();
  const Eigen::Matrix2d dgamma =
      -2.0 * kSigma * kSigma * (I / D - 2.0 * r * r.transpose() / (D * D));
  Eigen::MatrixXd jac_expected(4, 4);
  jac_expected << -c.params.k_p * I, c.params.k_p * I, c.params.k_s * dgamma,
      -c.params.k_s * dgamma;
  EXPECT_TRUE(
      CompareMatrices(FieldJacobian(c.params, c.state), jac_expected, covgame::testing::kExact));
}

// The FD checker itself, on a function with a known Jacobian and Hessian.
TEST(FiniteDifferenceTest, ExactOnPolynomialsAndSmoothFunctions) {
  const auto g = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(2);
    y << x[0] * x[0] * x[1], std::sin(x[1]) + x[0];
    return y;
  };
  Eigen::VectorXd x(2);
  x << 0.7, -1.3;
  Eigen::MatrixXd expected(2, 2);
  expected << 2 * x[0] * x[1], x[0] * x[0], 1.0, std::cos(x[1]);
  EXPECT_TRUE(CompareMatrices(FiniteDifferenceJacobian(g, x, 1e-3), expected, 1e-11));
  const auto h = [](const Eigen::VectorXd& z) { return z[0] * z[0] * z[1] + std::exp(z[1]); };
  Eigen::MatrixXd expected_h(2, 2);
  expected_h << 2 * x[1], 2 * x[0], 2 * x[0], std::exp(x[1]);
  EXPECT_TRUE(CompareMatrices(FiniteDifferenceHessian(h, x, 1e-2), expected_h, 1e-8));
  EXPECT_THROW(FiniteDifferenceJacobian(g, x, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace covgame
