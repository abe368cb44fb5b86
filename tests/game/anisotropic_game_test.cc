// The game with full covariances Sigma_j (GameParameters::covariance): the
// isotropic engine reproduced by Sigma = sigma^2 I, dH/ds_j and the Lyapunov
// split against the payoff itself, the analytic Jacobian and Hessian against
// finite differences, rotation equivariance and the covariance checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "covgame/analysis/finite_difference.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using covgame::testing::CompareMatrices;
using covgame::testing::Mode;
using Mat2 = Eigen::Matrix2d;

constexpr double kSide = 150.0;

// Tolerances, each with its reason.
// kIsotropicReproduced: Sigma = sigma^2 I goes through the whitening path,
//   which differs from the isotropic one by a few roundings per moment
//   (multiplying by 1/sigma instead of dividing by sigma, mapping back by L);
//   the game's sums add no cancellation, so the quantities agree to 1e-14 of
//   their size.
constexpr double kIsotropicReproduced = 1e-14;
// kDerivativesReproduced: the Jacobian and Hessian blocks of the adversaries
//   are differences of terms (D / sigma)^2 ~ 50 times larger (derivatives.h),
//   so the same roundings reach 50 x 1e-14 there.
constexpr double kDerivativesReproduced = 1e-12;
// kJacobianVsFd, kHessianVsSecondFd, kFdFloor: as in derivatives_test.cc
//   (Richardson-extrapolated central differences with h = 1e-3 ell reach
//   ~1e-11; second differences of H with h = 2e-2 ell reach ~2e-7).
constexpr double kJacobianVsFd = 1e-6;
constexpr double kHessianVsSecondFd = 1e-5;
constexpr double kFdFloor = 1e-9;
// kGradientVsFd: dH/dx from Richardson-extrapolated differences of H (one
//   scalar accurate to ~1e-15 relative, h = 1e-2 ell): ~1e-10 relative.
constexpr double kGradientVsFd = 1e-8;
// kRotated: the rotated inputs are the exact inputs rounded once (a few ulps
//   of each coordinate and covariance entry); the closed forms amplify input
//   perturbations by their condition (~1e2 here), so 1e-12 of each
//   quantity's size.
constexpr double kRotated = 1e-12;

ConvexPolygon Square() { return ConvexPolygon({{0, 0}, {kSide, 0}, {kSide, kSide}, {0, kSide}}); }

Mat2 Rotation(double theta) {
  Mat2 r;
  r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  return r;
}

// R diag(major^2, minor^2) R^T, exactly symmetric.
Mat2 Covariance(double major, double minor, double theta) {
  const Mat2 r = Rotation(theta);
  Mat2 m = r * Eigen::Vector2d(major * major, minor * minor).asDiagonal() * r.transpose();
  m(1, 0) = m(0, 1);
  return m;
}

struct Case {
  GameParameters params;
  GameState state;
};

// Agents and adversaries uniform in the square; Sigma_j with standard
// deviations in [minor_lo, major_hi] and a random orientation. Rejects
// partitions with a Voronoi edge shorter than 0.5, where a finite-difference
// step could straddle a topology change.
Case RandomCase(int M, int N, double minor_lo, double major_hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(1.0, kSide - 1.0);
  std::uniform_real_distribution<double> dev(minor_lo, major_hi);
  std::uniform_real_distribution<double> angle(0.0, M_PI);
  for (;;) {
    Case c{GameParameters{Square(), 1.3, 0.7, {}}, GameState{}};
    for (int i = 0; i < M; ++i) c.state.p.emplace_back(coord(rng), coord(rng));
    for (int j = 0; j < N; ++j) {
      c.state.s.emplace_back(coord(rng), coord(rng));
      const double a = dev(rng), b = dev(rng);
      c.params.covariance.push_back(Covariance(std::max(a, b), std::min(a, b), angle(rng)));
      c.params.sigma.push_back(std::sqrt(std::max(a, b) * std::min(a, b)));
    }
    const auto cells = ComputeClippedVoronoi(c.params.domain, c.state.p);
    double shortest = std::numeric_limits<double>::infinity();
    for (const VoronoiCell& cell : cells) {
      const int n = static_cast<int>(cell.vertices.size());
      for (int e = 0; e < n; ++e) {
        if (cell.edge_neighbor[e] == kDomainBoundary) continue;
        shortest = std::min(shortest, (cell.vertices[(e + 1) % n] - cell.vertices[e]).norm());
      }
    }
    if (shortest >= 0.5) return c;
  }
}

// Step of FiniteDifferenceJacobian (relative to |x| ~ kSide) giving an
// absolute step `fraction` times the smallest length scale: the smallest
// standard deviation and the smallest agent separation.
double StepFor(const Case& c, double fraction) {
  double ell = std::numeric_limits<double>::infinity();
  for (const Mat2& m : c.params.covariance) {
    ell = std::min(ell, std::sqrt(GaussianCovariance::FromMatrix(m).lambda_min));
  }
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

Eigen::VectorXd Stack(const Points& a) {
  Eigen::VectorXd v(2 * a.size());
  for (std::size_t k = 0; k < a.size(); ++k) v.segment<2>(2 * k) = a[k];
  return v;
}

// Relative distance |a - b| / |b|.
double Relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / b.norm();
}

TEST(AnisotropicGame, IsotropicCovarianceReproducesIsotropicEngine) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> coord(1.0, kSide - 1.0);
    std::uniform_real_distribution<double> sig(8.0, 60.0);
    GameParameters iso{Square(), 1.3, 0.7, {}};
    GameState state;
    for (int i = 0; i < 6; ++i) state.p.emplace_back(coord(rng), coord(rng));
    for (int j = 0; j < 3; ++j) {
      state.s.emplace_back(coord(rng), coord(rng));
      iso.sigma.push_back(sig(rng));
    }
    GameParameters aniso = iso;
    for (double sigma : iso.sigma) aniso.covariance.push_back(sigma * sigma * Mat2::Identity());
    const GameEvaluation a = EvaluateGame(iso, state);
    const GameEvaluation b = EvaluateGame(aniso, state);
    EXPECT_NEAR(b.H, a.H, kIsotropicReproduced * a.H);
    EXPECT_LE(Relative(Stack(b.centroid_p), Stack(a.centroid_p)), kIsotropicReproduced);
    EXPECT_LE(Relative(Stack(b.centroid_s), Stack(a.centroid_s)), kIsotropicReproduced);
    EXPECT_LE(Relative(Stack(b.velocity_p), Stack(a.velocity_p)), kIsotropicReproduced);
    EXPECT_LE(Relative(Stack(b.velocity_s), Stack(a.velocity_s)), kIsotropicReproduced);
    EXPECT_LE(Relative(Stack(b.grad_H_s), Stack(a.grad_H_s)), kIsotropicReproduced);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(b.mass_p[i], a.mass_p[i], kIsotropicReproduced * a.mass_p[i]);
    }
    EXPECT_NEAR(b.lyapunov_ratio, a.lyapunov_ratio, kIsotropicReproduced * a.lyapunov_ratio);
    EXPECT_NEAR(b.dHdt_adversaries, a.dHdt_adversaries, kIsotropicReproduced * a.dHdt_adversaries);
    EXPECT_TRUE(CompareMatrices(
        FieldJacobian(aniso, state), FieldJacobian(iso, state), kDerivativesReproduced));
    EXPECT_TRUE(
        CompareMatrices(HessianH(aniso, state), HessianH(iso, state), kDerivativesReproduced));
  }
}

// dH/dx of the engine against differences of H itself, and the Lyapunov
// split dH/dt = grad H . f (eq. Hdots1) with the Sigma^{-1} norm.
TEST(AnisotropicGame, GradientAndLyapunovSplitMatchPayoff) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Case c = RandomCase(5, 3, 6.0, 70.0, 100 + seed);
    const GameEvaluation ev = EvaluateGame(c.params, c.state);
    const Eigen::VectorXd grad = Gradient(c.params, c.state);
    const Eigen::MatrixXd fd = FiniteDifferenceJacobian(
        [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd::Constant(1,
                                           EvaluateGame(c.params, GameState::Unflatten(x, 5, 3)).H);
        },
        c.state.Flatten(),
        StepFor(c, 1e-2));
    EXPECT_LE(Relative(grad, fd.row(0).transpose()), kGradientVsFd) << "seed " << seed;
    const Eigen::VectorXd f = GameField(c.params, c.state);
    const double dHdt = grad.dot(f);
    EXPECT_NEAR(ev.dHdt_agents + ev.dHdt_adversaries, dHdt, 1e-12 * std::abs(dHdt));
    // lyapunov_ratio is the gamma at which dH/dt vanishes: with k_p scaled to
    // gamma k_s, dHdt_agents scales with k_p.
    const double gamma = ev.lyapunov_ratio;
    const double at_gamma =
        ev.dHdt_agents * (gamma * c.params.k_s / c.params.k_p) + ev.dHdt_adversaries;
    EXPECT_NEAR(at_gamma, 0.0, 1e-12 * ev.dHdt_adversaries);
  }
}

TEST(AnisotropicGame, FieldJacobianMatchesFiniteDifferences) {
  struct Config {
    int M, N;
    double lo, hi;
  };
  // Mild to strong anisotropy (standard deviation ratio up to ~12, eigenvalue
  // ratio up to ~150), small to large against the side 150.
  for (const Config& cfg :
       {Config{3, 3, 10.0, 40.0}, Config{8, 4, 5.0, 60.0}, Config{4, 2, 30.0, 160.0}}) {
    for (unsigned seed = 1; seed <= 2; ++seed) {
      const Case c = RandomCase(cfg.M, cfg.N, cfg.lo, cfg.hi, 200 * seed + cfg.M);
      const Eigen::MatrixXd analytic = FieldJacobian(c.params, c.state);
      const Eigen::MatrixXd fd = FiniteDifferenceJacobian(
          [&](const Eigen::VectorXd& x) {
            return GameField(c.params, GameState::Unflatten(x, cfg.M, cfg.N));
          },
          c.state.Flatten(),
          StepFor(c, 1e-3));
      EXPECT_TRUE(CompareBlocks(analytic, fd, cfg.M, cfg.N, kJacobianVsFd))
          << cfg.M << "v" << cfg.N << " seed " << seed;
    }
  }
}

TEST(AnisotropicGame, HessianMatchesFiniteDifferences) {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    const Case c = RandomCase(6, 3, 5.0, 60.0, 300 + seed);
    const Eigen::MatrixXd analytic = HessianH(c.params, c.state);
    const Eigen::MatrixXd fd_gradient = FiniteDifferenceJacobian(
        [&](const Eigen::VectorXd& x) { return Gradient(c.params, GameState::Unflatten(x, 6, 3)); },
        c.state.Flatten(),
        StepFor(c, 1e-3));
    EXPECT_TRUE(CompareBlocks(analytic, fd_gradient, 6, 3, kJacobianVsFd)) << "seed " << seed;
  }
  // Second differences of H: independent of the engine's gradient.
  const Case c = RandomCase(4, 2, 10.0, 50.0, 400);
  const Eigen::MatrixXd fd_h = FiniteDifferenceHessian(
      [&](const Eigen::VectorXd& x) {
        return EvaluateGame(c.params, GameState::Unflatten(x, 4, 2)).H;
      },
      c.state.Flatten(),
      StepFor(c, 2e-2));
  EXPECT_TRUE(CompareBlocks(HessianH(c.params, c.state), fd_h, 4, 2, kHessianVsSecondFd));
}

// Rotating the domain, the state and every covariance (Sigma -> R Sigma R^T)
// rotates the game: cell vertices, H (invariant), masses, the field and the
// gradient (rotated), and the Lyapunov ratio (invariant).
TEST(AnisotropicGame, RotatedGameIsTheRotatedGame) {
  const Case c = RandomCase(6, 3, 6.0, 80.0, 500);
  for (const double theta : {0.7, 2.0, -2.6}) {
    const Mat2 r = Rotation(theta);
    Points domain;
    for (const Vec2& v : c.params.domain.vertices()) domain.push_back(r * v);
    Case rotated{GameParameters{ConvexPolygon(domain), c.params.k_p, c.params.k_s, c.params.sigma},
                 GameState{}};
    for (const Mat2& m : c.params.covariance) {
      Mat2 rm = r * m * r.transpose();
      rm(1, 0) = rm(0, 1);
      rotated.params.covariance.push_back(rm);
    }
    for (const Vec2& p : c.state.p) rotated.state.p.push_back(r * p);
    for (const Vec2& s : c.state.s) rotated.state.s.push_back(r * s);
    const GameEvaluation a = EvaluateGame(c.params, c.state);
    const GameEvaluation b = EvaluateGame(rotated.params, rotated.state);
    EXPECT_NEAR(b.H, a.H, kRotated * a.H);
    EXPECT_NEAR(b.lyapunov_ratio, a.lyapunov_ratio, kRotated * a.lyapunov_ratio);
    for (int i = 0; i < c.state.M(); ++i) {
      EXPECT_NEAR(b.mass_p[i], a.mass_p[i], kRotated * a.mass_p[i]);
      ASSERT_EQ(b.cells[i].vertices.size(), a.cells[i].vertices.size());
      for (const Vec2& v : a.cells[i].vertices) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const Vec2& w : b.cells[i].vertices) nearest = std::min(nearest, (w - r * v).norm());
        EXPECT_LE(nearest, kRotated * kSide) << "cell " << i;
      }
    }
    Eigen::VectorXd rotated_field = GameField(c.params, c.state);
    Eigen::VectorXd rotated_grad = Gradient(c.params, c.state);
    for (int k = 0; k < rotated_field.size() / 2; ++k) {
      rotated_field.segment<2>(2 * k) = r * rotated_field.segment<2>(2 * k).eval();
      rotated_grad.segment<2>(2 * k) = r * rotated_grad.segment<2>(2 * k).eval();
    }
    EXPECT_LE(Relative(GameField(rotated.params, rotated.state), rotated_field), kRotated);
    EXPECT_LE(Relative(Gradient(rotated.params, rotated.state), rotated_grad), kRotated);
  }
}

// The anisotropic density moves the equilibrium the isotropic one cannot:
// with one adversary and Sigma elongated along x, the agents' cells carry
// more of the risk along x, so the field differs from every isotropic one.
// (Guards against a covariance that is accepted but ignored.)
// Skipped pairs. Each cell's lower bound L_i comes from the adversary nearest
// to p_i in its own Mahalanobis metric (game.cc), and pairs below
// kPairSkipRatio of L_i (and of Lhat_j) are skipped; with eigenvalue ratios
// up to 1e4 the Euclidean nearest adversary is often not that one. Every m_i
// and sum_i m_hat_ij must still be the sum over all M N pairs.
// kAllPairs: the pairs themselves take the same route in both sums (the
//   game's shared edges differ from a cell's own by the orientation of the
//   sum, ~1e-16 of the edge terms), the skipped ones add below N
//   kPairSkipRatio = 1.2e-15, and summing N or M terms rounds by ~N eps;
//   1e-13 leaves room for cancelling edge terms in a far cell's central
//   moments. Skipping pairs up to 1e-8 of L_i and Lhat_j instead fails 28
//   of its sums (6e-11 relative in the first).
constexpr double kAllPairs = 1e-13;

TEST(AnisotropicGame, SkippedPairsAreNegligible) {
  for (const unsigned seed : {3u, 11u}) {
    const Case c = RandomCase(40, 12, 0.5, 50.0, seed);
    const GameEvaluation ev = EvaluateGame(c.params, c.state);
    const int M = c.state.M(), N = c.state.N();
    std::vector<GaussianCovariance> cov;
    for (const Mat2& m : c.params.covariance) cov.push_back(GaussianCovariance::FromMatrix(m));
    std::vector<double> mass(M, 0.0), weighted(N, 0.0);
    for (int i = 0; i < M; ++i) {
      for (int j = 0; j < N; ++j) {
        const SitePairIntegrals pair = AnisotropicGaussianSitePairIntegrals(
            ev.cells[i].vertices, c.state.s[j], cov[j], c.state.p[i]);
        mass[i] += pair.m;
        weighted[j] += pair.m_hat;
      }
    }
    for (int i = 0; i < M; ++i) {
      EXPECT_NEAR(ev.mass_p[i], mass[i], kAllPairs * mass[i]) << "seed " << seed << " cell " << i;
    }
    for (int j = 0; j < N; ++j) {
      EXPECT_NEAR(ev.weighted_mass_s[j], weighted[j], kAllPairs * weighted[j])
          << "seed " << seed << " adversary " << j;
    }
    // Some pairs are skipped (the check has something to check).
    EXPECT_LT(ev.pairs.size(), static_cast<std::size_t>(M * N)) << "seed " << seed;
  }
}

// The game's route for each listed pair (central moments when well
// conditioned, else the moments about the site) against the moments about the
// site alone, on a partition like the M = 1000 benchmark's (400 cells about
// one sigma wide, 40 aspect-4 Gaussians at random orientations), for every
// listed pair with s outside its cell. The moments about the site are accurate to ~5e-14 there
// (anisotropic_gaussian_test.cc), so kRouteAgreement is the per-pair contract
// of GameEvaluation::pairs (1e-12 of each quantity's scale). Routing by the
// unwhitened condition without the edge sums' sizes (limit 2000) measured
// 1.55e-11 on these pairs (15 of them above the contract), and the test
// fails on it.
constexpr double kRouteAgreement = 1e-12;

TEST(AnisotropicGame, EveryPairRouteMeetsThePairContract) {
  std::mt19937 rng(5);
  constexpr double kWide = 632.0, kSigma = 10.0;
  std::uniform_real_distribution<double> coord(0.0, kWide);
  std::uniform_real_distribution<double> angle(0.0, M_PI);
  GameParameters params{
      ConvexPolygon({{0, 0}, {kWide, 0}, {kWide, kWide}, {0, kWide}}), 3.0, 1.0, {}};
  GameState state;
  for (int i = 0; i < 400; ++i) state.p.emplace_back(coord(rng), coord(rng));
  for (int j = 0; j < 40; ++j) {
    state.s.emplace_back(coord(rng), coord(rng));
    params.covariance.push_back(Covariance(2.0 * kSigma, 0.5 * kSigma, angle(rng)));
    params.sigma.push_back(kSigma);
  }
  const GameEvaluation ev = EvaluateGame(params, state);
  int compared = 0;
  for (const PairQuantities& listed : ev.pairs) {
    const Points& cell = ev.cells[listed.i].vertices;
    const Vec2& s = state.s[listed.j];
    const Vec2& p = state.p[listed.i];
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(params.covariance[listed.j]);
    const std::optional<SitePairIntegrals> about =
        internal::AnisotropicSitePairAboutPoint(cell, s, cov, p);
    if (!about) continue;  // s inside the cell: the central route is the only one
    const SitePairIntegrals got = AnisotropicGaussianSitePairIntegrals(cell, s, cov, p);
    const double m = about->m, hat = about->m_hat;
    const double r = (p - s).norm();
    const double error = std::max(
        {std::abs(got.m - m) / m,
         (got.first_p - about->first_p).norm() / std::sqrt(m * hat),
         std::abs(got.m_hat - hat) / hat,
         (got.first_s_hat - about->first_s_hat).norm() / (r * hat + hat * std::sqrt(hat / m))});
    EXPECT_LE(error, kRouteAgreement) << "cell " << listed.i << " adversary " << listed.j;
    ++compared;
  }
  EXPECT_GE(compared, 1000);  // measured: 1469 pairs, worst 3.3e-13
}

TEST(AnisotropicGame, CovarianceIsUsed) {
  GameParameters params{Square(), 1.0, 1.0, {20.0}};
  GameState state{{{40, 40}, {110, 40}, {75, 110}}, {{75, 70}}};
  const Eigen::VectorXd iso = GameField(params, state);
  params.covariance = {Covariance(40.0, 10.0, 0.0)};  // same det as sigma = 20
  const Eigen::VectorXd aniso = GameField(params, state);
  EXPECT_GT(Relative(aniso, iso), 0.05);
  // Mirror symmetry about x = 75 survives an axis-aligned covariance.
  EXPECT_NEAR(aniso[0], -aniso[2], 1e-12 * iso.norm());
  EXPECT_NEAR(aniso[1], aniso[3], 1e-12 * iso.norm());
}

TEST(AnisotropicGame, RejectsBadCovariances) {
  const GameState state{{{40, 40}, {110, 40}}, {{75, 70}, {20, 20}}};
  auto message = [&](std::vector<Mat2> covariance) {
    GameParameters params{Square(), 1.0, 1.0, {}};
    params.covariance = std::move(covariance);
    try {
      EvaluateGame(params, state);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  Mat2 bad;
  bad << 100, 200, 200, 100;
  const std::string not_spd = message({Covariance(20, 10, 0.3), bad});
  EXPECT_NE(not_spd.find("adversary 2"), std::string::npos) << not_spd;
  EXPECT_NE(not_spd.find("not positive definite"), std::string::npos) << not_spd;
  const std::string count = message({Covariance(20, 10, 0.3)});
  EXPECT_NE(count.find("covariance has 1 entries but there are 2 adversaries"), std::string::npos)
      << count;
  const std::string tiny = message({Covariance(20, 10, 0.3), Covariance(0.01, 0.005, 0.0)});
  EXPECT_NE(tiny.find("adversary 2"), std::string::npos) << tiny;
  EXPECT_NE(tiny.find("outside the accepted range"), std::string::npos) << tiny;
  const std::string thin = message({Covariance(20, 10, 0.3), Covariance(100, 0.005, 0.0)});
  EXPECT_NE(thin.find("ill-conditioned"), std::string::npos) << thin;
}

}  // namespace
}  // namespace covgame
