// Exact moments of an isotropic Gaussian over a convex polygon.
//
// Everything is computed in the standardised frame z = (q - s) / sigma, where
// the density is the standard bivariate normal psi2(z) = exp(-|z|^2/2) / (2 pi)
// and dq phi(q) = dz psi2(z). With K_alpha = \int_{V'} z^alpha psi2 dz the
// central moments are M_alpha = sigma^{|alpha|} K_alpha.
//
// Mass K_0 (docs/derivations.md, "Gaussian moments over a polygon").
//   Fan the polygon from the origin into signed triangles (O, A_e, B_e), one
//   per edge e. In the frame of edge e, the foot of the perpendicular from O is
//   at distance h_e and the endpoints at arc positions tau_A < tau_B, so the
//   triangle is a difference of two right triangles with a vertex at O,
//     tri_e = V(h, tau_B / h) - V(h, tau_A / h),
//   with V(h, a) = mass of the triangle (0,0), (h,0), (h, a h)
//                = atan(a) / (2 pi) - T(h, a)              (Owen's T).
//   * near regime (origin inside the polygon, or within kFarDistance of it):
//     K_0 = sum_e sign(h_e) tri_e. Inside, every term is positive.
//   * far regime: the atan parts add up to the winding number (0), so
//     K_0 = -sum_e sign(h_e) B_e, where B_e = T(h, tau_B/h) - T(h, tau_A/h)
//     is the mass beyond edge e inside its wedge. B_e is a positive integral,
//       B = (1/2pi) \int_{tau_A}^{tau_B} h exp(-(h^2+tau^2)/2) / (h^2+tau^2) dtau,
//     evaluated from T values when that loses at most a factor 2 to
//     cancellation, and otherwise by Gauss-Legendre panels of the positive
//     integrand with an a priori error bound (1e-15 relative to the integral).
// Higher moments (divergence theorem with grad psi2 = -z psi2):
//   K_a   = -sum_e n_a E0_e,
//   K_ab  = delta_ab K_0 - sum_e n_b E1_{e,a},
//   K_abc = delta_ac K_b + delta_bc K_a - sum_e n_c E2_{e,ab},
//   E0 = \int_e psi2 dl, E1 = \int_e z psi2 dl, E2 = \int_e z z^T psi2 dl
//   (closed forms in erf and exp; see StandardEdgeIntegrals).
// Small polygons (every vertex within kTaylorRadius of the origin): the
//   identities above subtract O(K_0) terms to get O(R^2 K_0) moments, so
//   instead psi2 is replaced by its Taylor series in |z|^2 (truncation error
//   below 1e-17 relative) and the polynomial moments are integrated exactly
//   over the fan triangles.
//
// Condition: away from the small-polygon regime the relative error is a few
// eps times kappa, with kappa ~ 1 for a centre inside the cell and
// kappa ~ 1 / (d w) for a cell of width w at distance d >= 1 (both in sigma
// units). Cells thinner than ~1e-3 sigma at a distance of a few sigma lose
// accuracy accordingly.

#include "covgame/integrals/gaussian_moments.h"

#include <algorithm>
#include <array>
#include <boost/container/small_vector.hpp>
#include <boost/math/constants/constants.hpp>
#include <boost/math/policies/policy.hpp>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/special_functions/owens_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "internal/vector_math.h"

namespace covgame {
namespace {

// Double precision throughout: Boost's default promotes double to long
// double, which is about 5x slower and not needed at the accuracy we target.
using NoPromote = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

constexpr double kPi = boost::math::constants::pi<double>();
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSqrt2 = boost::math::constants::root_two<double>();
constexpr double kSqrtHalfPi = 1.2533141373155002512;  // sqrt(pi / 2)

// Distance (sigma units) beyond which the far-regime formula is used for the
// mass. At d >= 1 the fan triangles' O(angle) masses would cancel down to an
// O(exp(-d^2/2)) result; the beyond-edge masses do not.
constexpr double kFarDistance = 1.0;
// Polygons whose vertices all lie within this radius (sigma units) of the
// centre use the Taylor regime. With R = 0.6 the m-th term is bounded by
// (R^2/2)^m / m!, and (0.18)^15 / 15! < 1e-23, so kTaylorTerms terms leave a
// truncation error far below double rounding. The radius is that large
// because the divergence-theorem route loses ~1/R^2 digits for third
// moments of a small polygon (measured: 1e-11 relative at R ~ 0.5).
constexpr double kTaylorRadius = 0.6;
constexpr int kTaylorTerms = 15;
// x = h^2/2 below which V(h, a) (|a| <= 1) uses its incomplete-gamma series;
// above it atan(a)/2pi - T(h,a) loses at most 1/(1 - exp(-x)) ~ 2.5x.
constexpr double kVSeriesMaxX = 0.5;
// Polygons with up to this many vertices keep their scratch arrays on the
// stack (Voronoi cells have about 6 on average).
constexpr std::size_t kInlineVertices = 16;

double OwensT(double h, double a) { return boost::math::owens_t(h, a, NoPromote()); }
// The C library's erf and erfc (glibc: within a few ulp, and twice as fast
// as Boost's, measured); the accuracy test of this file covers them.
double Erf(double x) { return std::erf(x); }
double Erfc(double x) { return std::erfc(x); }

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// a x b to a few ulp of the result (Kahan's fma algorithm: the products are
// split exactly into value and rounding error). Cross(a, b) errs by
// eps |a| |b|, which is eps |a| in the distance Cross(a, b) / |b - a| of the
// origin from the line ab: for a long edge passing near the origin, whose ends
// are R sigma away, that is eps R, more than a thin cell's width.
double AccurateCross(const Vec2& a, const Vec2& b) {
  const double q = a.y() * b.x();
  const double q_error = std::fma(a.y(), b.x(), -q);  // a.y b.x - q, exactly
  const double p_minus_q = std::fma(a.x(), b.y(), -q);
  return p_minus_q - q_error;
}

// Signed distance n . a of the origin from the line of edge a -> b (unit
// normal n, length |b - a|). n . a errs by ~eps |a|; when the line passes
// much closer to the origin than a (|h| < |a| / 4), the accurate cross
// product, ~3 ulp of h, is used instead.
double EdgeLineOffset(const Vec2& a, const Vec2& b, const Vec2& normal, double length) {
  const double h = normal.dot(a);
  return 16.0 * h * h < a.squaredNorm() ? AccurateCross(a, b) / length : h;
}

// Twice the signed area of the polygon z, with its sign right even when the
// area is far below the rounding of the shoelace terms (a sliver R sigma
// long: the terms are ~R^2 and their rounding eps R^2): each product is split
// exactly into value and error with fma, and the 4n parts are added with
// Neumaier's compensation, so the error is ~eps |area| + n eps^2 R^2.
// The plain shoelace sum is used when it is certainly far from 0: its
// rounding is at most (n + 2) eps sum |p| + |q| (each product, each
// difference and n additions), so beyond 4 n eps times that sum its sign is
// right, and only the sign and zero-ness are used. Only slivers pay for the
// compensated sum (std::fma is a library call on baseline x86-64).
template <class Polygon>
double TwiceSignedArea(const Polygon& z) {
  const std::size_t n = z.size();
  double plain = 0.0, magnitude = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = z[k];
    const Vec2& b = z[(k + 1) % n];
    const double p = a.x() * b.y(), q = a.y() * b.x();
    plain += p - q;
    magnitude += std::abs(p) + std::abs(q);
  }
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  if (std::abs(plain) > 4.0 * static_cast<double>(n) * kEps * magnitude) return plain;
  double sum = 0.0, compensation = 0.0;
  auto add = [&](double x) {
    const double t = sum + x;
    compensation += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = z[k];
    const Vec2& b = z[(k + 1) % n];
    const double p = a.x() * b.y(), q = a.y() * b.x();
    add(p);
    add(std::fma(a.x(), b.y(), -p));
    add(-q);
    add(-std::fma(a.y(), b.x(), -q));
  }
  return sum + compensation;
}

// V(h, a) for h > 0, |a| <= 1 and x = h^2/2 small: Owen's series
//   V = (1/2pi) sum_j (-1)^j a^{2j+1} / (2j+1) P(j+1, x),
// with P the regularised lower incomplete gamma function, computed top-down
// (P(j, x) = P(j+1, x) + e^{-x} x^j / j!, a sum of positive terms).
double VSeries(double h, double a) {
  constexpr int kTerms = 22;  // x <= 0.5: x^22/22! ~ 2e-28, below rounding
  const double x = 0.5 * h * h;
  const double ex = std::exp(-x);
  // Poisson weights w_k = e^{-x} x^k / k!, k = 0..kTerms.
  std::array<double, kTerms + 2> w{};
  w[0] = ex;
  for (int k = 1; k <= kTerms + 1; ++k) w[k] = w[k - 1] * x / k;
  // P(kTerms+1, x) ~ tail sum starting at w[kTerms+1]; the remainder beyond
  // is below w[kTerms+1] * x / (kTerms + 2), negligible.
  std::array<double, kTerms + 1> p{};  // p[j] = P(j+1, x)
  double tail = w[kTerms + 1] * (1.0 + x / (kTerms + 2));
  for (int j = kTerms; j >= 0; --j) {
    p[j] = tail;
    tail += w[j];
  }
  // For j = 0 use -expm1(-x) directly for full accuracy at tiny x.
  p[0] = -std::expm1(-x);
  const double a2 = a * a;
  double apow = a;
  double sum = 0.0;
  for (int j = 0; j <= kTerms; ++j) {
    const double term = apow * p[j] / (2 * j + 1);
    sum += (j % 2 == 0) ? term : -term;
    apow *= a2;
  }
  return sum / kTwoPi;
}

double OwensTInRightTriangle(double h, double a);

// V(h, a): standard-normal mass of the right triangle (0,0), (h,0), (h, a h),
// for h >= 0 (odd in a).
double RightTriangleMass(double h, double a) {
  if (h == 0.0 || a == 0.0) return 0.0;
  if (a < 0.0) return -RightTriangleMass(h, -a);
  if (a > 1.0) {
    // Rectangle [0,h] x [0,t] minus the triangle (0,0), (0,t), (h,t), which is
    // V(t, 1/a) after reflection; t = a h.
    const double t = a * h;
    if (!std::isfinite(t)) {
      // a h overflowed: the triangle is the half-strip 0 < x < h, y > 0.
      return 0.25 * Erf(h / kSqrt2);
    }
    std::array<double, 2> x = {h / kSqrt2, t / kSqrt2};
    internal::ErfBatch(x.data(), x.data(), 2);
    return 0.25 * x[0] * x[1] - RightTriangleMass(t, 1.0 / a);
  }
  if (0.5 * h * h < kVSeriesMaxX) return VSeries(h, a);
  return std::atan(a) / kTwoPi - OwensTInRightTriangle(h, a);
}

// Signed mass of triangle (O, F + tau_a u, F + tau_b u) with |F| = h >= 0.
double FanTriangleMass(double h, double tau_a, double tau_b) {
  if (h == 0.0) return 0.0;
  return RightTriangleMass(h, tau_b / h) - RightTriangleMass(h, tau_a / h);
}

// Quadrature of the beyond-edge integrand (see BeyondEdgeMass)
//   g(tau) = exp(-(tau^2 - lo^2)/2) / (h^2 + tau^2),   tau in [lo, hi],
// by Gauss-Legendre panels whose order n comes from an a priori error bound,
// bisecting a panel when no order up to 15 certifies it, to
// kQuadratureTolerance relative to the integral.
// Bound (Trefethen, Approximation Theory and Approximation Practice, Thm
// 19.3): if g is analytic in the Bernstein ellipse E_rho of the panel
// [m - w, m + w] and |g| <= M there, the n-point Gauss error is at most
//   w (64/15) M rho^(-2n) / (rho^2 - 1).
// On E_rho, tau = X + iY with |X - m| <= w a, |Y| <= w b (a, b the semi-axes
// (rho +- 1/rho)/2), so with X0 the smallest |X| in that range
//   |exp(-(tau^2 - lo^2)/2)| <= exp(-(X0^2 - (wb)^2 - lo^2)/2),
//   |h^2 + tau^2| >= h^2 + X0^2 - (wb)^2   (when positive: the poles +-ih
//                                            stay outside the ellipse),
// which gives M. The panel's value is at least w g(m), since g > 0 decreases
// on tau >= 0 (both factors do) and lo <= m - w; so the order n certifies the
// panel to kQuadratureTolerance relative to a reference R >= w g(m) when
//   (64/15) rho^(-2n) / (rho^2 - 1) * M / g(m) <= kQuadratureTolerance R / (w g(m)),
// with w cancelled. With q = M / g(m) >= 1 the test reads
//   ln q - ln(R / (w g(m))) <= ln(kQuadratureTolerance (rho^2 - 1) 15 / 64) + 2 n ln rho,
//   ln q = ((m - X0)(m + X0) + (wb)^2) / 2 + ln((h^2 + m^2) / (h^2 + X0^2 - (wb)^2)).
// R is a lower bound of the panel's value (LogValueOverMidpoint), or for a
// sub-panel its share of a lower bound of the whole integral (see
// CertifiedGaussOrder). The test needs only ratios to g(m), no exp; g(m)
// itself, the middle node of every (odd) order, is then evaluated with the
// rule. A few rho are tried, and the smallest certified n over them is used.
constexpr double kQuadratureTolerance = 1e-15;
// A safety net, not a working limit: panels are accepted unchecked (at the
// highest order) once an integral has used this many. Measured on the
// M = 10^4 benchmark: 99.2 % of the 7.3e5 integrals take one panel.
constexpr int kQuadraturePanelBudget = 2048;

// The orders chosen from: odd, so that the middle of the panel is a node.
constexpr std::array<int, 5> kGaussOrders = {7, 9, 11, 13, 15};
constexpr int kMaxGaussHalf = 8;  // (15 + 1) / 2 nodes stored per rule

// A Gauss-Legendre rule on [-1, 1], by its nonnegative nodes x[0] = 0 <
// x[1] < ... < x[half - 1] and their weights (the rule is symmetric).
struct GaussRule {
  int half = 0;
  std::array<double, kMaxGaussHalf> x{}, w{};

  int nodes() const { return 2 * half - 1; }
  // out[k] = f(node k) on the panel [m - w, m + w], the nodes in the order
  // m, m + w x_1, m - w x_1, m + w x_2, ... that Sum reads.
  template <class F>
  void LayOut(double m, double w_half, double* out, F&& f) const {
    out[0] = f(m);
    for (int i = 1; i < half; ++i) {
      out[2 * i - 1] = f(m + w_half * x[i]);
      out[2 * i] = f(m - w_half * x[i]);
    }
  }
  // sum_k w_k values[k] over the nodes laid out by LayOut (per unit half-width).
  double Sum(const double* values) const {
    double value = values[0] * w[0];
    for (int i = 1; i < half; ++i) value += (values[2 * i - 1] + values[2 * i]) * w[i];
    return value;
  }
};

// Boost's nodes and weights, computed in long double (Newton on the Legendre
// polynomial for the orders Boost does not tabulate) and rounded to double.
template <int n>
GaussRule MakeGaussRule() {
  using Gauss = boost::math::quadrature::gauss<long double, n>;
  const auto& x = Gauss::abscissa();
  const auto& w = Gauss::weights();
  static_assert(n % 2 == 1 && (n + 1) / 2 <= kMaxGaussHalf, "odd orders up to 15");
  GaussRule rule;
  rule.half = (n + 1) / 2;
  for (int i = 0; i < rule.half; ++i) {
    rule.x[i] = static_cast<double>(x[i]);
    rule.w[i] = static_cast<double>(w[i]);
  }
  return rule;
}

const std::array<GaussRule, kGaussOrders.size()>& GaussRules() {
  static const std::array<GaussRule, kGaussOrders.size()> rules = {
      MakeGaussRule<kGaussOrders[0]>(),
      MakeGaussRule<kGaussOrders[1]>(),
      MakeGaussRule<kGaussOrders[2]>(),
      MakeGaussRule<kGaussOrders[3]>(),
      MakeGaussRule<kGaussOrders[4]>()};
  return rules;
}

// Owen's T inside V(h, a) = atan(a)/2pi - T(h, a), for h >= 1 and
// 0 < a <= 1 (the only arguments RightTriangleMass passes). There T is
// needed only to an absolute error small beside atan(a)/2pi, not relative
// to T itself, which is at most e^{-h^2/2} of it: so it is taken by one
// Gauss-Legendre panel of
//   T(h, a) = e^{-h^2/2} / (2 pi) J,   J = \int_0^a f,   f(x) = e^{-h^2 x^2/2} / (1 + x^2),
// when an a priori bound certifies
//   |T error| <= kOwensTAbsoluteTolerance atan(a) / (2 pi),
// and by Boost's owens_t (good to about an ulp of T) otherwise.
// Bound (as for the beyond-edge panels, Trefethen Thm 19.3): on the
// Bernstein ellipse E_rho of [0, a] (half-width w = a/2) |Im x| <= w b,
// b = (rho - 1/rho)/2, so with y = (w b)^2 < 1
//   |f| <= e^{h^2 y/2} / (1 - y) =: M,
// and the n-point error is at most w (64/15) M rho^(-2n) / (rho^2 - 1). With
// atan(a) >= (pi/4) a on [0, 1], w / atan(a) <= 2/pi, so it suffices that
//   ln(128 / (15 pi)) - ln(rho^2 - 1) - ln(tol) + y/(1 - y) + h^2 (y - 1)/2 <= 2 n ln rho
// (-ln(1 - y) <= y/(1 - y)): no exp or log at run time. tol = 1e-16, half an
// ulp of atan(a)/2pi; V >= (1 - e^{-1/2}) atan(a)/2pi for h >= 1, so this
// adds at most 2.6e-16 relative to V. The rounding of J (a positive sum of
// at most 15 terms) adds ~15 eps of T, below eps of V for h >= 1.
constexpr double kOwensTAbsoluteTolerance = 1e-16;
constexpr std::array<double, 4> kOwensTRhos = {12.0, 6.0, 4.0, 3.0};

struct OwensTEllipse {
  double wb_over_a = 0.0;  // w b / a = (rho - 1/rho) / 4
  double constant = 0.0;   // ln(128 / (15 pi)) - ln(rho^2 - 1) - ln(tol)
  double two_log_rho = 0.0;
};

const std::array<OwensTEllipse, kOwensTRhos.size()>& OwensTEllipses() {
  static const std::array<OwensTEllipse, kOwensTRhos.size()> table = [] {
    std::array<OwensTEllipse, kOwensTRhos.size()> out{};
    for (std::size_t k = 0; k < kOwensTRhos.size(); ++k) {
      const double rho = kOwensTRhos[k];
      out[k].wb_over_a = 0.25 * (rho - 1.0 / rho);
      out[k].constant = std::log(128.0 / (15.0 * kPi)) - std::log(rho * rho - 1.0) -
                        std::log(kOwensTAbsoluteTolerance);
      out[k].two_log_rho = 2.0 * std::log(rho);
    }
    return out;
  }();
  return table;
}

double OwensTInRightTriangle(double h, double a) {
  // The smallest certified order over the ellipses (index into kGaussOrders).
  int best = static_cast<int>(kGaussOrders.size());
  for (const OwensTEllipse& e : OwensTEllipses()) {
    const double wb = e.wb_over_a * a;
    const double y = wb * wb;
    if (!(y < 0.9)) continue;  // the poles +-i too close (or inside)
    const double need = e.constant + y / (1.0 - y) + 0.5 * h * h * (y - 1.0);
    for (int j = 0; j < best; ++j) {
      if (need <= e.two_log_rho * kGaussOrders[j]) {
        best = j;
        break;
      }
    }
  }
  if (best == static_cast<int>(kGaussOrders.size())) return OwensT(h, a);
  const GaussRule& rule = GaussRules()[best];
  const int nodes = rule.nodes();
  const double m = 0.5 * a;  // the panel [0, a] = [m - m, m + m]
  std::array<double, 2 * kMaxGaussHalf - 1> x2{}, f{};
  rule.LayOut(m, m, x2.data(), [](double x) { return x * x; });
  // e^{-h^2/2} e^{-h^2 x^2/2} as one exp: e^{-h^2 (1 + x^2)/2}.
  const double half_h2 = 0.5 * h * h;
  for (int k = 0; k < nodes; ++k) f[k] = -half_h2 * (1.0 + x2[k]);
  internal::ExpBatch(f.data(), f.data(), static_cast<std::size_t>(nodes));
  for (int k = 0; k < nodes; ++k) f[k] /= 1.0 + x2[k];
  return m * rule.Sum(f.data()) / kTwoPi;
}

// The ellipses tried, widest first. rho = 20 certifies n = 7 for q up to
// 1.5e5 and suits nearly flat panels; smaller rho suit panels where g varies
// faster (its growth on E_rho, about exp(m w (rho + 1/rho) / 2), is smaller)
// or that are closer to the poles +-ih, but need larger n (rho = 8 certifies
// n = 9 for q <= 265, rho = 4 n = 13 for q <= 16). Measured on the
// M = 1000 benchmark: sets of two to seven ellipses give within 2 % of the
// same instruction count; each extra ellipse costs about as much in the test
// as it saves in nodes.
constexpr std::array<double, 3> kEllipseRhos = {20.0, 8.0, 4.0};

struct Ellipse {
  double semi_a = 0.0, semi_b = 0.0;
  // log_q_max[j]: the largest ln q - ln(R / (w g(m))) that order
  // kGaussOrders[j] certifies (increasing in j, and for each j in rho).
  std::array<double, kGaussOrders.size()> log_q_max{};
  // The smallest order with log_q_max >= 0, the only ones tried: a lower
  // order would need R well above w g(m), which is rare enough that testing
  // for it cost more than it saved (measured on the M = 1000 benchmark).
  int first_order = 0;
};

const std::array<Ellipse, kEllipseRhos.size()>& Ellipses() {
  static const std::array<Ellipse, kEllipseRhos.size()> table = [] {
    std::array<Ellipse, kEllipseRhos.size()> out{};
    for (std::size_t k = 0; k < kEllipseRhos.size(); ++k) {
      const double rho = kEllipseRhos[k];
      Ellipse& e = out[k];
      e.semi_a = 0.5 * (rho + 1.0 / rho);
      e.semi_b = 0.5 * (rho - 1.0 / rho);
      const double base = std::log(kQuadratureTolerance * (rho * rho - 1.0) * 15.0 / 64.0);
      e.first_order = static_cast<int>(kGaussOrders.size());
      for (int j = static_cast<int>(kGaussOrders.size()) - 1; j >= 0; --j) {
        e.log_q_max[j] = base + 2.0 * kGaussOrders[j] * std::log(rho);
        if (e.log_q_max[j] >= 0.0) e.first_order = j;
      }
    }
    return out;
  }();
  return table;
}

// ln upper bound of ln r for r >= 1: r - 1 up to r = 2 (within 0.31 of ln r
// there), std::log above.
double LogUpperBound(double r) { return r <= 2.0 ? r - 1.0 : std::log(r); }

// A lower bound of ln(value / (w g(m))) >= 0 for the panel [m - w, m + w],
// 0 <= m - w (absolute positions). With tau = m + t, |t| <= w:
//   tau^2 - lo^2 <= m^2 - lo^2 + 2 m t + w^2  and  h^2 + tau^2 <= h^2 + (m + w)^2,
// so g(tau) >= g(m) e^{-w^2/2} e^{-m t} (h^2 + m^2) / (h^2 + (m + w)^2) and,
// integrating e^{-m t} over [-w, w] to w 2 sinh(x) / x with x = m w,
//   ln(value / (w g(m))) >= psi(x) - w^2/2 - ln((h^2 + (m + w)^2) / (h^2 + m^2)),
// psi(x) = ln(2 sinh(x) / x) >= ln 2, and for x >= 1
//   psi(x) = x - ln x + ln(1 - e^{-2x}) >= x - (x - 1)/sqrt(x) - 0.1455
// (ln x <= (x - 1)/sqrt(x) for x >= 1, ln(1 - e^{-2}) = -0.14541...).
// The panel's value is also >= w g(m) itself (g decreases), hence the max.
double LogValueOverMidpoint(double h2, double m, double w) {
  constexpr double kLn2 = 0.69314718055994531;
  const double x = m * w;
  const double psi = x >= 1.0 ? x - (x - 1.0) / std::sqrt(x) - 0.1455 : kLn2;
  const double b = m + w;
  const double denominator_growth = LogUpperBound((h2 + b * b) / (h2 + m * m));
  return std::max(0.0, psi - 0.5 * w * w - denominator_growth);
}

// One beyond-edge integral \int_0^length g(lo + d) dd: its integrand's
// parameters, the panels used so far, and once it has been bisected
// log_share = ln(L / length), with L <= the integral (see ShareOfBudget).
struct BeyondEdgeIntegral {
  double h2 = 0.0, lo = 0.0, length = 0.0;
  int panels = 0;
  bool has_share = false;
  double log_share = 0.0;
};

// ln(L / length) for L = delta g(lo + delta) <= \int_0^delta g(lo + d) dd
// <= the integral (g decreases), delta = min(length, 1 / (1 + lo), h): about
// where g has fallen by e (its decay rate is lo + O(1), and h is the width of
// its peak when lo is small), so L is within a factor of a few of the
// integral.
double ShareOfBudget(const BeyondEdgeIntegral& integral) {
  const double h = std::sqrt(integral.h2), lo = integral.lo;
  const double delta = std::min({integral.length, 1.0 / (1.0 + lo), h});
  const double tau = lo + delta;
  return std::log(delta / integral.length) - 0.5 * delta * (delta + 2.0 * lo) -
         std::log(integral.h2 + tau * tau);
}

// Index into kGaussOrders of the smallest order that certifies the panel
// [m - w, m + w] (see above), or -1 when none does. The panel is given by its
// offset from lo: m = lo + m_offset. A sub-panel of a bisected integral is
// certified to half the tolerance, relative to the larger of its own lower
// bound and w / length of the integral's lower bound L (w the half-width,
// so these shares add up to L / 2): the sum of the panels' errors is then at
// most (tolerance / 2)(integral + L / 2), within the tolerance. An integral
// of one panel is certified to the tolerance relative to that panel's lower
// bound.
int CertifiedGaussOrder(const BeyondEdgeIntegral& integral, double m_offset, double w) {
  constexpr double kLn2 = 0.69314718055994531;
  const double h2 = integral.h2, lo = integral.lo;
  const double m = lo + m_offset;
  const double hm2 = h2 + m * m;
  // ln(reference / (w g(m))), reference the value the error is relative to.
  double gain = LogValueOverMidpoint(h2, m, w);
  double slack = 0.0;
  if (integral.has_share) {
    // ln(w exp(log_share) / (w g(m))), ln g(m) = -m_offset (m_offset + 2 lo) / 2 - ln(h^2 + m^2).
    gain =
        std::max(gain, integral.log_share + 0.5 * m_offset * (m_offset + 2.0 * lo) + std::log(hm2));
    slack = kLn2;
  }
  int best = static_cast<int>(kGaussOrders.size());
  for (const Ellipse& e : Ellipses()) {
    if (best <= e.first_order) break;  // no smaller rho tries a lower order
    const double reach_left = w * e.semi_a;
    // m - X0 and m + X0, with X0 = max(m - w a, 0) (m + w a > 0 always).
    const double m_minus_x0 = std::min(reach_left, m);
    const double m_plus_x0 = 2.0 * m - m_minus_x0;
    const double x0 = m - m_minus_x0;
    const double y2 = (w * e.semi_b) * (w * e.semi_b);
    const double denominator = h2 + x0 * x0 - y2;
    if (!(denominator > 0.0)) continue;                         // a pole +-ih may be inside
    const double log_ratio = LogUpperBound(hm2 / denominator);  // ratio >= 1
    const double log_q = 0.5 * (m_minus_x0 * m_plus_x0 + y2) + log_ratio - gain + slack;
    for (int j = e.first_order; j < best; ++j) {
      if (log_q <= e.log_q_max[j]) {
        best = j;
        break;
      }
    }
  }
  return best < static_cast<int>(kGaussOrders.size()) ? best : -1;
}

// \int g over the panel [lo + a, lo + b], 0 <= a < b. The nodes are formed
// as offsets d = tau - lo, so that tau^2 - lo^2 = d (d + 2 lo) carries the
// rounding of d (relative) and not that of tau (relative to lo, which would
// perturb exp(-(tau^2 - lo^2)/2) by ~lo^2 eps).
double BeyondEdgeQuadrature(BeyondEdgeIntegral& integral, double a, double b) {
  const double m = 0.5 * (a + b), w = 0.5 * (b - a);
  int order = CertifiedGaussOrder(integral, m, w);
  if (++integral.panels >= kQuadraturePanelBudget) {
    order = static_cast<int>(kGaussOrders.size()) - 1;
  }
  if (order < 0) {
    if (!integral.has_share) {
      integral.log_share = ShareOfBudget(integral);
      integral.has_share = true;
    }
    return BeyondEdgeQuadrature(integral, a, m) + BeyondEdgeQuadrature(integral, m, b);
  }
  // g at the nodes m, m + w x_i, m - w x_i (i >= 1), in that order: the
  // exponents first, then every exp in one batch.
  const double h2_lo2 = integral.h2 + integral.lo * integral.lo, two_lo = 2.0 * integral.lo;
  const GaussRule& rule = GaussRules()[order];
  const int nodes = rule.nodes();
  std::array<double, 2 * kMaxGaussHalf - 1> d2{}, g{};
  // tau^2 - lo^2 at the offset d = tau - lo.
  rule.LayOut(m, w, d2.data(), [two_lo](double d) { return d * (d + two_lo); });
  for (int k = 0; k < nodes; ++k) g[k] = -0.5 * d2[k];
  internal::ExpBatch(g.data(), g.data(), static_cast<std::size_t>(nodes));
  for (int k = 0; k < nodes; ++k) g[k] /= h2_lo2 + d2[k];
  return w * rule.Sum(g.data());
}

// B(h, tau_a, tau_b) = T(h, tau_b/h) - T(h, tau_a/h), h > 0, tau_a < tau_b.
double BeyondEdgeMass(double h, double tau_a, double tau_b) {
  if (h == 0.0) return 0.0;
  if (tau_a < 0.0 && tau_b > 0.0) {
    return OwensT(h, tau_b / h) + OwensT(h, -tau_a / h);
  }
  // Same sign: mirror to 0 <= lo < hi.
  double lo = tau_a, hi = tau_b;
  if (tau_b <= 0.0) {
    lo = -tau_b;
    hi = -tau_a;
  }
  // The integrand g below is decreasing in tau >= 0, so for hi - lo <= lo
  // the part on [lo, hi] is at most the part on [0, lo]: the T difference
  // would cancel by 2x or more, and the T values are not even computed.
  if (hi > 2.0 * lo) {
    const double t_hi = OwensT(h, hi / h);
    const double t_lo = OwensT(h, lo / h);
    if (t_lo <= 0.5 * t_hi) return t_hi - t_lo;  // cancellation loses <= 2x
  }
  // Quadrature of the positive integrand, scaled by its value at lo so that
  // intermediate values stay O(1) even when B underflows:
  //   B = h exp(-(h^2 + lo^2)/2) / (2 pi) \int_lo^hi g,
  //   g(tau) = exp(-(tau^2 - lo^2)/2) / (h^2 + tau^2).
  const double scale = h * std::exp(-0.5 * (h * h + lo * lo)) / kTwoPi;
  if (scale == 0.0) return 0.0;
  // tau^2 - lo^2 >= max(2 lo d, d^2) for d = tau - lo, so beyond
  // d = min(40 / lo, 9) g is below e^{-40} of its value at lo: the interval
  // is capped there (the cut-off part is < 1e-17 of the total).
  const double reach = lo > 40.0 / 9.0 ? 40.0 / lo : 9.0;
  BeyondEdgeIntegral integral;
  integral.h2 = h * h;
  integral.lo = lo;
  integral.length = std::min(hi - lo, reach);
  return scale * BeyondEdgeQuadrature(integral, 0.0, integral.length);
}

// \int_{ta}^{tb} tau^k exp(-tau^2/2) dtau for k = 0, 1, 2.
struct TauIntegrals {
  double g0, g1, g2;
};

// Short intervals: with tau = c + t, t in [-w, w],
//   exp(-(c+t)^2/2) = exp(-c^2/2) sum_n (-1)^n He_n(c) t^n / n!
// (probabilists' Hermite polynomials), integrated term by term. Used when
// w <= kShortHalfWidth and |c| w <= kShortHalfWidth, where the closed forms
// below would cancel (g2 ~ w^3 from O(w) terms). The n-th term is bounded by
// (|c| + sqrt(n))^n w^n / n! (He_n bound), so 40 terms reach 1e-17 relative
// for w <= 1/4; the loop stops once a term is below 1e-17 of the sum.
constexpr double kShortHalfWidth = 0.25;

// e = exp(-c^2/2), evaluated by the caller with its other exps.
TauIntegrals ShortTauIntegrals(double c, double w, double e) {
  // i[m] = \int_{-w}^{w} t^m exp(-ct - t^2/2) dt / 1  (times exp(-c^2/2) later)
  double i0 = 0.0, i1 = 0.0, i2 = 0.0;
  double he_prev = 0.0, he = 1.0;  // He_{n-1}, He_n (He_{-1} enters times 0)
  double inv_fact = 1.0;           // 1 / n!
  double w_pow = w;                // w^{n+1}
  int quiet = 0;
  for (int n = 0; n < 60; ++n) {
    const double coef = ((n % 2 == 0) ? 1.0 : -1.0) * he * inv_fact;
    // \int t^{n+m} over [-w, w] = 2 w^{n+m+1} / (n+m+1) when n+m is even.
    if (n % 2 == 0) {
      i0 += coef * 2.0 * w_pow / (n + 1);
      i2 += coef * 2.0 * w_pow * w * w / (n + 3);
    } else {
      i1 += coef * 2.0 * w_pow * w / (n + 2);
    }
    // Stop after three consecutive negligible terms: He_n(c) alone can be
    // small (He_odd(0) = 0), but consecutive ones have no common root.
    quiet = (std::abs(coef) * w_pow < 1e-17 * std::abs(i0)) ? quiet + 1 : 0;
    if (n > 4 && quiet >= 3) break;
    const double next = c * he - n * he_prev;  // He_{n+1} = c He_n - n He_{n-1}
    he_prev = he;
    he = next;
    inv_fact /= (n + 1);
    w_pow *= w;
  }
  TauIntegrals g{};
  g.g0 = e * i0;
  g.g1 = e * (c * i0 + i1);
  g.g2 = e * (c * c * i0 + 2.0 * c * i1 + i2);
  return g;
}

// Whether [ta, tb] takes the short-interval series (ShortTauIntegrals).
bool IsShortTauInterval(double ta, double tb) {
  const double c = 0.5 * (ta + tb), w = 0.5 * (tb - ta);
  return w <= kShortHalfWidth && std::abs(c) * w <= kShortHalfWidth;
}

// The closed forms, for an interval that is not short; ea = exp(-ta^2/2) and
// eb = exp(-tb^2/2) come from the caller (evaluated in one batch with the
// edge's other exps).
TauIntegrals GaussTauIntegrals(double ta, double tb, double ea, double eb) {
  TauIntegrals g{};
  // g0 from the pair erfc(x0) - erfc(x1) on the tail side, or erf(x0) +
  // erf(x1) across 0, both values in one batch.
  std::array<double, 2> x{};
  if (ta >= 0.0) {
    x = {ta / kSqrt2, tb / kSqrt2};
    internal::ErfcBatch(x.data(), x.data(), 2);
    g.g0 = kSqrtHalfPi * (x[0] - x[1]);
  } else if (tb <= 0.0) {
    x = {-tb / kSqrt2, -ta / kSqrt2};
    internal::ErfcBatch(x.data(), x.data(), 2);
    g.g0 = kSqrtHalfPi * (x[0] - x[1]);
  } else {
    x = {tb / kSqrt2, -ta / kSqrt2};
    internal::ErfBatch(x.data(), x.data(), 2);
    g.g0 = kSqrtHalfPi * (x[0] + x[1]);
  }
  // g1 = e^{-ta^2/2} - e^{-tb^2/2}, with the difference of squares formed as
  // a product to avoid cancellation.
  const double diff_sq = (tb - ta) * (tb + ta);  // tb^2 - ta^2
  if (diff_sq >= 0.0) {
    g.g1 = ea * -std::expm1(-0.5 * diff_sq);
  } else {
    g.g1 = -eb * -std::expm1(0.5 * diff_sq);
  }
  g.g2 = ta * ea - tb * eb + g.g0;
  return g;
}

// Standardised edge integrals E0, E1, E2 of psi2 along the segment a -> b
// (standardised coordinates, arc length dl).
struct EdgeIntegrals {
  double e0 = 0.0;
  Vec2 e1 = Vec2::Zero();
  Eigen::Matrix2d e2 = Eigen::Matrix2d::Zero();
};

EdgeIntegrals StandardEdgeIntegrals(const Vec2& a, const Vec2& b) {
  EdgeIntegrals out;
  const Vec2 d = b - a;
  const double length = d.norm();
  if (length == 0.0) return out;
  const Vec2 u = d / length;
  const double ta = u.dot(a);
  const double tb = ta + length;
  // Projection of the origin on the line; a - ta u errs by eps |a|, so when
  // the line passes much closer to the origin than a, it is formed from the
  // accurate signed distance (EdgeLineOffset).
  Vec2 foot = a - ta * u;
  if (16.0 * foot.squaredNorm() < a.squaredNorm()) {
    foot = (AccurateCross(a, b) / length) * Vec2(u.y(), -u.x());
  }
  const double h2 = foot.squaredNorm();
  // The edge's exps in one batch: exp(-h^2/2), then exp(-c^2/2) for a short
  // interval (c its midpoint), or exp(-ta^2/2) and exp(-tb^2/2).
  const bool short_interval = IsShortTauInterval(ta, tb);
  const double c = 0.5 * (ta + tb);
  std::array<double, 3> e = {
      -0.5 * h2, short_interval ? -0.5 * c * c : -0.5 * ta * ta, -0.5 * tb * tb};
  internal::ExpBatch(e.data(), e.data(), short_interval ? 2 : 3);
  const double pref = e[0] / kTwoPi;
  if (pref == 0.0) return out;
  const TauIntegrals g = short_interval ? ShortTauIntegrals(c, 0.5 * (tb - ta), e[1])
                                        : GaussTauIntegrals(ta, tb, e[1], e[2]);
  out.e0 = pref * g.g0;
  out.e1 = pref * (foot * g.g0 + u * g.g1);
  out.e2 = pref * (foot * foot.transpose() * g.g0 +
                   (foot * u.transpose() + u * foot.transpose()) * g.g1 + u * u.transpose() * g.g2);
  return out;
}

// ---- Taylor regime -------------------------------------------------------

// Homogeneous bivariate polynomial in (u, v) of degree n: c[i] multiplies
// u^{n-i} v^i.
using HomPoly = std::vector<double>;

HomPoly Multiply(const HomPoly& p, const HomPoly& q) {
  HomPoly r(p.size() + q.size() - 1, 0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = 0; j < q.size(); ++j) r[i + j] += p[i] * q[j];
  }
  return r;
}

// \int over the simplex {u, v >= 0, u + v <= 1} of the polynomial:
// \int u^m v^k = m! k! / (m + k + 2)!.
double SimplexIntegral(const HomPoly& p) {
  const int n = static_cast<int>(p.size()) - 1;
  double total = 0.0;
  for (int i = 0; i <= n; ++i) {
    // m = n - i, k = i: m! k! / (n+2)! = 1 / ((n+2)(n+1) C(n, i))
    double binom = 1.0;
    for (int t = 1; t <= i; ++t) binom = binom * (n - i + t) / t;
    total += p[i] / (binom * (n + 1) * (n + 2));
  }
  return total;
}

// Standardised moments K_alpha (alpha = 0; x, y; xx, xy, yy; xxx, xxy, xyy,
// yyy) by the Taylor series of psi2 in |z|^2, integrated exactly over the fan
// triangles (O, A, B), z = u A + v B.
std::array<double, 10> TaylorMoments(const Points& z) {
  std::array<double, 10> k{};
  const int n = static_cast<int>(z.size());
  for (int e = 0; e < n; ++e) {
    const Vec2& a = z[e];
    const Vec2& b = z[(e + 1) % n];
    const double jac = Cross(a, b);  // 2 * signed area of (O, A, B)
    if (jac == 0.0) continue;
    const HomPoly x{a.x(), b.x()};
    const HomPoly y{a.y(), b.y()};
    const HomPoly r2{a.squaredNorm(), 2.0 * a.dot(b), b.squaredNorm()};
    const HomPoly one{1.0};
    const std::array<HomPoly, 10> mono = {one,
                                          x,
                                          y,
                                          Multiply(x, x),
                                          Multiply(x, y),
                                          Multiply(y, y),
                                          Multiply(Multiply(x, x), x),
                                          Multiply(Multiply(x, x), y),
                                          Multiply(Multiply(x, y), y),
                                          Multiply(Multiply(y, y), y)};
    HomPoly r2n = one;  // |z|^{2m}
    double coef = 1.0;  // (-1/2)^m / m!
    std::array<double, 10> edge{};
    for (int m = 0; m < kTaylorTerms; ++m) {
      for (int alpha = 0; alpha < 10; ++alpha) {
        edge[alpha] += coef * SimplexIntegral(Multiply(mono[alpha], r2n));
      }
      r2n = Multiply(r2n, r2);
      coef *= -0.5 / (m + 1);
    }
    for (int alpha = 0; alpha < 10; ++alpha) k[alpha] += jac * edge[alpha];
  }
  for (double& value : k) value /= kTwoPi;
  return k;
}

}  // namespace

namespace internal {

GaussianEdgeTerms ComputeGaussianEdgeTerms(const Vec2& za, const Vec2& zb, MassFormula formula) {
  GaussianEdgeTerms out;
  const Vec2 d = zb - za;
  const double length = d.norm();
  if (length == 0.0) return out;
  const Vec2 u = d / length;
  const Vec2 normal(u.y(), -u.x());  // outward for a counter-clockwise polygon
  const double h = EdgeLineOffset(za, zb, normal, length);  // > 0: the origin is on the inner side
  const double ta = u.dot(za);
  const double tb = ta + length;
  // Mass share: the fan triangle (O, A, B) or minus the mass beyond the edge,
  // each signed by the side of the edge line the origin is on.
  const double sign = h >= 0.0 ? 1.0 : -1.0;
  out.mass_term = formula == MassFormula::kFan ? sign * FanTriangleMass(std::abs(h), ta, tb)
                                               : -sign * BeyondEdgeMass(std::abs(h), ta, tb);
  const EdgeIntegrals ei = StandardEdgeIntegrals(za, zb);
  out.e0 = ei.e0;
  out.e1 = ei.e1;
  out.e2 = ei.e2;
  return out;
}

namespace {

// GaussianPolygonMoments, with the EdgeSumSizes when kWithSizes (a template
// argument, so that the isotropic route's loop carries no test of it).
template <bool kWithSizes>
PolygonMoments PolygonMomentsWithSizes(const Points& polygon,
                                       const Vec2& s,
                                       double sigma,
                                       EdgeTermSource& source,
                                       EdgeSumSizes* sizes) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("GaussianPolygonMoments: sigma must be positive and finite");
  }
  const int n = static_cast<int>(polygon.size());
  PolygonMoments out;
  if (n < 3) return out;

  // Standardised, counter-clockwise vertices (on the stack for usual cells).
  boost::container::small_vector<Vec2, kInlineVertices> z(polygon.size());
  for (int k = 0; k < n; ++k) z[k] = (polygon[k] - s) / sigma;
  const double twice_area = TwiceSignedArea(z);
  if (twice_area == 0.0) return out;
  EdgeTermSource plain;
  EdgeTermSource& edge_source = twice_area < 0.0 ? plain : source;
  if (twice_area < 0.0) std::reverse(z.begin(), z.end());

  double r_max = 0.0;
  for (const Vec2& v : z) r_max = std::max(r_max, v.norm());

  std::array<double, 10> k{};  // K_0; K_x, K_y; K_xx, K_xy, K_yy; K_xxx, ...
  if (r_max <= kTaylorRadius) {
    k = TaylorMoments(Points(z.begin(), z.end()));
  } else {
    // Outward normals n_e and the distance from the origin to the polygon
    // (0 when inside), which selects the mass formula.
    boost::container::small_vector<Vec2, kInlineVertices> normals(polygon.size(), Vec2::Zero());
    bool inside = true;
    double dist2 = std::numeric_limits<double>::infinity();  // squared distance
    for (int e = 0; e < n; ++e) {
      const Vec2& a = z[e];
      const Vec2 d = z[(e + 1) % n] - a;
      const double length = d.norm();
      if (length == 0.0) continue;
      const Vec2 u = d / length;
      normals[e] = Vec2(u.y(), -u.x());
      const double h = EdgeLineOffset(a, z[(e + 1) % n], normals[e], length);
      if (h < 0.0) inside = false;
      const double ta = u.dot(a);
      const double t = std::clamp(0.0, ta, ta + length);
      dist2 = std::min(dist2, h * h + t * t);  // overflow to inf still reads as far
    }
    if (inside) dist2 = 0.0;
    const MassFormula formula =
        dist2 < kFarDistance * kFarDistance ? MassFormula::kFan : MassFormula::kBeyondEdge;

    double mass = 0.0;
    Vec2 first = Vec2::Zero();
    Eigen::Matrix2d second_edges = Eigen::Matrix2d::Zero();  // -sum_e E1 n^T
    // third[c](a, b) accumulates -sum_e n_c E2_ab.
    std::array<Eigen::Matrix2d, 2> third = {Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
    // |n_e| = 1, so the contributions' norms are |E0|, |E1| and |E2|.
    [[maybe_unused]] std::array<double, 4> size{};
    for (int e = 0; e < n; ++e) {
      const GaussianEdgeTerms t = edge_source.Terms(e, z[e], z[(e + 1) % n], formula);
      const Vec2& nv = normals[e];
      mass += t.mass_term;
      first -= nv * t.e0;
      second_edges -= t.e1 * nv.transpose();  // (a, b): -E1_a n_b
      third[0] -= nv.x() * t.e2;
      third[1] -= nv.y() * t.e2;
      if constexpr (kWithSizes) {
        size[0] += std::abs(t.mass_term);
        size[1] += std::abs(t.e0);
        size[2] += t.e1.norm();
        size[3] += t.e2.norm();
      }
    }
    if constexpr (kWithSizes) {
      // K_2 = K_0 I - sum_e E1 n^T and K_abc = delta_ac K_b + delta_bc K_a - ...
      sizes->order = {size[0], size[1], size[0] + size[2], 2.0 * size[1] + size[3]};
    }
    mass = std::max(mass, 0.0);  // a positive quantity; rounding may dip below 0
    const Eigen::Matrix2d second = mass * Eigen::Matrix2d::Identity() + second_edges;
    k[0] = mass;
    k[1] = first.x();
    k[2] = first.y();
    k[3] = second(0, 0);
    k[4] = 0.5 * (second(0, 1) + second(1, 0));
    k[5] = second(1, 1);
    // K_abc = delta_ac K_b + delta_bc K_a + third[c](a, b).
    k[6] = 2.0 * first.x() + third[0](0, 0);  // xxx: a=b=c=x
    k[7] = third[1](0, 0);                    // xxy: a=b=x, c=y
    k[8] = first.x() + third[1](0, 1);        // xyy: a=x, b=y, c=y -> delta_bc K_a
    k[9] = 2.0 * first.y() + third[1](1, 1);  // yyy
  }

  if (kWithSizes && r_max <= kTaylorRadius) {
    sizes->order = {std::abs(k[0]),
                    std::hypot(k[1], k[2]),
                    std::abs(k[3]) + 2.0 * std::abs(k[4]) + std::abs(k[5]),
                    std::abs(k[6]) + std::abs(k[7]) + std::abs(k[8]) + std::abs(k[9])};
  }
  const double s1 = sigma, s2 = sigma * sigma, s3 = s2 * sigma;
  out.m0 = k[0];
  out.m1 = Vec2(s1 * k[1], s1 * k[2]);
  out.m2 << s2 * k[3], s2 * k[4], s2 * k[4], s2 * k[5];
  out.m3 << s3 * k[6], s3 * k[7], s3 * k[8], s3 * k[9];
  return out;
}

}  // namespace

PolygonMoments GaussianPolygonMoments(const Points& polygon,
                                      const Vec2& s,
                                      double sigma,
                                      EdgeTermSource& source) {
  return PolygonMomentsWithSizes<false>(polygon, s, sigma, source, nullptr);
}

PolygonMoments GaussianPolygonMoments(const Points& polygon,
                                      const Vec2& s,
                                      double sigma,
                                      EdgeTermSource& source,
                                      EdgeSumSizes& sizes) {
  sizes = EdgeSumSizes{};
  return PolygonMomentsWithSizes<true>(polygon, s, sigma, source, &sizes);
}

}  // namespace internal

PolygonMoments GaussianPolygonMoments(const Points& polygon, const Vec2& s, double sigma) {
  internal::EdgeTermSource plain;
  return internal::GaussianPolygonMoments(polygon, s, sigma, plain);
}

double GaussianMassUpperBound(const Points& polygon, const Vec2& s, double sigma) {
  const int n = static_cast<int>(polygon.size());
  if (n < 3) return 0.0;
  // The orientation from the shoelace about a vertex: about the origin, its
  // products of absolute coordinates round to eps |v|^2, which flips the sign
  // of a sliver far from the origin and with it the inside test below.
  double twice_area = 0.0;
  for (int k = 1; k + 1 < n; ++k) {
    twice_area += Cross(polygon[k] - polygon[0], polygon[k + 1] - polygon[0]);
  }
  const double orient = twice_area >= 0.0 ? 1.0 : -1.0;
  // Inside -> bound 1. Otherwise the polygon lies beyond a supporting line at
  // distance >= d (the distance to the polygon), whose half-plane has mass
  // Q(d) = erfc(d / sqrt2) / 2.
  bool inside = true;
  double dist = std::numeric_limits<double>::infinity();
  for (int e = 0; e < n; ++e) {
    const Vec2& a = polygon[e];
    const Vec2& b = polygon[(e + 1) % n];
    const Vec2 d = b - a;
    if (orient * Cross(d, s - a) < 0.0) inside = false;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((s - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    dist = std::min(dist, (a + t * d - s).norm());
  }
  if (inside) return 1.0;
  return 0.5 * Erfc(dist / (sigma * kSqrt2));
}

SegmentIntegrals GaussianSegmentIntegrals(const Vec2& a,
                                          const Vec2& b,
                                          const Vec2& s,
                                          double sigma) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("GaussianSegmentIntegrals: sigma must be positive and finite");
  }
  // With z = (q - s)/sigma: phi dl = psi2(z) sigma dl_z / sigma^2.
  const EdgeIntegrals ei = StandardEdgeIntegrals((a - s) / sigma, (b - s) / sigma);
  SegmentIntegrals out;
  out.l0 = ei.e0 / sigma;
  out.l1 = ei.e1;          // sigma * E1 / sigma
  out.l2 = ei.e2 * sigma;  // sigma^2 * E2 / sigma
  return out;
}

}  // namespace covgame
