// Moments of a Gaussian about a point inside the cell, over cells from
// 1e-3 sigma to 1e3 sigma wide and centres from inside the cell to 40 sigma
// away, against an independent long-double reference: adaptive
// Gauss-Legendre cubature on triangles fanned from the point of the cell
// nearest to s, integrating (q - p)^alpha phi directly (so the reference
// itself never shifts moments and never cancels).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "covgame/game/game.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/integrals/gaussian_moments.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using testing::kExact;
using Real = long double;
using RVec = std::array<Real, 2>;

// The four pair integrals of the game, about the site p:
// [0] \int phi, [1,2] \int (q - p) phi, [3] \int |q - p|^2 phi,
// [4,5] \int (q - s) |q - p|^2 phi.
using Quantities = std::array<Real, 6>;

struct Problem {
  RVec s, p;
  Real sigma;
  Real nearest = 0;  // distance from s to the polygon (0 inside)
};

Quantities Integrand(const Problem& pr, Real x, Real y) {
  const Real wx = x - pr.s[0], wy = y - pr.s[1];
  const Real phi = std::exp(-(wx * wx + wy * wy) / (2 * pr.sigma * pr.sigma));
  const Real ux = x - pr.p[0], uy = y - pr.p[1], u2 = ux * ux + uy * uy;
  return {phi, ux * phi, uy * phi, u2 * phi, wx * u2 * phi, wy * u2 * phi};
}

// 12 x 12 collapsed Gauss-Legendre on triangle (a, b, c): q = a + x (b - a +
// y (c - b)), dq = x |(b - a) x (c - b)| dx dy.
Quantities TriangleRule(const Problem& pr, const RVec& a, const RVec& b, const RVec& c) {
  using Gauss = boost::math::quadrature::gauss<Real, 12>;
  const auto& gx = Gauss::abscissa();
  const auto& gw = Gauss::weights();
  std::vector<std::pair<Real, Real>> nodes;  // on [0, 1]
  for (std::size_t i = 0; i < gx.size(); ++i) {
    nodes.emplace_back(0.5 + 0.5 * gx[i], 0.5 * gw[i]);
    if (gx[i] != 0) nodes.emplace_back(0.5 - 0.5 * gx[i], 0.5 * gw[i]);
  }
  const Real bax = b[0] - a[0], bay = b[1] - a[1], cbx = c[0] - b[0], cby = c[1] - b[1];
  const Real jac = std::abs(bax * cby - bay * cbx);
  Quantities out{};
  for (const auto& [x, wxn] : nodes) {
    for (const auto& [y, wyn] : nodes) {
      const Quantities f = Integrand(pr, a[0] + x * (bax + y * cbx), a[1] + x * (bay + y * cby));
      for (int k = 0; k < 6; ++k) out[k] += wxn * wyn * x * jac * f[k];
    }
  }
  return out;
}

Real Distance(const RVec& q, const RVec& s) { return std::hypot(q[0] - s[0], q[1] - s[1]); }

// Recursive 4-way refinement. A triangle is split while it is wider than a
// sigma and could still hold density above 1e-40 of the density at the
// polygon's point nearest to s (a bound from its distance to s), or while the rule on it and on its
// four children differ by more than 1e-17 of the scale of some quantity (40 ulp of long double:
// tighter would chase rounding). Splitting stops at depth 24.
void Refine(const Problem& pr,
            const RVec& a,
            const RVec& b,
            const RVec& c,
            const Quantities& scale,
            int depth,
            Quantities& total) {
  const Real diam = std::max({Distance(a, b), Distance(b, c), Distance(c, a)});
  // Lower bound on |q - s| over the triangle: distance to the nearest vertex
  // minus the diameter.
  const Real near =
      std::max<Real>(0, std::min({Distance(a, pr.s), Distance(b, pr.s), Distance(c, pr.s)}) - diam);
  const Real z = near / pr.sigma, z0 = pr.nearest / pr.sigma;
  if ((z - z0) * (z + z0) / 2 > 92) return;  // below e^-92 ~ 1e-40 of the largest density
  const RVec ab{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2}, bc{(b[0] + c[0]) / 2, (b[1] + c[1]) / 2},
      ca{(c[0] + a[0]) / 2, (c[1] + a[1]) / 2};
  const bool wide = diam > 4 * pr.sigma;
  if (!wide || depth >= 24) {
    const Quantities whole = TriangleRule(pr, a, b, c);
    Quantities parts{};
    for (const auto& t : {std::array<RVec, 3>{a, ab, ca},
                          std::array<RVec, 3>{ab, b, bc},
                          std::array<RVec, 3>{ca, bc, c},
                          std::array<RVec, 3>{ab, bc, ca}}) {
      const Quantities q = TriangleRule(pr, t[0], t[1], t[2]);
      for (int k = 0; k < 6; ++k) parts[k] += q[k];
    }
    bool converged = true;
    for (int k = 0; k < 6; ++k) {
      if (std::abs(whole[k] - parts[k]) > 1e-17L * scale[k]) converged = false;
    }
    if (converged || depth >= 24) {
      for (int k = 0; k < 6; ++k) total[k] += parts[k];
      return;
    }
  }
  Refine(pr, a, ab, ca, scale, depth + 1, total);
  Refine(pr, ab, b, bc, scale, depth + 1, total);
  Refine(pr, ca, bc, c, scale, depth + 1, total);
  Refine(pr, ab, bc, ca, scale, depth + 1, total);
}

// The polygon clipped to the square of half-width `half` about s
// (Sutherland-Hodgman, in long double so that the new vertices stay on the
// original edges to 1e-19 relative). The original vertices are kept exactly;
// new ones lie on the square, where the density is negligible (see
// Reference).
std::vector<RVec> ClipToSquare(const Points& poly, const Vec2& s, Real half) {
  std::vector<RVec> out;
  for (const Vec2& q : poly) out.push_back({q.x(), q.y()});
  for (int side = 0; side < 4; ++side) {
    const int axis = side / 2;
    const Real sign = side % 2 == 0 ? 1 : -1;
    const Real limit = Real(s[axis]) + sign * half;
    auto in = [&](const RVec& q) { return sign * (limit - q[axis]) >= 0; };
    std::vector<RVec> next;
    const int n = static_cast<int>(out.size());
    for (int k = 0; k < n; ++k) {
      const RVec& a = out[k];
      const RVec& b = out[(k + 1) % n];
      if (in(a)) next.push_back(a);
      if (in(a) != in(b)) {
        const Real t = (limit - a[axis]) / (b[axis] - a[axis]);
        next.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
      }
    }
    out = next;
    if (out.size() < 3) return {};
  }
  return out;
}

// Reference over a convex polygon, fanned from its point nearest to s (s
// itself when inside). The polygon is first clipped to the square of
// half-width nearest + 14 sigma about s: beyond it the density is below
// e^-98 of its largest value on the polygon, and the weights |q - p|^3
// there stay below (2 * 10^3 sigma)^3, so the clipped part is < 1e-32 of
// every quantity. Two passes: the first finds the scale of each
// quantity, the second refines against it.
Quantities Reference(const Points& cell, const Vec2& s, double sigma, const Vec2& p) {
  Problem pr{{s.x(), s.y()}, {p.x(), p.y()}, sigma};
  double nearest = 0.0;
  {
    bool inside_cell = true;
    double best2 = 1e300;
    const int m = static_cast<int>(cell.size());
    for (int e = 0; e < m; ++e) {
      const Vec2 a = cell[e], d = cell[(e + 1) % m] - a;
      if (d.x() * (s.y() - a.y()) - d.y() * (s.x() - a.x()) < 0) inside_cell = false;
      const double t = std::clamp((s - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      best2 = std::min(best2, (a + t * d - s).squaredNorm());
    }
    nearest = inside_cell ? 0.0 : std::sqrt(best2);
  }
  const std::vector<RVec> poly = ClipToSquare(cell, s, nearest + 14.0L * sigma);
  if (poly.empty()) return {};
  const int n = static_cast<int>(poly.size());
  RVec apex{s.x(), s.y()};
  Real best = 1e300L;
  bool inside = true;
  for (int e = 0; e < n; ++e) {
    const RVec a = poly[e], b = poly[(e + 1) % n];
    const Real dx = b[0] - a[0], dy = b[1] - a[1];
    const Real sx = pr.s[0] - a[0], sy = pr.s[1] - a[1];
    if (dx * sy - dy * sx < 0) inside = false;
    const Real t = std::clamp<Real>((sx * dx + sy * dy) / (dx * dx + dy * dy), 0, 1);
    const RVec q{a[0] + t * dx, a[1] + t * dy};
    const Real dist = Distance(q, pr.s);
    if (dist < best) {
      best = dist;
      apex = q;
    }
  }
  if (inside) apex = pr.s;
  pr.nearest = inside ? 0 : best;
  Quantities scale{};
  for (int pass = 0; pass < 2; ++pass) {
    Quantities total{};
    const Quantities refine_scale =
        pass == 0 ? Quantities{1e300L, 1e300L, 1e300L, 1e300L, 1e300L, 1e300L} : scale;
    for (int e = 0; e < n; ++e) {
      const RVec a = poly[e], b = poly[(e + 1) % n];
      const Real area2 = (a[0] - apex[0]) * (b[1] - apex[1]) - (a[1] - apex[1]) * (b[0] - apex[0]);
      if (!(std::abs(area2) > 0)) continue;  // the apex lies on this edge
      Refine(pr, apex, a, b, refine_scale, 0, total);
    }
    // Scale: the quantity itself, floored by the size of its integrand's
    // components (a vector component may vanish by symmetry).
    const Real vec1 = std::hypot(total[1], total[2]), vec2 = std::hypot(total[4], total[5]);
    scale = {std::abs(total[0]), vec1, vec1, std::abs(total[3]), vec2, vec2};
    if (pass == 1) {
      const Real norm = 1 / (2 * boost::math::constants::pi<Real>() * pr.sigma * pr.sigma);
      for (Real& v : total) v *= norm;
      return total;
    }
  }
  return {};
}

// Regular hexagon of width w (circumradius w/2) about the origin, turned a
// little so that no edge is axis-aligned.
Points Hexagon(double w) {
  Points out;
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3 + 0.1;
    out.emplace_back(0.5 * w * std::cos(a), 0.5 * w * std::sin(a));
  }
  return out;
}

// Relative error of the pair quantities against the reference (vectors
// normwise); values that underflow compare in absolute terms.
double RelativeError(double got, Real ref) {
  if (std::abs(ref) < 1e-300L) return std::abs(got - ref) <= 1e-300L ? 0.0 : 1.0;
  return static_cast<double>(std::abs(got - ref) / std::abs(ref));
}
double RelativeError(const Vec2& got, Real rx, Real ry) {
  const Real n = std::hypot(rx, ry);
  const Real e = std::hypot(got.x() - rx, got.y() - ry);
  if (n < 1e-300L) return e <= 1e-300L ? 0.0 : 1.0;
  return static_cast<double>(e / n);
}

struct Case {
  double width;     // of the hexagon, in sigma
  double distance;  // from s to the cell, in sigma (< 0: inside)
  bool at_vertex;   // s beyond a vertex (else beyond an edge, off its middle)
};

std::string Name(const Case& c) {
  return "w=" + std::to_string(c.width) + " d=" + std::to_string(c.distance) +
         (c.at_vertex ? " beyond a vertex" : " beyond an edge");
}

std::vector<Case> Cases() {
  std::vector<Case> out;
  for (double w : {1e-3, 1e-2, 0.1, 1.0, 10.0, 1e3}) {
    for (double d : {-0.3, 0.0, 0.5, 2.0, 5.0, 10.0, 20.0, 30.0, 40.0}) {
      out.push_back({w, d, false});
      if (d == 0.5 || d == 10.0) out.push_back({w, d, true});
    }
  }
  return out;
}

// The centre s for a case (sigma = 1): `distance` beyond edge 0 along its
// outward normal from the point 0.3 of the way along it, or beyond vertex 1
// along the bisector of its outer angle; inside, 0.3 w in from that point.
Vec2 CentreFor(const Case& c, const Points& hex) {
  const Vec2 a = hex[0], b = hex[1];
  if (c.at_vertex) {
    const Vec2 out = b.normalized();  // the hexagon is centred at the origin
    return c.distance < 0 ? Vec2(b - 0.3 * c.width * out) : Vec2(b + c.distance * out);
  }
  const Vec2 edge = b - a;
  const Vec2 normal = Vec2(edge.y(), -edge.x()).normalized();  // outward (counter-clockwise)
  const Vec2 foot = a + 0.3 * edge;
  return c.distance < 0 ? Vec2(foot - 0.3 * c.width * normal) : Vec2(foot + c.distance * normal);
}

// Every pair integral of the game within kExact (1e-12) relative of the
// reference, or 1e-300 absolute once it underflows; the site p sits off the
// cell's centre.
TEST(MomentsAboutPoint, PairIntegralsMatchReferenceAtEveryDistanceAndWidth) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(Name(c));
    const Points hex = Hexagon(c.width);
    const Vec2 p(0.05 * c.width, -0.1 * c.width);
    const Vec2 s = CentreFor(c, hex);
    const SitePairIntegrals got = GaussianSitePairIntegrals(hex, s, 1.0, p);
    const Quantities ref = Reference(hex, s, 1.0, p);
    EXPECT_LE(RelativeError(got.m, ref[0]), kExact) << "mass";
    EXPECT_LE(RelativeError(got.first_p, ref[1], ref[2]), kExact) << "first moment about p";
    EXPECT_LE(RelativeError(got.m_hat, ref[3]), kExact) << "weighted mass";
    EXPECT_LE(RelativeError(got.first_s_hat, ref[4], ref[5]), kExact) << "weighted first moment";
  }
}

// The direct route alone, for every centre outside the cell: it is exact to
// kExact at any distance and width, so sending a pair to it without first
// forming the central moments (the game does so when the pair is predicted
// ill-conditioned, game.cc) changes the cost, never the accuracy.
TEST(MomentsAboutPoint, DirectRouteAloneIsExactForEveryOutsideCentre) {
  int checked = 0;
  for (const Case& c : Cases()) {
    if (c.distance <= 0.0) continue;  // s inside or on the cell: central route only
    SCOPED_TRACE(Name(c));
    const Points hex = Hexagon(c.width);
    const Vec2 p(0.05 * c.width, -0.1 * c.width);
    const Vec2 s = CentreFor(c, hex);
    const std::optional<PolygonMoments> about =
        internal::IsotropicMomentsAboutPoint(hex, s, 1.0, p);
    ASSERT_TRUE(about.has_value());
    const SitePairIntegrals got = internal::SitePairFromAbout(*about, p - s);
    const Quantities ref = Reference(hex, s, 1.0, p);
    EXPECT_LE(RelativeError(got.m, ref[0]), kExact) << "mass";
    EXPECT_LE(RelativeError(got.first_p, ref[1], ref[2]), kExact) << "first moment about p";
    EXPECT_LE(RelativeError(got.m_hat, ref[3]), kExact) << "weighted mass";
    EXPECT_LE(RelativeError(got.first_s_hat, ref[4], ref[5]), kExact) << "weighted first moment";
    ++checked;
  }
  EXPECT_EQ(checked, 6 * 9);  // six widths; seven distances beyond an edge, two beyond a vertex
}

// Rectangles just beyond the centre's side, where the exponent d xi + xi^2/2
// of the nearest-point frame is mostly quadratic (d small) and the chords do
// not move: the moments about the rectangle's centre are products of 1-D
// moments, closed forms in erfc and exp, evaluated in long double. The frame
// quadrature's rule choice must bound the quadratic term too: by growth and
// chord move alone, the 8-point rule took a piece 1.7 sigma wide at
// d = 0.001 (measured 1.1e-11 of the scale in m2xx). Tolerance: the
// quadrature's truncation is below 1e-15 here, so what remains is rounding:
// the chord recurrences lose up to 7e-15 on chords of at least kShortChord
// (moments_about_point.cc), the rest are erf and exp values and sums of about
// 50 terms. So 1e-14 of each order's scale (measured 1.2e-15 on the vector
// path, in m1x; 2.9e-15 on the scalar path, in m2yy of the 0.5 x 0.5 square).
Real OneDimensionalMoment(int k, Real t0, Real t1, Real delta) {
  // \int_t0^t1 (t - delta)^k phi(t) dt, phi the standard normal density, t0 >= 0.
  const Real root2 = std::sqrt(Real(2)), root2pi = std::sqrt(2 * std::acos(Real(-1)));
  const Real f0 = std::exp(-t0 * t0 / 2) / root2pi, f1 = std::exp(-t1 * t1 / 2) / root2pi;
  const Real j0 = (std::erfc(t0 / root2) - std::erfc(t1 / root2)) / 2;
  const Real j1 = f0 - f1;
  const Real j2 = t0 * f0 - t1 * f1 + j0;
  const Real j3 = t0 * t0 * f0 - t1 * t1 * f1 + 2 * j1;
  const std::array<Real, 4> j = {j0, j1, j2, j3};
  const std::array<std::array<Real, 4>, 4> binomial = {
      {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}}};
  Real sum = 0;
  for (int i = 0; i <= k; ++i) sum += binomial[k][i] * j[i] * std::pow(-delta, k - i);
  return sum;
}

TEST(MomentsAboutPoint, RectangleBesideTheCentreMatchesClosedForm) {
  double worst = 0.0;
  std::string where;
  for (const double d : {1e-3, 0.01, 0.1, 0.3, 1.0}) {
    for (const double width : {0.5, 1.0, 1.7, 2.5, 3.4, 6.0}) {
      for (const double height : {0.5, 2.0, 8.0}) {
        const Points rect = {Vec2(d, -0.5 * height),
                             Vec2(d + width, -0.5 * height),
                             Vec2(d + width, 0.5 * height),
                             Vec2(d, 0.5 * height)};
        const Vec2 p(d + 0.5 * width, 0.0);
        const std::optional<PolygonMoments> got =
            internal::IsotropicMomentsAboutPoint(rect, Vec2::Zero(), 1.0, p);
        ASSERT_TRUE(got.has_value());
        std::array<Real, 4> a{}, b{};
        for (int k = 0; k < 4; ++k) {
          a[k] = OneDimensionalMoment(k, d, d + width, p.x());
          // y: the interval [-height/2, height/2] about 0, by symmetry twice
          // its half (odd moments vanish).
          b[k] = k % 2 == 1 ? 0 : 2 * OneDimensionalMoment(k, 0, 0.5 * height, 0);
        }
        const Real m0 = a[0] * b[0];
        const Real spread = (a[2] * b[0] + a[0] * b[2]) / m0;  // E|q - p|^2
        auto check = [&](double value, Real ref, int order, const char* name) {
          const Real scale = m0 * std::pow(spread, Real(order) / 2);
          const double err = static_cast<double>(std::abs(value - ref) / scale);
          if (err > worst) {
            worst = err;
            where = std::string(name) + " d=" + std::to_string(d) +
                    " width=" + std::to_string(width) + " height=" + std::to_string(height);
          }
        };
        check(got->m0, m0, 0, "m0");
        check(got->m1.x(), a[1] * b[0], 1, "m1x");
        check(got->m1.y(), a[0] * b[1], 1, "m1y");
        check(got->m2(0, 0), a[2] * b[0], 2, "m2xx");
        check(got->m2(0, 1), a[1] * b[1], 2, "m2xy");
        check(got->m2(1, 1), a[0] * b[2], 2, "m2yy");
        check(got->m3[0], a[3] * b[0], 3, "m3xxx");
        check(got->m3[1], a[2] * b[1], 3, "m3xxy");
        check(got->m3[2], a[1] * b[2], 3, "m3xyy");
        check(got->m3[3], a[0] * b[3], 3, "m3yyy");
      }
    }
  }
  EXPECT_LE(worst, 1e-14) << where;
}

// A Voronoi cell 260 sigma long and 2 sigma high whose nearest point to s
// is a vertex, so that the frame is turned against the long edge and that
// edge's chord end sweeps the whole Gaussian within 0.04 sigma of depth
// (found by the scenario fuzz target through the cells' mass partition).
TEST(MomentsAboutPoint, LongThinCellTurnedAgainstTheFrame) {
  const Points cell = {Vec2(41.857142857143117, 0.0),
                       Vec2(710.60000000000036, 0.0),
                       Vec2(2860.0100000000007, 22.5),
                       Vec2(45.071428571428442, 22.5)};
  const Vec2 s(45.0, 45.0), p(54.0, 10.0);
  const double sigma = 11.0;
  const SitePairIntegrals got = GaussianSitePairIntegrals(cell, s, sigma, p);
  const Quantities ref = Reference(cell, s, sigma, p);
  EXPECT_LE(RelativeError(got.m, ref[0]), kExact) << "mass";
  EXPECT_LE(RelativeError(got.first_p, ref[1], ref[2]), kExact) << "first moment about p";
  EXPECT_LE(RelativeError(got.m_hat, ref[3]), kExact) << "weighted mass";
  EXPECT_LE(RelativeError(got.first_s_hat, ref[4], ref[5]), kExact) << "weighted first moment";
}

}  // namespace
}  // namespace covgame
