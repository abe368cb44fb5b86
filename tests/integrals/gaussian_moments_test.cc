// Exact Gaussian moments over polygons and segments, checked against an
// independent adaptive Gauss-Kronrod reference in long double.
#include "covgame/integrals/gaussian_moments.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "support/test_util.h"

namespace covgame {
namespace {

using testing::kExact;
using Real = long double;

// Adaptive GK on [a, b] split at the given interior breakpoints, in long
// double to 1e-14 relative per piece: 100x below kExact, and far above the
// floor of Boost's error estimate (~500 ulp), which a tighter request would
// never meet (it would bisect to max depth).
Real Integrate1D(const std::function<Real(Real)>& f, Real a, Real b, std::vector<Real> breaks) {
  breaks.push_back(a);
  breaks.push_back(b);
  std::sort(breaks.begin(), breaks.end());
  Real total = 0;
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    const Real lo = std::max(a, breaks[k]), hi = std::min(b, breaks[k + 1]);
    if (!(hi > lo)) continue;
    total += boost::math::quadrature::gauss_kronrod<Real, 31>::integrate(f, lo, hi, 12, 1e-14L);
  }
  return total;
}

// Breakpoints that resolve a Gaussian of width sigma centred at c.
std::vector<Real> GaussianBreaks(Real c, Real sigma) {
  std::vector<Real> out;
  for (Real k : {0.0L, 0.5L, 1.0L, 2.0L, 4.0L, 8.0L, 16.0L, 32.0L}) {
    out.push_back(c + k * sigma);
    out.push_back(c - k * sigma);
  }
  return out;
}

// \int_a^b t^k e^{-t^2/2} dt for k = 0..3 in long double. J0 uses erfc on
// the side of the tail so that a far-tail interval keeps its relative
// precision; J1..J3 follow from integration by parts.
std::array<Real, 4> TruncatedGaussianMoments(Real a, Real b) {
  const Real rt2 = std::sqrt(Real(2));
  const Real half_sqrt_pi_2 = std::sqrt(boost::math::constants::pi<Real>() / 2);
  Real j0;
  if (a >= 0) {
    j0 = half_sqrt_pi_2 * (std::erfc(a / rt2) - std::erfc(b / rt2));
  } else if (b <= 0) {
    j0 = half_sqrt_pi_2 * (std::erfc(-b / rt2) - std::erfc(-a / rt2));
  } else {
    j0 = half_sqrt_pi_2 * (std::erf(b / rt2) - std::erf(a / rt2));
  }
  const Real ea = std::exp(-a * a / 2), eb = std::exp(-b * b / 2);
  const Real j1 = ea - eb;
  return {j0, j1, a * ea - b * eb + j0, a * a * ea - b * b * eb + 2 * j1};
}

// Reference central moments C[a][b] = \int_V u^a v^b phi, (u, v) = q - s,
// a + b <= 3, over a convex polygon. Iterated integral: the inner integral in
// v between the polygon's lower and upper chains is closed-form (above); the
// outer one in u is adaptive Gauss-Kronrod split at every vertex abscissa and
// at s +- k sigma. This is a different route from the library's (Owen's T
// triangles plus divergence theorem), so agreement checks both.
using CentralTable = std::array<std::array<Real, 4>, 4>;
CentralTable ReferenceCentralMoments(const Points& poly, const Vec2& s, double sigma) {
  const Real sig = sigma, sx = s.x(), sy = s.y();
  Real xmin = poly[0].x(), xmax = poly[0].x();
  std::vector<Real> xbreaks = GaussianBreaks(sx, sig);
  for (const Vec2& v : poly) {
    xmin = std::min<Real>(xmin, v.x());
    xmax = std::max<Real>(xmax, v.x());
    xbreaks.push_back(v.x());
  }
  const int n = static_cast<int>(poly.size());
  auto y_range = [&](Real x, Real& lo, Real& hi) {
    lo = 1e300L;
    hi = -1e300L;
    for (int e = 0; e < n; ++e) {
      const Vec2& a = poly[e];
      const Vec2& b = poly[(e + 1) % n];
      const Real xa = a.x(), xb = b.x();
      if ((x < std::min(xa, xb)) || (x > std::max(xa, xb))) continue;
      if (xa == xb) {
        lo = std::min<Real>(lo, std::min<Real>(a.y(), b.y()));
        hi = std::max<Real>(hi, std::max<Real>(a.y(), b.y()));
        continue;
      }
      const Real t = (x - xa) / (xb - xa);
      const Real y = a.y() + t * (Real(b.y()) - a.y());
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  };
  const Real norm = 1.0L / (2.0L * boost::math::constants::pi<Real>() * sig * sig);
  CentralTable out{};
  for (int pa = 0; pa <= 3; ++pa) {
    for (int pb = 0; pa + pb <= 3; ++pb) {
      auto outer = [&](Real x) -> Real {
        Real lo, hi;
        y_range(x, lo, hi);
        if (!(hi > lo)) return 0;
        const Real u = x - sx;
        const Real ex = std::exp(-u * u / (2 * sig * sig));
        if (ex == 0) return 0;
        const Real a = (lo - sy) / sig, b = (hi - sy) / sig;
        Real jb;
        if (b - a < 1) {
          // Short interval: the closed forms cancel (J2 ~ (b-a)^3 from O(b-a)
          // terms). The integrand is entire, so 20-point Gauss-Legendre on a
          // standardised interval of length < 1 has error below
          // (b-a)^41 max|f^(40)| / (41 (40!)^3 / (40!)...) ~ 1e-40: exact here.
          jb = boost::math::quadrature::gauss<Real, 20>::integrate(
              [&](Real t) { return std::pow(t, pb) * std::exp(-t * t / 2); }, a, b);
        } else {
          jb = TruncatedGaussianMoments(a, b)[pb];
        }
        return std::pow(u, pa) * ex * std::pow(sig, pb + 1) * jb;
      };
      out[pa][pb] = norm * Integrate1D(outer, xmin, xmax, xbreaks);
    }
  }
  return out;
}

// The four pair integrals of the game for an agent at p.
struct PairValues {
  double mass;          // \int phi
  Vec2 first;           // \int q phi
  double weighted;      // \int |q-p|^2 phi
  Vec2 weighted_first;  // \int q |q-p|^2 phi
};

PairValues FromMoments(const PolygonMoments& m, const Vec2& s, const Vec2& p) {
  const Vec2 r = p - s;
  PairValues v;
  v.mass = m.m0;
  v.first = s * m.m0 + m.m1;
  v.weighted = m.m2.trace() - 2.0 * r.dot(m.m1) + r.squaredNorm() * m.m0;
  const Vec2 w_w2(m.m3(0) + m.m3(2), m.m3(1) + m.m3(3));
  const Vec2 about_s = w_w2 - 2.0 * m.m2 * r + r.squaredNorm() * m.m1;
  v.weighted_first = s * v.weighted + about_s;
  return v;
}

// The four pair integrals from the reference central moments, combined in
// long double: with w = q - s and r = p - s, |q - p|^2 = |w|^2 - 2 r.w + |r|^2.
PairValues Reference(const Points& poly, const Vec2& s, double sigma, const Vec2& p) {
  const CentralTable c = ReferenceCentralMoments(poly, s, sigma);
  const Real sx = s.x(), sy = s.y(), rx = Real(p.x()) - sx, ry = Real(p.y()) - sy;
  const Real r2 = rx * rx + ry * ry;
  const Real mass = c[0][0];
  const Real w = c[2][0] + c[0][2] - 2 * (rx * c[1][0] + ry * c[0][1]) + r2 * mass;
  const Real about_x = c[3][0] + c[1][2] - 2 * (c[2][0] * rx + c[1][1] * ry) + r2 * c[1][0];
  const Real about_y = c[2][1] + c[0][3] - 2 * (c[1][1] * rx + c[0][2] * ry) + r2 * c[0][1];
  PairValues v;
  v.mass = static_cast<double>(mass);
  v.first =
      Vec2(static_cast<double>(sx * mass + c[1][0]), static_cast<double>(sy * mass + c[0][1]));
  v.weighted = static_cast<double>(w);
  v.weighted_first =
      Vec2(static_cast<double>(sx * w + about_x), static_cast<double>(sy * w + about_y));
  return v;
}

// Values below this are "underflowed": compared in absolute terms.
constexpr double kUnderflow = 1e-300;

::testing::AssertionResult Close(double actual,
                                 double expected,
                                 double tol,
                                 const std::string& what) {
  const double err = std::abs(actual - expected);
  if (std::abs(expected) < kUnderflow && err <= kUnderflow) return ::testing::AssertionSuccess();
  if (err <= tol * std::abs(expected)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": actual " << actual << " expected " << expected
                                       << " rel error " << err / std::abs(expected);
}

::testing::AssertionResult CloseVec(const Vec2& actual,
                                    const Vec2& expected,
                                    double tol,
                                    const std::string& what) {
  const double err = (actual - expected).norm();
  if (expected.norm() < kUnderflow && err <= kUnderflow) return ::testing::AssertionSuccess();
  if (err <= tol * expected.norm()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": actual (" << actual.transpose() << ") expected (" << expected.transpose()
         << ") rel error " << err / expected.norm();
}

// A convex pentagon of diameter about 1.2 in the unit square.
Points Pentagon() {
  return {Vec2(0.1, 0.05), Vec2(0.9, 0.2), Vec2(1.0, 0.7), Vec2(0.5, 1.0), Vec2(0.05, 0.6)};
}

struct CentreCase {
  std::string name;
  Vec2 s;
};

std::vector<CentreCase> Centres() {
  const Points poly = Pentagon();
  const Vec2 edge_mid = 0.5 * (poly[1] + poly[2]);
  // A point on the line of edge 0 beyond its end (outside the polygon).
  const Vec2 edge_line_outside = poly[1] + 0.5 * (poly[1] - poly[0]);
  return {{"inside", Vec2(0.5, 0.5)},
          {"inside_near_vertex", Vec2(0.12, 0.08)},
          {"on_edge", edge_mid},
          {"on_edge_line_outside", edge_line_outside},
          {"at_vertex", poly[3]},
          {"outside_near", Vec2(1.1, 0.95)},
          {"outside_far", Vec2(2.0, -0.5)}};
}

class PolygonMomentsAccuracy : public ::testing::TestWithParam<double> {};

// The accuracy matrix: sigma from 1e-3 to 1e3 times the diameter,
// centre inside, outside, on an edge line and at a vertex; every pair
// integral of the game within kExact (1e-12) relative, or 1e-300 absolute.
TEST_P(PolygonMomentsAccuracy, MatchesAdaptiveReference) {
  const Points poly = Pentagon();
  const double diameter = (poly[0] - poly[3]).norm();  // ~0.98; scale only
  const double sigma = GetParam() * diameter;
  const Vec2 p(0.45, 0.5);
  for (const CentreCase& c : Centres()) {
    SCOPED_TRACE(c.name + " sigma/D=" + std::to_string(GetParam()));
    const PairValues got = FromMoments(GaussianPolygonMoments(poly, c.s, sigma), c.s, p);
    const PairValues ref = Reference(poly, c.s, sigma, p);
    EXPECT_TRUE(Close(got.mass, ref.mass, kExact, "mass"));
    EXPECT_TRUE(CloseVec(got.first, ref.first, kExact, "first moment"));
    EXPECT_TRUE(Close(got.weighted, ref.weighted, kExact, "weighted mass"));
    EXPECT_TRUE(CloseVec(got.weighted_first, ref.weighted_first, kExact, "weighted first"));
  }
}

INSTANTIATE_TEST_SUITE_P(SigmaRange,
                         PolygonMomentsAccuracy,
                         ::testing::Values(1e-3, 1e-2, 0.05, 0.2, 1.0, 5.0, 100.0, 1e3));

// Central moments themselves (orders 2 and 3) at a few cases, compared at the
// scale of each tensor.
TEST(PolygonMoments, CentralMomentsMatchReference) {
  const Points poly = Pentagon();
  for (double sigma : {0.05, 0.4, 3.0}) {
    for (const CentreCase& c : Centres()) {
      SCOPED_TRACE(c.name + " sigma=" + std::to_string(sigma));
      const PolygonMoments m = GaussianPolygonMoments(poly, c.s, sigma);
      const CentralTable r = ReferenceCentralMoments(poly, c.s, sigma);
      Eigen::Matrix2d m2;
      auto d = [](Real x) { return static_cast<double>(x); };
      m2 << d(r[2][0]), d(r[1][1]), d(r[1][1]), d(r[0][2]);
      const Eigen::Vector4d m3{d(r[3][0]), d(r[2][1]), d(r[1][2]), d(r[0][3])};
      if (m2.cwiseAbs().maxCoeff() < kUnderflow) continue;
      EXPECT_TRUE(testing::CompareMatrices(m.m2, m2, kExact));
      // Third moments can vanish by symmetry, so they are compared at a
      // scale that cannot: (tr M2)^{3/2} / sqrt(M0), a lower bound (Hoelder)
      // on the absolute moment \int |q - s|^3 phi that bounds every entry.
      const double scale3 = std::pow(m2.trace(), 1.5) / std::sqrt(m.m0);
      EXPECT_LE((m.m3 - m3).cwiseAbs().maxCoeff(), kExact * scale3)
          << "m3 " << m.m3.transpose() << " vs " << m3.transpose();
    }
  }
}

// Orientation does not matter: the result is for the unsigned region.
TEST(PolygonMoments, OrientationIndependent) {
  Points poly = Pentagon();
  const Vec2 s(0.3, 0.4);
  const PolygonMoments a = GaussianPolygonMoments(poly, s, 0.3);
  std::reverse(poly.begin(), poly.end());
  const PolygonMoments b = GaussianPolygonMoments(poly, s, 0.3);
  EXPECT_NEAR(a.m0, b.m0, 1e-15);
  EXPECT_TRUE(testing::CompareMatrices(a.m2, b.m2, 1e-14));
}

// Partition property: four quadrant squares around the centre each hold a
// quarter of the mass of the big square, with mirrored first moments.
TEST(PolygonMoments, SymmetricQuadrants) {
  const double sigma = 0.7, L = 2.0;
  const Vec2 s(0.0, 0.0);
  const std::array<Points, 4> quads = {Points{Vec2(0, 0), Vec2(L, 0), Vec2(L, L), Vec2(0, L)},
                                       Points{Vec2(-L, 0), Vec2(0, 0), Vec2(0, L), Vec2(-L, L)},
                                       Points{Vec2(-L, -L), Vec2(0, -L), Vec2(0, 0), Vec2(-L, 0)},
                                       Points{Vec2(0, -L), Vec2(L, -L), Vec2(L, 0), Vec2(0, 0)}};
  const Points big = {Vec2(-L, -L), Vec2(L, -L), Vec2(L, L), Vec2(-L, L)};
  const PolygonMoments whole = GaussianPolygonMoments(big, s, sigma);
  // Exact mass of the big square: erf(L/(sigma sqrt2))^2.
  const double e = std::erf(L / (sigma * std::sqrt(2.0)));
  EXPECT_NEAR(whole.m0, e * e, 1e-15);
  double sum = 0.0;
  for (const Points& q : quads) {
    const PolygonMoments m = GaussianPolygonMoments(q, s, sigma);
    EXPECT_NEAR(m.m0, 0.25 * e * e, 1e-15);
    EXPECT_NEAR(std::abs(m.m1.x()), std::abs(m.m1.y()), 1e-15);
    sum += m.m0;
  }
  EXPECT_NEAR(sum, whole.m0, 1e-15);
}

// Segment line integrals against 1-D adaptive quadrature along the segment.
TEST(SegmentIntegrals, MatchAdaptiveReference) {
  const std::vector<std::pair<Vec2, Vec2>> segments = {
      {Vec2(0.1, 0.2), Vec2(0.9, 0.4)},
      {Vec2(-0.5, 0.0), Vec2(0.5, 0.0)},   // through the centre
      {Vec2(2.0, 1.0), Vec2(2.5, 1.5)},    // far
      {Vec2(0.0, 0.3), Vec2(0.0, 0.3001)}  // short
  };
  const Vec2 s(0.0, 0.0);
  for (double sigma : {0.01, 0.3, 2.0, 500.0}) {
    for (const auto& segment : segments) {
      // Named copies, not a structured binding: clang 14 (the sanitizer
      // build) cannot capture a structured binding in a lambda.
      const Vec2 a = segment.first;
      const Vec2 b = segment.second;
      SCOPED_TRACE("sigma=" + std::to_string(sigma));
      const SegmentIntegrals got = GaussianSegmentIntegrals(a, b, s, sigma);
      const Real len = (b - a).norm();
      auto along = [&](const std::function<Real(Real, Real)>& g) {
        auto f = [&](Real t) {
          const Real x = a.x() + t * (Real(b.x()) - a.x());
          const Real y = a.y() + t * (Real(b.y()) - a.y());
          const Real sg = sigma;
          return g(x, y) * std::exp(-(x * x + y * y) / (2 * sg * sg)) /
                 (2 * boost::math::constants::pi<Real>() * sg * sg) * len;
        };
        std::vector<Real> breaks;
        for (int k = 1; k < 64; ++k) breaks.push_back(Real(k) / 64);
        return static_cast<double>(Integrate1D(f, 0, 1, breaks));
      };
      const double l0 = along([](Real, Real) { return 1.0L; });
      EXPECT_TRUE(Close(got.l0, l0, kExact, "l0"));
      const Vec2 l1(along([](Real x, Real) { return x; }), along([](Real, Real y) { return y; }));
      // l1 is compared at its natural scale l0 * max|q - s| (it vanishes by
      // symmetry for the segment through the centre).
      const double reach = std::max((a - s).norm(), (b - s).norm());
      EXPECT_LE((got.l1 - l1).norm(), kExact * l0 * reach)
          << "l1 " << got.l1.transpose() << " vs " << l1.transpose();
      Eigen::Matrix2d l2;
      l2(0, 0) = along([](Real x, Real) { return x * x; });
      l2(0, 1) = l2(1, 0) = along([](Real x, Real y) { return x * y; });
      l2(1, 1) = along([](Real, Real y) { return y * y; });
      if (l2.cwiseAbs().maxCoeff() > kUnderflow) {
        EXPECT_TRUE(testing::CompareMatrices(got.l2, l2, kExact));
      }
    }
  }
}

// The half-plane bound really bounds the mass.
TEST(PolygonMoments, MassUpperBoundHolds) {
  const Points poly = Pentagon();
  for (double sigma : {0.01, 0.1, 1.0}) {
    for (const CentreCase& c : Centres()) {
      const double m = GaussianPolygonMoments(poly, c.s, sigma).m0;
      EXPECT_LE(m, GaussianMassUpperBound(poly, c.s, sigma) * (1 + 1e-14)) << c.name;
    }
  }
}

// A sliver 1.1 long and 3e-6 wide at 1.3e6 from the origin, containing its
// centre (sigma = 1.1e-6): its shoelace about the origin rounds to the wrong
// sign (products of 1e6-sized coordinates err by ~1e-4, the area is 1.6e-6),
// which once made the bound take the centre for outside and drop to 0.23
// while the mass is 0.58.
TEST(PolygonMoments, MassUpperBoundHoldsForAFarSliver) {
  const Points poly = {{-817361.13367558492, -998804.19564522337},
                       {-817361.17319365044, -998804.18937444},
                       {-817362.02595498087, -998804.05406578735},
                       {-817362.26619984885, -998804.01594886475}};
  const Vec2 s(-817361.76845501852, -998804.09492464154);
  const double sigma = 1.146693635536303e-06;
  const double m = GaussianPolygonMoments(poly, s, sigma).m0;
  EXPECT_GT(m, 0.5);
  EXPECT_LE(m, GaussianMassUpperBound(poly, s, sigma));
  const Points reversed(poly.rbegin(), poly.rend());
  EXPECT_EQ(GaussianMassUpperBound(reversed, s, sigma), GaussianMassUpperBound(poly, s, sigma));
}

// Triangles up to 1e6 sigma long and 1e-10..1e-18 of that wide, lying across
// or near the centre, in random directions and at offsets up to 1e6 sigma
// from the origin. Their second moments are >= 0 and at most ~ the width, so
// an error of eps times the length (the rounding of an edge's distance from
// the centre computed as a - (u . a) u, with |a| ~ the length) made them
// negative for about 2 % of them; an area summed without compensation got the
// orientation of a few wrong. The moments are sums of O(1) edge terms exact to
// a few ulp, so 1e-14 (~50 ulp) bounds their rounding.
TEST(PolygonMoments, SliverSecondMomentsAreNonNegative) {
  constexpr double kSliverRounding = 1e-14;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int it = 0; it < 3000; ++it) {
    const double length = std::pow(10.0, 6.0 * unit(rng));
    const double width = length * std::pow(10.0, -10.0 - 8.0 * unit(rng));
    const double offset = std::pow(10.0, 7.0 * unit(rng) - 1.0);
    const Vec2 o(offset * (2 * unit(rng) - 1), offset * (2 * unit(rng) - 1));
    const double angle = 6.28 * unit(rng);
    const Vec2 e(std::cos(angle), std::sin(angle)), n(-e.y(), e.x());
    const Points triangle = {o, o + length * e, o + 0.5 * length * e + width * n};
    Vec2 s = o + unit(rng) * length * e + 3.0 * (unit(rng) - 0.5) * width * n;
    if (unit(rng) < 0.3) s += 3.0 * unit(rng) * n;
    for (const Points& polygon : {triangle, Points(triangle.rbegin(), triangle.rend())}) {
      const PolygonMoments m = GaussianPolygonMoments(polygon, s, 1.0);
      ASSERT_GE(m.m2(0, 0), -kSliverRounding) << "triangle " << it;
      ASSERT_GE(m.m2(1, 1), -kSliverRounding) << "triangle " << it;
      ASSERT_GE(m.m0, 0.0);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6000);
}

// EdgeSumSizes: the moments are the same with and without them (bit for
// bit); each size bounds its order's moments (triangle inequality over the
// edge sums); near the centre the edge terms do not cancel, so the sizes stay
// within a small factor of the moments; for a small cell far from the centre
// they cancel, and the sizes exceed the moments by orders of magnitude (what
// the anisotropic route choice counts, anisotropic_gaussian.cc).
TEST(PolygonMoments, EdgeSumSizesBoundTheMomentsAndShowCancellation) {
  auto sizes_of = [](const Points& polygon, const Vec2& s, PolygonMoments& moments) {
    internal::EdgeTermSource plain;
    internal::EdgeSumSizes sizes;
    moments = internal::GaussianPolygonMoments(polygon, s, 1.0, plain, sizes);
    const PolygonMoments alone = GaussianPolygonMoments(polygon, s, 1.0);
    EXPECT_EQ(moments.m0, alone.m0);
    EXPECT_EQ(moments.m1, alone.m1);
    EXPECT_EQ(moments.m2, alone.m2);
    EXPECT_EQ(moments.m3, alone.m3);
    EXPECT_GE(sizes.order[0], moments.m0);
    EXPECT_GE(sizes.order[1], moments.m1.norm());
    EXPECT_GE(sizes.order[2], moments.m2.norm());
    EXPECT_GE(sizes.order[3], moments.m3.norm() / 2.0);  // m3 holds 4 of the 8 entries
    return sizes;
  };
  PolygonMoments m;
  const Points around = {{-1.5, -1.0}, {2.0, -1.2}, {1.8, 1.6}, {-1.2, 1.4}};
  const internal::EdgeSumSizes near = sizes_of(around, Vec2(0.1, 0.2), m);
  EXPECT_LE(near.order[0], 4.0 * m.m0);
  // A square of side 0.003 at distance 4: opposite edges see nearly the
  // same density (4 x 0.003 = 0.012 e-folds apart), and the sums keep
  // 1/167 (order 0) to 1/375 (order 3) of their sizes.
  const Points far_cell = {{4.0, 0.0}, {4.003, 0.0}, {4.003, 0.003}, {4.0, 0.003}};
  const internal::EdgeSumSizes far = sizes_of(far_cell, Vec2::Zero(), m);
  EXPECT_GE(far.order[0], 100.0 * m.m0);
  EXPECT_GE(far.order[1], 100.0 * m.m1.norm());
  EXPECT_GE(far.order[2], 100.0 * m.m2.norm());
  EXPECT_GE(far.order[3], 100.0 * m.m3.norm());
}

TEST(PolygonMoments, RejectsBadSigma) {
  EXPECT_THROW(GaussianPolygonMoments(Pentagon(), Vec2(0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(GaussianPolygonMoments(Pentagon(), Vec2(0, 0), -1.0), std::invalid_argument);
  EXPECT_THROW(GaussianPolygonMoments(Pentagon(), Vec2(0, 0), std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace covgame
