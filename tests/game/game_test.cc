// Game quantities at a state: payoff, masses, centroids, gradients, the
// Lyapunov decomposition of dH/dt and the pair-skipping bound. Each test
// checks a property that defines the right answer (a closed form, a
// derivative, a conservation law), not a value copied from the code.
#include "covgame/game/game.h"

#include <gtest/gtest.h>

#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <random>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/integrals/gaussian_moments.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using testing::PaperState;
using testing::RandomState;

using Real = long double;

GameParameters Square(double side, std::vector<double> sigma, double k_p = 3.0, double k_s = 1.0) {
  return GameParameters{ConvexPolygon({Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)}),
                        k_p,
                        k_s,
                        std::move(sigma)};
}

// The paper's 3-vs-3 initial state (Section 5.1), sigma = 20.
GameParameters PaperParams(double k_p = 3.0, double k_s = 1.0) {
  return Square(150.0, {20.0, 20.0, 20.0}, k_p, k_s);
}
double Payoff(const GameParameters& params, const Eigen::VectorXd& x, int M, int N) {
  return EvaluateGame(params, GameState::Unflatten(x, M, N)).H;
}

// Five-point central difference of g at 0: error O(h^4 g^(5)) + O(eps |g| / h).
template <typename G>
double Derivative5(const G& g, double h) {
  return (-g(2 * h) + 8 * g(h) - 8 * g(-h) + g(-2 * h)) / (12 * h);
}

// \int_a^b (t - c)^k N(t; mu, sigma) dt for k = 0, 1, 2 (closed form, long
// double): an independent 1-D route for rectangle cells.
std::array<Real, 3> Interval(Real a, Real b, Real mu, Real sigma, Real c) {
  const Real rt2 = std::sqrt(Real(2));
  const Real za = (a - mu) / sigma, zb = (b - mu) / sigma;
  const Real pdf_norm = 1 / std::sqrt(2 * boost::math::constants::pi<Real>());
  const Real j0 = (std::erf(zb / rt2) - std::erf(za / rt2)) / 2;
  const Real ea = std::exp(-za * za / 2) * pdf_norm, eb = std::exp(-zb * zb / 2) * pdf_norm;
  const Real j1 = ea - eb;                 // \int z N(z)
  const Real j2 = za * ea - zb * eb + j0;  // \int z^2 N(z)
  // t - c = sigma z + (mu - c)
  const Real d = mu - c;
  return {j0, sigma * j1 + d * j0, sigma * sigma * j2 + 2 * sigma * d * j1 + d * d * j0};
}

// Two agents on a horizontal line split the square by the vertical bisector,
// so both cells are rectangles and every integral factorises into 1-D closed
// forms in erf. H, m_i, c^p_i and m_hat_ij are checked against them.
TEST(EvaluateGame, RectangleCellsMatchClosedForm) {
  const double L = 10.0;
  for (double sigma : {0.3, 2.0, 25.0}) {
    SCOPED_TRACE("sigma=" + std::to_string(sigma));
    const GameParameters params = Square(L, {sigma, 0.7 * sigma});
    GameState st;
    st.p = {Vec2(2.0, 5.0), Vec2(7.0, 5.0)};  // bisector x = 4.5
    st.s = {Vec2(3.0, 6.5), Vec2(8.0, 1.0)};
    const GameEvaluation ev = EvaluateGame(params, st);
    const Real split = 4.5;
    const std::array<std::array<Real, 2>, 2> xr = {{{0, split}, {split, L}}};
    Real H = 0;
    for (int i = 0; i < 2; ++i) {
      Real m = 0, mx = 0, my = 0;
      for (int j = 0; j < 2; ++j) {
        const Real sj = params.sigma[j];
        const auto X = Interval(xr[i][0], xr[i][1], st.s[j].x(), sj, st.p[i].x());
        const auto Y = Interval(0, L, st.s[j].y(), sj, st.p[i].y());
        const Real mij = X[0] * Y[0];
        const Real mhat = X[2] * Y[0] + X[0] * Y[2];  // |q - p|^2 = dx^2 + dy^2
        H += mhat;
        m += mij;
        mx += X[1] * Y[0];  // \int (x - p_x) phi
        my += X[0] * Y[1];
        // The pair's weighted mass, if the pair was integrated.
        for (const PairQuantities& pr : ev.pairs) {
          if (pr.i == i && pr.j == j) {
            EXPECT_NEAR(pr.m_hat, static_cast<double>(mhat), 1e-12 * static_cast<double>(mhat));
          }
        }
      }
      EXPECT_NEAR(ev.mass_p[i], static_cast<double>(m), 1e-12 * static_cast<double>(m));
      const Vec2 c_ref(st.p[i].x() + static_cast<double>(mx / m),
                       st.p[i].y() + static_cast<double>(my / m));
      EXPECT_LT((ev.centroid_p[i] - c_ref).norm(), 1e-12 * L) << i;
    }
    EXPECT_NEAR(ev.H, static_cast<double>(H), 1e-12 * static_cast<double>(H));
  }
}

// sum_i m_i is the mixture's mass over the domain, whatever the partition.
TEST(EvaluateGame, MassesPartitionTheMixture) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const GameParameters params = Square(150.0, {8.0, 20.0, 60.0});
    const GameState st = RandomState(12, 3, 150.0, rng);
    const GameEvaluation ev = EvaluateGame(params, st);
    double total = 0.0, sum = 0.0;
    for (int j = 0; j < 3; ++j) {
      total += GaussianPolygonMoments(params.domain.vertices(), st.s[j], params.sigma[j]).m0;
    }
    for (double m : ev.mass_p) sum += m;
    EXPECT_NEAR(sum, total, 1e-13 * total);
  }
}

// Analytic gradients (eqs. gradH, gradHs3) against five-point differences of
// H. H varies on the length scale sigma_min, so h = 1e-2 sigma_min: truncation
// ~ (h / sigma)^4 = 1e-8 relative, rounding ~ eps H / (h |grad H|) ~ 1e-11;
// tolerance kFiniteDifference (1e-6).
TEST(EvaluateGame, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (const std::vector<double>& sig :
       {std::vector<double>{20.0, 20.0}, std::vector<double>{5.0, 45.0}}) {
    const GameParameters params = Square(150.0, sig);
    for (int trial = 0; trial < 3; ++trial) {
      const GameState st = RandomState(5, 2, 150.0, rng);
      const GameEvaluation ev = EvaluateGame(params, st);
      const Eigen::VectorXd x = st.Flatten();
      const double h = 1e-2 * std::min(sig[0], sig[1]);
      Eigen::VectorXd grad(x.size());
      for (int k = 0; k < x.size(); ++k) {
        grad[k] = Derivative5(
            [&](double t) {
              Eigen::VectorXd y = x;
              y[k] += t;
              return Payoff(params, y, 5, 2);
            },
            h);
      }
      Eigen::VectorXd analytic(x.size());
      for (int i = 0; i < 5; ++i) analytic.segment<2>(2 * i) = ev.grad_H_p[i];
      for (int j = 0; j < 2; ++j) analytic.segment<2>(10 + 2 * j) = ev.grad_H_s[j];
      EXPECT_LT((analytic - grad).norm(), testing::kFiniteDifference * grad.norm())
          << "analytic " << analytic.transpose() << "\nfd " << grad.transpose();
    }
  }
}

// dH/dt along the field equals the sum of the two Lyapunov parts
// (eq. Hdots1 with the factor 2 restored), by a five-point difference of H
// along f.
TEST(EvaluateGame, LyapunovPartsSumToDerivativeAlongField) {
  for (double k_p : {0.5, 3.0}) {
    const GameParameters params = PaperParams(k_p, 1.0);
    const GameState st = PaperState();
    const GameEvaluation ev = EvaluateGame(params, st);
    const Eigen::VectorXd x = st.Flatten();
    const Eigen::VectorXd f = GameField(params, st);
    const double h = 0.2 / f.norm();  // moves the state by 1e-2 sigma
    const double fd = Derivative5([&](double t) { return Payoff(params, x + t * f, 3, 3); }, h);
    const double parts = ev.dHdt_agents + ev.dHdt_adversaries;
    EXPECT_NEAR(
        parts,
        fd,
        testing::kFiniteDifference * (std::abs(ev.dHdt_agents) + std::abs(ev.dHdt_adversaries)));
    EXPECT_LT(ev.dHdt_agents, 0.0);
    EXPECT_GT(ev.dHdt_adversaries, 0.0);
  }
}

// lyapunov_ratio is the gamma at which dH/dt vanishes: with k_p/k_s set to
// it, the finite-difference dH/dt along the field is zero to FD accuracy.
TEST(EvaluateGame, LyapunovRatioZeroesDerivative) {
  const GameState st = PaperState();
  const double ratio = EvaluateGame(PaperParams(), st).lyapunov_ratio;
  ASSERT_GT(ratio, 0.0);
  const GameParameters at_ratio = PaperParams(ratio, 1.0);
  const GameEvaluation ev = EvaluateGame(at_ratio, st);
  EXPECT_NEAR(ev.lyapunov_ratio, ratio, 1e-14 * ratio);  // independent of gamma
  const Eigen::VectorXd x = st.Flatten();
  const Eigen::VectorXd f = GameField(at_ratio, st);
  const double h = 0.2 / f.norm();  // moves the state by 1e-2 sigma
  const double fd = Derivative5([&](double t) { return Payoff(at_ratio, x + t * f, 3, 3); }, h);
  EXPECT_LT(std::abs(fd), testing::kFiniteDifference * std::abs(ev.dHdt_adversaries));
  // and the paper's ratio without the factor 2 would not: dH/dt there is
  // -dHdt_adversaries, far from zero.
  const GameParameters paper = PaperParams(2.0 * ratio, 1.0);
  const Eigen::VectorXd fp = GameField(paper, st);
  const double fdp =
      Derivative5([&](double t) { return Payoff(paper, x + t * fp, 3, 3); }, 0.2 / fp.norm());
  EXPECT_GT(std::abs(fdp), 0.5 * std::abs(ev.dHdt_adversaries));
}

// Skipped pairs are negligible: H, m_i and the adversaries' weighted masses
// agree with the unskipped sums over every (cell, adversary) pair computed
// directly from the polygon moments, to the stated bound (M N 1e-16
// relative) plus rounding.
TEST(EvaluateGame, PairSkippingIsBelowBound) {
  std::mt19937 rng(3);
  const int M = 60, N = 6;
  const GameParameters params = Square(150.0, {2.0, 3.0, 4.0, 2.5, 6.0, 1.5});
  const GameState st = RandomState(M, N, 150.0, rng);
  const GameEvaluation ev = EvaluateGame(params, st);
  ASSERT_LT(static_cast<int>(ev.pairs.size()), M * N) << "no pair was skipped; test is void";
  double H = 0.0;
  std::vector<double> w(N, 0.0);
  for (int i = 0; i < M; ++i) {
    double m = 0.0;
    for (int j = 0; j < N; ++j) {
      const PolygonMoments mo =
          GaussianPolygonMoments(ev.cells[i].vertices, st.s[j], params.sigma[j]);
      const Vec2 r = st.p[i] - st.s[j];
      const double mhat = mo.m2.trace() - 2.0 * r.dot(mo.m1) + r.squaredNorm() * mo.m0;
      H += mhat;
      w[j] += mhat;
      m += mo.m0;
    }
    EXPECT_NEAR(ev.mass_p[i], m, (M * N * 1e-16 + 1e-14) * m) << i;
  }
  EXPECT_NEAR(ev.H, H, 1e-13 * H);
  for (int j = 0; j < N; ++j) EXPECT_NEAR(ev.weighted_mass_s[j], w[j], 1e-13 * w[j]) << j;
}

// Pairs integrated with shared edges (the terms of an edge between two cells
// computed once per adversary) equal the moments of each cell on its own:
// only the rounding of the reversed edge differs. The bounds are those of the
// rounding, not of the values: m is bounded relative to m and to the cell's
// total m_i (a far pair's m carries the far-regime formula's condition
// number), and m_hat = tr M2 - 2 r.M1 + |r|^2 M0 relative to the size of the
// terms it cancels (a ratio of about (|r| / cell size)^2 for a far cell).
TEST(EvaluateGame, SharedEdgePairsMatchPerCellMoments) {
  std::mt19937 rng(11);
  const int M = 400, N = 8;
  const GameParameters params = Square(150.0, {3.0, 5.0, 8.0, 12.0, 4.0, 6.0, 20.0, 2.0});
  const GameState st = RandomState(M, N, 150.0, rng);
  const GameEvaluation ev = EvaluateGame(params, st);
  ASSERT_GT(ev.pairs.size(), static_cast<std::size_t>(2 * M)) << "too few pairs to share edges";
  for (const PairQuantities& q : ev.pairs) {
    const PolygonMoments mo =
        GaussianPolygonMoments(ev.cells[q.i].vertices, st.s[q.j], params.sigma[q.j]);
    const Vec2 r = st.p[q.i] - st.s[q.j];
    const double m_hat = mo.m2.trace() - 2.0 * r.dot(mo.m1) + r.squaredNorm() * mo.m0;
    const double scale = ev.mass_p[q.i];
    ASSERT_NEAR(q.m, mo.m0, 1e-13 * mo.m0 + 1e-15 * scale) << q.i << " " << q.j;
    const double terms = mo.m2.trace() + 2.0 * r.norm() * mo.m1.norm() + r.squaredNorm() * mo.m0;
    ASSERT_NEAR(q.m_hat, m_hat, 1e-13 * terms) << q.i << " " << q.j;
  }
}

// Mirror symmetry: reflecting the state in x = 75 reflects every velocity.
TEST(EvaluateGame, MirrorSymmetry) {
  const GameParameters params = PaperParams();
  const GameState st = PaperState();
  GameState mirrored = st;
  for (Vec2& v : mirrored.p) v.x() = 150.0 - v.x();
  for (Vec2& v : mirrored.s) v.x() = 150.0 - v.x();
  const GameEvaluation a = EvaluateGame(params, st);
  const GameEvaluation b = EvaluateGame(params, mirrored);
  EXPECT_NEAR(a.H, b.H, 1e-12 * a.H);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.velocity_p[i].x(), -b.velocity_p[i].x(), 1e-10);
    EXPECT_NEAR(a.velocity_p[i].y(), b.velocity_p[i].y(), 1e-10);
    EXPECT_NEAR(a.velocity_s[i].x(), -b.velocity_s[i].x(), 1e-10);
    EXPECT_NEAR(a.velocity_s[i].y(), b.velocity_s[i].y(), 1e-10);
  }
}

// Lloyd descent with the adversaries frozen never increases H: a small
// explicit step along u^p lowers H (dH = -2 k_p h sum m_i |c - p|^2 < 0).
TEST(EvaluateGame, FrozenAdversariesLloydStepLowersH) {
  const GameParameters params = PaperParams();
  GameState st = PaperState();
  double H = EvaluateGame(params, st).H;
  for (int step = 0; step < 20; ++step) {
    const GameEvaluation ev = EvaluateGame(params, st);
    for (int i = 0; i < 3; ++i) st.p[i] += 0.05 * ev.velocity_p[i];
    const double next = EvaluateGame(params, st).H;
    EXPECT_LT(next, H) << step;
    H = next;
  }
}

// The field and the evaluation agree, in the documented flat layout.
TEST(EvaluateGame, FieldLayout) {
  const GameParameters params = PaperParams();
  const GameState st = PaperState();
  const GameEvaluation ev = EvaluateGame(params, st);
  const Eigen::VectorXd f = GameField(params, st);
  ASSERT_EQ(f.size(), 12);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.segment<2>(2 * i), ev.velocity_p[i]);
    EXPECT_EQ(f.segment<2>(6 + 2 * i), ev.velocity_s[i]);
  }
  const GameState back = GameState::Unflatten(st.Flatten(), 3, 3);
  EXPECT_EQ(back.p[2], st.p[2]);
  EXPECT_EQ(back.s[1], st.s[1]);
}

// Results do not depend on the number of worker threads (fixed-order
// reductions): bitwise equal for 1, 2 and 3 threads on a case large enough
// for every pass to run in parallel (600 cells: up to 5 threads).
TEST(EvaluateGame, ThreadCountIndependent) {
  std::mt19937 rng(5);
  const GameParameters params = Square(150.0, std::vector<double>(20, 6.0));
  const GameState st = RandomState(600, 20, 150.0, rng);
  SetThreadCount(1);
  const GameEvaluation a = EvaluateGame(params, st);
  for (const int threads : {2, 3}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    SetThreadCount(threads);
    const GameEvaluation b = EvaluateGame(params, st);
    EXPECT_EQ(a.H, b.H);
    ASSERT_EQ(a.pairs.size(), b.pairs.size());
    for (std::size_t k = 0; k < a.pairs.size(); ++k) {
      EXPECT_EQ(a.pairs[k].m_hat, b.pairs[k].m_hat) << "pair " << k;
    }
    for (int j = 0; j < 20; ++j) EXPECT_EQ(a.centroid_s[j], b.centroid_s[j]);
    for (int i = 0; i < 600; ++i) EXPECT_EQ(a.centroid_p[i], b.centroid_p[i]);
  }
  SetThreadCount(0);
}

TEST(EvaluateGame, RejectsBadStates) {
  const GameParameters params = PaperParams();
  GameState outside = PaperState();
  outside.p[0] = Vec2(-5.0, 10.0);
  EXPECT_THROW(EvaluateGame(params, outside), std::invalid_argument);
  GameState coincident = PaperState();
  coincident.p[1] = coincident.p[0];
  EXPECT_THROW(EvaluateGame(params, coincident), std::invalid_argument);
  GameParameters wrong_sigma = params;
  wrong_sigma.sigma = {20.0, 20.0};
  EXPECT_THROW(EvaluateGame(wrong_sigma, PaperState()), std::invalid_argument);
}

// At the ends of the accepted sigma range the masses are the Gaussians'
// integrals over the domain: 1 each for sigma = 1e-4 D with the centres
// 30 or more from the edges (the tail beyond 30 / 0.02 sigma is 0), and
// area / (2 pi sigma^2) (1 - O(D^2 / sigma^2), 1e-8 here) at sigma = 1e4 D.
TEST(EvaluateGame, MassesAreRightAtTheEndsOfTheSigmaRange) {
  const double diameter = 150.0 * std::sqrt(2.0);
  const double lo = kMinSigmaToDiameter * diameter;
  const double hi = kMaxSigmaToDiameter * diameter;
  double sum = 0.0;
  for (double m : EvaluateGame(Square(150.0, {lo, lo, lo}), PaperState()).mass_p) sum += m;
  EXPECT_NEAR(sum, 3.0, 1e-14 * 3.0);
  sum = 0.0;
  for (double m : EvaluateGame(Square(150.0, {hi, hi, hi}), PaperState()).mass_p) sum += m;
  const double uniform = 3.0 * 150.0 * 150.0 / (2.0 * M_PI * hi * hi);
  EXPECT_NEAR(sum, uniform, 1e-8 * uniform);
}

// Outside the accepted ranges EvaluateGame throws, and says the range.
TEST(EvaluateGame, RejectsSigmaAndGainsOutsideTheAcceptedRange) {
  const double diameter = 150.0 * std::sqrt(2.0);
  for (double sigma : {0.5 * kMinSigmaToDiameter * diameter,
                       2.0 * kMaxSigmaToDiameter * diameter,
                       1e-310,
                       1e130}) {
    try {
      EvaluateGame(Square(150.0, {20.0, sigma, 20.0}), PaperState());
      ADD_FAILURE() << "accepted sigma " << sigma;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("accepted range"), std::string::npos)
          << error.what();
    }
  }
  EXPECT_THROW(EvaluateGame(PaperParams(1e101, 1.0), PaperState()), std::invalid_argument);
  EXPECT_THROW(EvaluateGame(PaperParams(3.0, 1e308), PaperState()), std::invalid_argument);
  EXPECT_THROW(EvaluateGame(PaperParams(3.0, 1e-101), PaperState()), std::invalid_argument);
  EXPECT_NO_THROW(EvaluateGame(PaperParams(kMaxGain, kMinGain), PaperState()));
}

}  // namespace
}  // namespace covgame
