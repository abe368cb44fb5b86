// Moments of the standard bivariate normal about a point c, over a convex
// polygon that does not contain the Gaussian's centre: the nearest-point
// frame quadrature (docs/derivations.md, "Pair integrals about the site").
//
// Why. The game needs \int_V (q - p)^alpha phi for a site p inside its cell.
// Forming them from the central moments about s, e.g.
//   \int |q - p|^2 phi = tr M2 - 2 r.M1 + |r|^2 M0,   r = p - s,
// cancels when s lies far outside the cell: the terms are ~|r|^2 M0 while the
// result is ~|q - p|^2 M0. The condition number is
//   kappa = (tr M2 + 2 |r.M1| + |r|^2 M0) / \int |q - p|^2 phi,
// which reaches 1e3 for a cell of one sigma at 10 sigma, and 1e7 for a cell of
// 0.01 sigma at 2 sigma (measured errors 6e-12 and 3e-7 relative).
//
// The frame. With the centre at the origin (sigma = 1), let q0 be the point of
// V nearest to it, d = |q0| > 0, n = q0 / d and t = n rotated by +90 degrees.
// In the coordinates z = q0 + xi n + eta t, V lies in xi >= 0 (q0 is the
// nearest point of a convex set) and exactly
//   |z|^2 / 2 = d^2 / 2 + (d xi + xi^2 / 2) + eta^2 / 2,
// so psi2(z) = e^{-d^2/2} / (2 pi) * e^{-(d xi + xi^2/2)} * e^{-eta^2/2},
// a product of factors that are at most 1 on V. Then with U = xi - xi_c,
// W = eta - eta_c (c in the same coordinates)
//   N_ab = \int_V U^a W^b psi2 = e^{-d^2/2}/(2 pi)
//          \int_0^{xi_max} e^{-(d xi + xi^2/2)} U^a I_b(xi) dxi,
//   I_b(xi) = \int_{lo(xi)}^{hi(xi)} W^b e^{-eta^2/2} deta,
// where [lo, hi] is the chord of V at xi, linear in xi between the xi of
// consecutive vertices. Every integrand is a product of non-negative weights
// and powers of coordinates measured from c, so nothing of size |r| is ever
// subtracted: the result keeps the relative accuracy of its terms.
//
// Quadrature. The outer integral is split at every vertex xi (where the chord
// bends). A piece over which the exponent d xi + xi^2/2 grows by at most
// kShortPieceEfolds, each chord end moves by at most kShortPieceChordMove and
// whose width is at most kShortPieceWidth takes 8-point Gauss-Legendre whole;
// one with growth <= kMediumPieceEfolds, move <= kMediumPieceChordMove and
// width <= kMediumPieceWidth takes 11 points whole; any other is cut into
// panels over which the growth is at most kPanelEfolds and the move at most
// kPanelChordMove, each taking 15 points. These limits are not a proof: the
// errors below were measured in 40-digit arithmetic (mpmath) for the worst
// piece each rule accepts, e^{-(d xi + xi^2/2)} times a chord factor
// \int_{-inf}^{hi(xi)} e^{-eta^2/2} whose end moves by the full limit, over
// d in [0, 64], starting offsets 0..2 and chord ends -6..3 sigma: 8 points
// 3.2e-16, 11 points 3.7e-17, 15 points 1e-18 relative to the piece. (The
// linear factor e^{beta x} alone would give 2e-20 for n = 8 at beta = 0.75; the
// quadratic term is what sets the widths: without them the 8-point rule
// measured 3.2e-13 at d = 0.) The inner integral is closed-form
// (erf/erfc on the side of the tail, and the recurrences below) unless the
// chord is short (hi - lo < min(kShortChord, kShortChordTail / |mid|)),
// where those forms cancel; there 8-point
// Gauss-Legendre in the shifted variable is exact to double rounding (the
// integrand e^{-mid x - x^2/2} has |mid| (hi - lo) / 2 <= 1). The region
// where the exponent exceeds the cut is dropped: there psi2 < e^{-cut} times
// its value at q0, and the cut grows with the polygon's size so that the
// dropped part stays below 1e-20 of the result (docs/derivations.md).
#include <algorithm>
#include <array>
#include <boost/container/small_vector.hpp>
#include <boost/math/constants/constants.hpp>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/integrals/gaussian_moments.h"
#include "internal/vector_math.h"

namespace covgame::internal {
namespace {

constexpr double kPi = boost::math::constants::pi<double>();
constexpr double kSqrt2 = boost::math::constants::root_two<double>();
constexpr double kSqrtHalfPi = 1.2533141373155002512;  // sqrt(pi / 2)

// Panels of the 15-point rule, and a piece that the 8-point rule takes whole.
constexpr double kPanelEfolds = 6.0;
constexpr double kPanelChordMove = 1.0;
constexpr double kShortPieceEfolds = 1.5;
constexpr double kShortPieceChordMove = 0.25;
constexpr double kMediumPieceEfolds = 4.0;
constexpr double kMediumPieceChordMove = 0.5;
// And the widths (in xi) up to which those rules take a piece whole: the
// exponent's quadratic term xi^2/2, which the growth alone does not bound
// where d is small (a piece 1.7 wide at d = 0 grows by only 1.5 e-folds, yet
// the 8-point rule errs there by 3e-13 relative).
constexpr double kShortPieceWidth = 0.75;
constexpr double kMediumPieceWidth = 1.5;
// Chords shorter than min(kShortChord, kShortChordTail / |mid|) take the
// 8-point rule; longer ones the closed forms, whose recurrences lose at
// most eps / len^3 (near the centre, len >= 1/4: 7e-15) or a factor
// 1 / (1 - e^{-|mid| len}) (in a tail, |mid| len >= 1/2: 2.5).
constexpr double kShortChord = 0.25;
constexpr double kShortChordTail = 0.5;
constexpr std::size_t kInline = 16;

// The outer nodes of a polygon's quadrature, queued so that the special
// functions of all of them are evaluated together: ExpBatch for every node's
// e^{-(d xi + xi^2/2)}, for the chord ends' e^{-lo^2/2} and e^{-hi^2/2} and
// for the short chords' 8 Gauss-Legendre exponentials, one ErfcBatch for the
// chords in a tail and one ErfBatch for those that straddle eta = 0
// (internal/vector_math.h); the closed forms are then finished for all nodes
// in loops over arrays. The formulas are those of a node-by-node evaluation and
// the caller accumulates the nodes in the order they were added, so its sums
// are those of a node-by-node loop: with the scalar path bit for bit.
class NodeBatch {
 public:
  // Nodes held before the batch is evaluated (a polygon's quadrature has up to
  // a few hundred: the caller flushes before a panel would overflow it).
  static constexpr std::size_t kCapacity = 128;

  std::size_t size() const { return count_; }

  // A node with quadrature weight `weight` at outer exponent `exponent`
  // (its factor is weight e^{-exponent}), u = xi - xi_c, chord [lo, hi].
  void Add(double weight, double exponent, double u, double lo, double hi) {
    const std::size_t i = count_++;
    weight_[i] = weight;
    u_[i] = u;
    lo_[i] = lo;
    hi_[i] = hi;
    g_[i] = -exponent;
    e_lo_[i] = -0.5 * lo * lo;
    e_hi_[i] = -0.5 * hi * hi;
    const double len = hi - lo;
    const double mid = 0.5 * (lo + hi);
    if (len < std::min(kShortChord, kShortChordTail / std::abs(mid))) {
      // The closed forms are not used: their values are replaced below.
      f0_[i] = f1_[i] = 0.0;
      short_[shorts_++] = static_cast<std::uint8_t>(i);
      const double h = 0.5 * len;
      ForEachShortChordPoint([&](double x, double) {
        const double eta = mid + h * x;
        short_exp_[short_exps_++] = -0.5 * eta * eta;
      });
    } else if (lo >= 0.0) {
      erfc_[erfcs_] = static_cast<std::uint8_t>(i);
      erfc_arg_[2 * erfcs_] = lo / kSqrt2;
      erfc_arg_[2 * erfcs_ + 1] = hi / kSqrt2;
      ++erfcs_;
    } else if (hi <= 0.0) {
      erfc_[erfcs_] = static_cast<std::uint8_t>(i);
      erfc_arg_[2 * erfcs_] = -hi / kSqrt2;
      erfc_arg_[2 * erfcs_ + 1] = -lo / kSqrt2;
      ++erfcs_;
    } else {
      erf_[erfs_] = static_cast<std::uint8_t>(i);
      erf_arg_[2 * erfs_] = hi / kSqrt2;
      erf_arg_[2 * erfs_ + 1] = lo / kSqrt2;
      ++erfs_;
    }
  }

  // Evaluates the queued nodes and calls visit(n, g, u, I) once for all n of
  // them, with g[k] the k-th node's weight times e^{-exponent}, u[k] its u and
  // I[b][k] = \int_lo^hi (eta - eta_c)^b e^{-eta^2/2} deta (b = 0..3) over its
  // chord for eta_c = centre(u[k]); the caller accumulates them in order of k.
  // Empties the batch.
  template <class Centre, class Visit>
  void Flush(Centre&& centre, Visit&& visit) {
    const std::size_t n = count_;
    if (n == 0) return;
    ExpBatch(g_.data(), g_.data(), n);
    ExpBatch(e_lo_.data(), e_lo_.data(), n);
    ExpBatch(e_hi_.data(), e_hi_.data(), n);
    if (erfcs_ > 0) {
      ErfcBatch(erfc_arg_.data(), erfc_arg_.data(), 2 * erfcs_);
      for (std::size_t k = 0; k < erfcs_; ++k) {
        f0_[erfc_[k]] = erfc_arg_[2 * k];
        f1_[erfc_[k]] = erfc_arg_[2 * k + 1];
      }
    }
    if (erfs_ > 0) {
      ErfBatch(erf_arg_.data(), erf_arg_.data(), 2 * erfs_);
      for (std::size_t k = 0; k < erfs_; ++k) {
        f0_[erf_[k]] = erf_arg_[2 * k];
        f1_[erf_[k]] = erf_arg_[2 * k + 1];
      }
    }
    if (short_exps_ > 0) ExpBatch(short_exp_.data(), short_exp_.data(), short_exps_);
    for (std::size_t i = 0; i < n; ++i) {
      g_[i] *= weight_[i];
      eta_c_[i] = centre(u_[i]);
    }
    // The closed forms: J_j = \int_lo^hi eta^j e^{-eta^2/2}, J0 by erfc on
    // the tail side (erf when the chord straddles 0), then J1 = e_lo - e_hi,
    // J2 = lo e_lo - hi e_hi + J0, J3 = lo^2 e_lo - hi^2 e_hi + 2 J1, and
    // (eta - c)^b = sum_j C(b, j) eta^j (-c)^(b-j).
    for (std::size_t i = 0; i < n; ++i) {
      const double lo = lo_[i], hi = hi_[i];
      const double j0 = kSqrtHalfPi * (f0_[i] - f1_[i]);
      const double e_lo = e_lo_[i], e_hi = e_hi_[i];
      const double j1 = e_lo - e_hi;
      const double j2 = lo * e_lo - hi * e_hi + j0;
      const double j3 = lo * lo * e_lo - hi * hi * e_hi + 2.0 * j1;
      const double c = -eta_c_[i];
      inner_[0][i] = j0;
      inner_[1][i] = j1 + c * j0;
      inner_[2][i] = j2 + 2.0 * c * j1 + c * c * j0;
      inner_[3][i] = j3 + 3.0 * c * j2 + 3.0 * c * c * j1 + c * c * c * j0;
    }
    // Chords shorter than min(kShortChord, kShortChordTail / |mid|), where
    // the closed forms cancel: 8-point Gauss-Legendre in the shifted
    // variable, exact to double rounding (the integrand e^{-mid x - x^2/2}
    // has |mid| (hi - lo) / 2 <= 1).
    const double* e = short_exp_.data();
    for (std::size_t k = 0; k < shorts_; ++k) {
      const std::size_t i = short_[k];
      const double lo = lo_[i], hi = hi_[i];
      const double eta_c = eta_c_[i];
      const double len = hi - lo;
      const double mid = 0.5 * (lo + hi);
      const double h = 0.5 * len;
      std::array<double, 4> out{};
      ForEachShortChordPoint([&](double x, double weight) {
        const double eta = mid + h * x;
        const double g = weight * *e++;
        const double v = eta - eta_c;
        out[0] += g;
        out[1] += g * v;
        out[2] += g * v * v;
        out[3] += g * v * v * v;
      });
      for (int b = 0; b < 4; ++b) inner_[b][i] = out[b] * h;
    }
    const std::array<const double*, 4> inner = {
        inner_[0].data(), inner_[1].data(), inner_[2].data(), inner_[3].data()};
    visit(n, g_.data(), u_.data(), inner);
    count_ = shorts_ = short_exps_ = erfcs_ = erfs_ = 0;
  }

 private:
  using ChordGauss = boost::math::quadrature::gauss<double, 8>;
  static constexpr std::size_t kShortPoints = 8;
  static_assert(kCapacity <= 256, "node indices are held in 8 bits");

  // f(x, w) for the points of the short chords' rule on [-1, 1], in the order
  // their exponentials are queued.
  template <class F>
  static void ForEachShortChordPoint(F&& f) {
    const auto& x = ChordGauss::abscissa();
    const auto& w = ChordGauss::weights();
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (x[k] == 0.0) {
        f(0.0, w[k]);
      } else {
        f(x[k], w[k]);
        f(-x[k], w[k]);
      }
    }
  }

  std::size_t count_ = 0, shorts_ = 0, short_exps_ = 0, erfcs_ = 0, erfs_ = 0;
  // Per node: weight, u, chord, then e^{-exponent} (times the weight after
  // the flush), e^{-lo^2/2}, e^{-hi^2/2}, the two erf or erfc values of J0
  // and the chord centre.
  std::array<double, kCapacity> weight_, u_, lo_, hi_, g_, e_lo_, e_hi_, f0_, f1_, eta_c_;
  std::array<std::array<double, kCapacity>, 4> inner_;
  // The nodes of each kind of chord, and their arguments.
  std::array<std::uint8_t, kCapacity> short_, erfc_, erf_;
  std::array<double, kCapacity * kShortPoints> short_exp_;
  std::array<double, 2 * kCapacity> erfc_arg_, erf_arg_;
};

// Chord [lo, hi] of the convex polygon (xi, eta) at abscissa x; false when
// the line misses it.
bool ChordAt(const boost::container::small_vector<Vec2, kInline>& v,
             double x,
             double& lo,
             double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  const int n = static_cast<int>(v.size());
  for (int e = 0; e < n; ++e) {
    const Vec2& a = v[e];
    const Vec2& b = v[(e + 1) % n];
    const double xa = a.x(), xb = b.x();
    if (x < std::min(xa, xb) || x > std::max(xa, xb)) continue;
    if (xa == xb) {
      lo = std::min({lo, a.y(), b.y()});
      hi = std::max({hi, a.y(), b.y()});
      continue;
    }
    const double t = std::clamp((x - xa) / (xb - xa), 0.0, 1.0);
    const double y = a.y() + t * (b.y() - a.y());
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  return hi >= lo;
}

// A Gauss-Legendre rule on [-1, 1] with its points in the order the panels
// visit them: the middle point, if any, then each +x before -x.
struct PanelRule {
  static constexpr std::size_t kMaxSize = 15;
  std::size_t size = 0;
  std::array<double, kMaxSize> x{}, w{};
};

template <std::size_t N>
PanelRule MakePanelRule() {
  static_assert(N <= PanelRule::kMaxSize);
  using Gauss = boost::math::quadrature::gauss<double, N>;
  PanelRule rule;
  const auto& x = Gauss::abscissa();
  const auto& w = Gauss::weights();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] == 0.0) {
      rule.x[rule.size] = 0.0;
      rule.w[rule.size++] = w[i];
    } else {
      rule.x[rule.size] = x[i];
      rule.w[rule.size++] = w[i];
      rule.x[rule.size] = -x[i];
      rule.w[rule.size++] = w[i];
    }
  }
  return rule;
}

// The 8-, 11- and 15-point rules of the outer quadrature.
const std::array<PanelRule, 3>& PanelRules() {
  static const std::array<PanelRule, 3> rules = {
      MakePanelRule<8>(), MakePanelRule<11>(), MakePanelRule<15>()};
  return rules;
}

// The nearest-point frame of a polygon and a centre outside it, in the
// coordinates of the input: q0 + xi nrm + eta tan; (xi_c, eta_c) is the
// expansion point c.
struct NearestFrame {
  Vec2 nrm = Vec2::Zero();
  Vec2 tan = Vec2::Zero();
  double xi_c = 0.0;
  double eta_c = 0.0;
};

// The quadrature of StandardMomentsAboutPoint, shared by the moments about c
// and the pair integrals about c in an unwhitened frame: begin(frame) once the
// frame is known, then node(n, g, u, I) for the outer nodes, n at a time in
// the order of the quadrature (NodeBatch::Flush), with g[k] the k-th node's
// weight times e^{-(d xi + xi^2/2)}, u[k] = xi - xi_c and I[b][k] the moments
// \int_lo^hi (eta - eta_c)^b e^{-eta^2/2} deta (b = 0..3) over its clipped
// chord [lo, hi] about eta_c = centre(u[k]); the caller accumulates them in
// order. Returns the factor e^{-d^2/2} / (2 pi) every accumulated sum takes
// (0 when it underflows: then no node is visited), or nullopt when the centre
// is inside or on the polygon or the polygon is degenerate.
template <class Begin, class Centre, class Node>
std::optional<double> NearestPointQuadrature(const Points& v_in,
                                             const Vec2& o,
                                             const Vec2& c,
                                             Begin&& begin,
                                             Centre&& centre,
                                             Node&& node_visit) {
  // Coordinates relative to an anchor near the cell (a vertex): they keep
  // the cell's shape, the centre's offset and the expansion point to their
  // own precision; forming z_k = q_k - s instead would round a cell of width
  // w at distance D to D eps / w.
  const int n = static_cast<int>(v_in.size());
  if (n < 3) return std::nullopt;
  double twice_area = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2& a = v_in[k];
    const Vec2& b = v_in[(k + 1) % n];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  if (!(std::abs(twice_area) > 0.0)) return std::nullopt;
  const double orient = twice_area > 0.0 ? 1.0 : -1.0;
  // Nearest point q0 and whether o is outside.
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  Vec2 q0 = Vec2::Zero(), nrm = Vec2::Zero();
  double d = 0.0;
  for (int e = 0; e < n; ++e) {
    const Vec2& a = v_in[e];
    const Vec2 ed = v_in[(e + 1) % n] - a;
    const Vec2 ao = o - a;
    const double cross = ed.x() * ao.y() - ed.y() * ao.x();
    if (orient * cross < 0.0) inside = false;
    const double len2 = ed.squaredNorm();
    if (!(len2 > 0.0)) continue;
    const double t = ao.dot(ed) / len2;
    if (t > 0.0 && t < 1.0) {
      // Foot inside the edge: the distance from the cross product keeps its
      // relative precision; the frame's normal is the edge's.
      const double len = std::sqrt(len2);
      const double dist = std::abs(cross) / len;
      if (dist * dist < best) {
        best = dist * dist;
        d = dist;
        q0 = a + t * ed;
        nrm = -std::copysign(1.0, cross) * Vec2(-ed.y(), ed.x()) / len;  // away from o
      }
    } else {
      const Vec2& q = t <= 0.0 ? a : v_in[(e + 1) % n];
      const double dist2 = (q - o).squaredNorm();
      if (dist2 < best) {
        best = dist2;
        d = std::sqrt(dist2);
        q0 = q;
        nrm = (q - o) / d;
      }
    }
  }
  if (inside || !(d > 0.0) || !std::isfinite(d)) return std::nullopt;
  const Vec2 tan(-nrm.y(), nrm.x());

  const double scale = std::exp(-0.5 * d * d) / (2.0 * kPi);
  if (scale == 0.0) return 0.0;  // every moment underflows

  boost::container::small_vector<Vec2, kInline> v(v_in.size());
  double xi_max = 0.0, reach = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2 w = v_in[k] - q0;
    v[k] = Vec2(std::max(0.0, w.dot(nrm)), w.dot(tan));
    xi_max = std::max(xi_max, v[k].x());
    reach = std::max(reach, (v_in[k] - c).norm());
  }
  const double xi_c = (c - q0).dot(nrm), eta_c = (c - q0).dot(tan);
  begin(NearestFrame{nrm, tan, xi_c, eta_c});
  // Dropped region: psi2 / psi2(q0) < e^{-cut} there, times at most the
  // polygon's area and |u|^3 <= reach^3; cut keeps that below 1e-20 of the
  // value at q0's neighbourhood (derivation: the result is at least
  // e^{-1} * min(1, 1/d) * min(1, width) * ... of that value).
  const double cut = 60.0 + 3.0 * std::log1p(reach) + std::log1p(std::abs(twice_area));
  const double eta_cut = std::sqrt(2.0 * cut);
  const double xi_cut = -d + std::sqrt(d * d + 2.0 * cut);
  const double xi_end = std::min(xi_max, xi_cut);

  boost::container::small_vector<double, 4 * kInline + 2> breaks;
  breaks.push_back(0.0);
  for (const Vec2& p : v) {
    if (p.x() > 0.0 && p.x() < xi_end) breaks.push_back(p.x());
  }
  breaks.push_back(xi_end);
  std::sort(breaks.begin(), breaks.end());
  // Where a chord end crosses +-eta_cut its clipped value kinks: break there
  // too, so that on every piece each clipped end is linear or constant.
  {
    const std::size_t count = breaks.size();
    boost::container::small_vector<double, kInline + 2> lo_at(count), hi_at(count);
    boost::container::small_vector<bool, kInline + 2> has_chord(count);
    for (std::size_t k = 0; k < count; ++k) {
      has_chord[k] = ChordAt(v, breaks[k], lo_at[k], hi_at[k]);
    }
    for (std::size_t k = 0; k + 1 < count; ++k) {
      const double a = breaks[k], b = breaks[k + 1];
      if (!(b > a) || !has_chord[k] || !has_chord[k + 1]) continue;
      const double lo_a = lo_at[k], hi_a = hi_at[k], lo_b = lo_at[k + 1], hi_b = hi_at[k + 1];
      for (const auto& [ya, yb] : {std::pair{lo_a, lo_b}, std::pair{hi_a, hi_b}}) {
        for (double level : {-eta_cut, eta_cut}) {
          if ((ya - level) * (yb - level) < 0.0)
            breaks.push_back(a + (level - ya) / (yb - ya) * (b - a));
        }
      }
    }
    std::sort(breaks.begin(), breaks.end());
  }

  auto exponent = [d](double x) { return x * (d + 0.5 * x); };
  // The chord at every break, once.
  const std::size_t nb = breaks.size();
  boost::container::small_vector<double, 4 * kInline + 2> lo_at(nb), hi_at(nb);
  boost::container::small_vector<bool, 4 * kInline + 2> has_chord(nb);
  for (std::size_t k = 0; k < nb; ++k) has_chord[k] = ChordAt(v, breaks[k], lo_at[k], hi_at[k]);
  NodeBatch batch;
  for (std::size_t k = 0; k + 1 < nb; ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    if (!(b > a)) continue;
    if (!has_chord[k] || !has_chord[k + 1]) continue;
    const double lo_a = lo_at[k], hi_a = hi_at[k], lo_b = lo_at[k + 1], hi_b = hi_at[k + 1];
    auto clip = [eta_cut](double y) { return std::clamp(y, -eta_cut, eta_cut); };
    const double move =
        std::max(std::abs(clip(lo_b) - clip(lo_a)), std::abs(clip(hi_b) - clip(hi_a)));
    const double growth = exponent(b) - exponent(a);
    const double width = b - a;
    const bool short_piece =
        growth <= kShortPieceEfolds && move <= kShortPieceChordMove && width <= kShortPieceWidth;
    const bool medium_piece =
        growth <= kMediumPieceEfolds && move <= kMediumPieceChordMove && width <= kMediumPieceWidth;
    const PanelRule& rule = short_piece    ? PanelRules()[0]
                            : medium_piece ? PanelRules()[1]
                                           : PanelRules()[2];
    const std::size_t gn = rule.size;
    const int panels = short_piece || medium_piece
                           ? 1
                           : std::max(1,
                                      static_cast<int>(std::ceil(std::max(
                                          growth / kPanelEfolds, move / kPanelChordMove))));
    const double step = (b - a) / panels;
    for (int pnl = 0; pnl < panels; ++pnl) {
      const double pa = a + pnl * step;
      const double pb = pnl + 1 == panels ? b : pa + step;
      const double m = 0.5 * (pa + pb), h = 0.5 * (pb - pa);
      // The panel's nodes, then their clipped chords (linear in xi on the
      // piece), in loops over arrays.
      std::array<double, PanelRule::kMaxSize> x, w, lo, hi;
      for (std::size_t i = 0; i < gn; ++i) {
        x[i] = m + h * rule.x[i];
        w[i] = rule.w[i] * h;
      }
      for (std::size_t i = 0; i < gn; ++i) {
        const double t = (x[i] - a) / (b - a);
        lo[i] = std::max(lo_a + t * (lo_b - lo_a), -eta_cut);
        hi[i] = std::min(hi_a + t * (hi_b - hi_a), eta_cut);
      }
      if (batch.size() + gn > NodeBatch::kCapacity) batch.Flush(centre, node_visit);
      for (std::size_t i = 0; i < gn; ++i) {
        if (hi[i] > lo[i]) batch.Add(w[i], exponent(x[i]), x[i] - xi_c, lo[i], hi[i]);
      }
    }
  }
  batch.Flush(centre, node_visit);
  return scale;
}

}  // namespace

std::optional<PolygonMoments> StandardMomentsAboutPoint(const Points& v_in,
                                                        const Vec2& o,
                                                        const Vec2& c) {
  // acc[a][b] = \int U^a W^b ..., a + b <= 3.
  std::array<std::array<double, 4>, 4> acc{};
  NearestFrame frame_of;
  const std::optional<double> scale = NearestPointQuadrature(
      v_in,
      o,
      c,
      [&](const NearestFrame& f) { frame_of = f; },
      [&](double) { return frame_of.eta_c; },
      [&](std::size_t count,
          const double* g,
          const double* u,
          const std::array<const double*, 4>& inner) {
        std::array<std::array<double, 4>, 4> sum = acc;
        for (std::size_t i = 0; i < count; ++i) {
          double upow = g[i];
          for (int ia = 0; ia <= 3; ++ia) {
            for (int ib = 0; ia + ib <= 3; ++ib) sum[ia][ib] += upow * inner[ib][i];
            upow *= u[i];
          }
        }
        acc = sum;
      });
  if (!scale) return std::nullopt;
  if (*scale == 0.0) return PolygonMoments{};  // every moment underflows
  const Vec2& nrm = frame_of.nrm;
  const Vec2& tan = frame_of.tan;
  for (auto& row : acc) {
    for (double& x : row) x *= *scale;
  }
  // Back to the frame of z: u = R (U, W) with R = [n t]; the accumulators,
  // indexed [number of U factors][number of W factors], are the moments of
  // (U, W).
  PolygonMoments frame;
  frame.m0 = acc[0][0];
  frame.m1 = Vec2(acc[1][0], acc[0][1]);
  frame.m2 << acc[2][0], acc[1][1], acc[1][1], acc[0][2];
  frame.m3 = Eigen::Vector4d(acc[3][0], acc[2][1], acc[1][2], acc[0][3]);
  return MapMoments(frame, (Eigen::Matrix2d() << nrm.x(), tan.x(), nrm.y(), tan.y()).finished());
}

std::optional<SitePairIntegrals> StandardSitePairAboutPoint(
    const Points& v_in, const Vec2& o, const Vec2& c, const Eigen::Matrix2d& map, const Vec2& r) {
  // In the frame, q - p = map (U nrm + W tan) = U a1 + W a2 with a1 = map nrm,
  // a2 = map tan. At fixed U the weight |q - p|^2 is a quadratic in W; with
  // a1 = a1_perp + k a2 (a1_perp orthogonal to a2, k = a1.a2 / |a2|^2) and
  // W' = W + k U, the distance along the chord from its point W* = -k U
  // nearest to p,
  //   q - p = U a1_perp + W' a2,   |q - p|^2 = U^2 |a1_perp|^2 + W'^2 |a2|^2,
  // a sum of two non-negative terms (eq. pair-square of docs/derivations.md).
  // a1_perp = det(A) / |a2|^2 (a2_y, -a2_x) with A = map [nrm tan], whose
  // determinant det(map) det[nrm tan] has no cancellation (map lower
  // triangular: l00 l11), so |a1_perp|^2 = det(A)^2 / |a2|^2 keeps its
  // relative precision however elongated the map is, where a1 - k a2 would
  // cancel. The chord moments I'_b about W* (ChordMoments about
  // eta* = eta_c + W*) then give every pair integral as sums of products of
  // non-negative weights and powers of (U, W') with the constant vectors
  // a1_perp and a2: nothing is mapped back through the nearly rank-one second
  // moments of an elongated cell (which lost cond(Sigma) eps). The cut
  // bounds the dropped region against the whitened weights |u|^k; in the
  // plane sigma_min^k |u|^k <= |q - p|^k <= sigma_max^k |u|^k (the singular
  // values of map), so the dropped part may grow relative to the result by
  // (sigma_max / sigma_min)^3 <= 1e6 at eigenvalue ratio 1e4: still below
  // 1e-14.
  Vec2 a1_perp = Vec2::Zero(), a2 = Vec2::Zero();
  double k = 0.0, perp2 = 0.0, par2 = 0.0, eta_c = 0.0;
  // acc[0] = \int psi2, then \int U, \int W', \int U^2, \int W'^2,
  // \int U^3, \int U W'^2, \int U^2 W', \int W'^3 (each times psi2).
  std::array<double, 9> acc{};
  const std::optional<double> scale = NearestPointQuadrature(
      v_in,
      o,
      c,
      [&](const NearestFrame& f) {
        const Vec2 a1 = map * f.nrm;
        a2 = map * f.tan;
        par2 = a2.squaredNorm();
        const double det = (map(0, 0) * map(1, 1) - map(0, 1) * map(1, 0)) *
                           (f.nrm.x() * f.tan.y() - f.nrm.y() * f.tan.x());
        a1_perp = (det / par2) * Vec2(a2.y(), -a2.x());
        perp2 = det * (det / par2);
        k = a1.dot(a2) / par2;
        eta_c = f.eta_c;
      },
      [&](double u) { return eta_c - k * u; },
      [&](std::size_t count,
          const double* g_of,
          const double* u_of,
          const std::array<const double*, 4>& inner) {
        double s0 = acc[0], s1 = acc[1], s2 = acc[2], s3 = acc[3], s4 = acc[4], s5 = acc[5],
               s6 = acc[6], s7 = acc[7], s8 = acc[8];
        for (std::size_t i = 0; i < count; ++i) {
          const double g = g_of[i], u = u_of[i];
          const double g0 = g * inner[0][i], g1 = g * inner[1][i], g2 = g * inner[2][i];
          s0 += g0;
          s1 += u * g0;
          s2 += g1;
          s3 += u * (u * g0);
          s4 += g2;
          s5 += u * (u * (u * g0));
          s6 += u * g2;
          s7 += u * (u * g1);
          s8 += g * inner[3][i];
        }
        acc = {s0, s1, s2, s3, s4, s5, s6, s7, s8};
      });
  if (!scale) return std::nullopt;
  SitePairIntegrals out;
  if (*scale == 0.0) return out;  // every integral underflows
  for (double& x : acc) x *= *scale;
  out.m = acc[0];
  out.first_p = a1_perp * acc[1] + a2 * acc[2];
  out.m_hat = perp2 * acc[3] + par2 * acc[4];
  // \int (q - p) |q - p|^2 phi = a1_perp \int U (U^2 |a1_perp|^2 + W'^2 |a2|^2)
  //                          + a2 \int W' (U^2 |a1_perp|^2 + W'^2 |a2|^2).
  const Vec2 third =
      a1_perp * (perp2 * acc[5] + par2 * acc[6]) + a2 * (perp2 * acc[7] + par2 * acc[8]);
  out.first_s_hat = third + r * out.m_hat;
  return out;
}

PolygonMoments ShiftMoments(const PolygonMoments& m, const Vec2& r, double& kappa) {
  // With w = q - s and u = q - c = w - r.
  PolygonMoments out;
  out.m0 = m.m0;
  out.m1 = m.m1 - r * m.m0;
  out.m2 = m.m2 - m.m1 * r.transpose() - r * m.m1.transpose() + (r * r.transpose()) * m.m0;
  out.m2(1, 0) = out.m2(0, 1);
  auto m2 = [&](int a, int b) { return m.m2(a, b); };
  auto m3 = [&](int a, int b, int c) { return m.m3[a + b + c]; };
  constexpr std::array<std::array<int, 3>, 4> kAxes = {
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}}};
  for (int o = 0; o < 4; ++o) {
    const auto& [a, b, c] = kAxes[o];
    out.m3[o] = m3(a, b, c) - (r[a] * m2(b, c) + r[b] * m2(a, c) + r[c] * m2(a, b)) +
                (r[a] * r[b] * m.m1[c] + r[a] * r[c] * m.m1[b] + r[b] * r[c] * m.m1[a]) -
                r[a] * r[b] * r[c] * m.m0;
  }
  const double second = out.m2.trace();
  const double terms = m.m2.trace() + 2.0 * std::abs(r.dot(m.m1)) + r.squaredNorm() * m.m0;
  kappa =
      second > 0.0 ? terms / second : (terms > 0.0 ? std::numeric_limits<double>::infinity() : 1.0);
  return out;
}

Vec2 NearestVertex(const Points& polygon, const Vec2& s) {
  Vec2 best = polygon.empty() ? s : polygon[0];
  for (const Vec2& q : polygon) {
    if ((q - s).squaredNorm() < (best - s).squaredNorm()) best = q;
  }
  return best;
}

bool PreferMomentsAboutPoint(double kappa, const Points& polygon, const Vec2& s, double scale) {
  if (kappa > kShiftConditionLimit) return true;
  double nearest2 = std::numeric_limits<double>::infinity(), reach2 = 0.0;
  for (const Vec2& q : polygon) {
    const double r2 = (q - s).squaredNorm();
    nearest2 = std::min(nearest2, r2);
    reach2 = std::max(reach2, r2);
  }
  return std::sqrt(nearest2 * reach2) > kCentralRoundingLimit * scale * scale;
}

Vec2 NearestBoundaryPoint(const Points& polygon, const Vec2& s) {
  const std::size_t n = polygon.size();
  double nearest2 = std::numeric_limits<double>::infinity();
  Vec2 q0 = polygon[0];
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = polygon[k];
    const Vec2 e = polygon[(k + 1) % n] - a;
    const double e2 = e.squaredNorm();
    const double t = e2 > 0.0 ? std::clamp((s - a).dot(e) / e2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + t * e;
    const double r2 = (q - s).squaredNorm();
    if (r2 < nearest2) {
      nearest2 = r2;
      q0 = q;
    }
  }
  return q0;
}

double PredictedShiftCondition(const Points& polygon, const Vec2& s, const Vec2& p) {
  if (polygon.empty()) return 1.0;
  const Vec2 q0 = NearestBoundaryPoint(polygon, s);
  const double near2 = (p - q0).squaredNorm();
  const double far2 = (p - s).squaredNorm();
  return near2 > 0.0 ? far2 / near2 : std::numeric_limits<double>::infinity();
}

SitePairIntegrals SitePairFromCentral(const PolygonMoments& m, const Vec2& r, double& kappa) {
  SitePairIntegrals out;
  out.m = m.m0;
  out.first_p = m.m1 - r * m.m0;
  out.m_hat = m.m2.trace() - 2.0 * r.dot(m.m1) + r.squaredNorm() * m.m0;
  const Vec2 w_w2(m.m3(0) + m.m3(2), m.m3(1) + m.m3(3));
  out.first_s_hat = w_w2 - 2.0 * m.m2 * r + r.squaredNorm() * m.m1;
  const double terms = m.m2.trace() + 2.0 * std::abs(r.dot(m.m1)) + r.squaredNorm() * m.m0;
  kappa = out.m_hat > 0.0 ? terms / out.m_hat
                          : (terms > 0.0 ? std::numeric_limits<double>::infinity() : 1.0);
  return out;
}

SitePairIntegrals SitePairFromAbout(const PolygonMoments& n, const Vec2& r) {
  SitePairIntegrals out;
  out.m = n.m0;
  out.first_p = n.m1;
  out.m_hat = n.m2.trace();
  out.first_s_hat = Vec2(n.m3(0) + n.m3(2), n.m3(1) + n.m3(3)) + r * out.m_hat;
  return out;
}

double CentralRouteCondition(const PolygonMoments& standard,
                             const EdgeSumSizes& sizes,
                             const Vec2& r,
                             double l,
                             const SitePairIntegrals& pair) {
  const PolygonMoments& k = standard;
  const double rn = r.norm();
  const std::array<double, 4>& size = sizes.order;
  const double k0 = std::max(k.m0, size[0]);
  const double k1 = std::max(k.m1.norm(), size[1]);
  const double k2t = std::max(k.m2.trace(), size[2]);
  const double k2n = std::max(k.m2.norm(), size[2]);
  const double k3 = std::max(
      std::abs(k.m3[0]) + std::abs(k.m3[1]) + std::abs(k.m3[2]) + std::abs(k.m3[3]), size[3]);
  const double first = l * k1 + rn * k0;
  const double second = l * l * k2t + 2.0 * rn * l * k1 + rn * rn * k0;
  const double third = l * l * l * k3 + 2.0 * rn * l * l * k2n + rn * rn * l * k1;
  if (!(pair.m > 0.0 && pair.m_hat > 0.0)) {
    return second > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  }
  const double third_scale = rn * pair.m_hat + pair.m_hat * std::sqrt(pair.m_hat / pair.m);
  return std::max(
      {first / std::sqrt(pair.m * pair.m_hat), second / pair.m_hat, third / third_scale});
}

}  // namespace covgame::internal

namespace covgame {

namespace internal {

std::optional<PolygonMoments> IsotropicMomentsAboutPoint(const Points& polygon,
                                                         const Vec2& s,
                                                         double sigma,
                                                         const Vec2& c) {
  const Vec2 anchor = NearestVertex(polygon, s);
  Points v(polygon.size());
  for (std::size_t k = 0; k < polygon.size(); ++k) v[k] = (polygon[k] - anchor) / sigma;
  std::optional<PolygonMoments> out =
      StandardMomentsAboutPoint(v, (s - anchor) / sigma, (c - anchor) / sigma);
  if (out) {
    out->m1 *= sigma;
    out->m2 *= sigma * sigma;
    out->m3 *= sigma * sigma * sigma;
  }
  return out;
}

namespace {

// The polygon whitened about its vertex nearest to s, L^{-1}(v - anchor):
// the frame of both anisotropic routes about a point.
Points WhitenedAboutNearestVertex(const Points& polygon,
                                  const Vec2& s,
                                  const GaussianCovariance& cov,
                                  Vec2& anchor) {
  anchor = NearestVertex(polygon, s);
  Points v(polygon.size());
  for (std::size_t k = 0; k < polygon.size(); ++k) v[k] = Whiten(polygon[k] - anchor, cov);
  return v;
}

}  // namespace

std::optional<PolygonMoments> AnisotropicMomentsAboutPoint(const Points& polygon,
                                                           const Vec2& s,
                                                           const GaussianCovariance& cov,
                                                           const Vec2& c) {
  Vec2 anchor;
  const Points v = WhitenedAboutNearestVertex(polygon, s, cov, anchor);
  std::optional<PolygonMoments> out =
      StandardMomentsAboutPoint(v, Whiten(s - anchor, cov), Whiten(c - anchor, cov));
  if (out) out = UnwhitenMoments(*out, cov);
  return out;
}

std::optional<SitePairIntegrals> AnisotropicSitePairAboutPoint(const Points& polygon,
                                                               const Vec2& s,
                                                               const GaussianCovariance& cov,
                                                               const Vec2& p) {
  Vec2 anchor;
  const Points v = WhitenedAboutNearestVertex(polygon, s, cov, anchor);
  return StandardSitePairAboutPoint(
      v, Whiten(s - anchor, cov), Whiten(p - anchor, cov), cov.chol, p - s);
}

}  // namespace internal

PolygonMoments GaussianPolygonMomentsAbout(const Points& polygon,
                                           const Vec2& s,
                                           double sigma,
                                           const Vec2& c) {
  double kappa = 1.0;
  const PolygonMoments shifted =
      internal::ShiftMoments(GaussianPolygonMoments(polygon, s, sigma), c - s, kappa);
  if (kappa <= kShiftConditionLimit) return shifted;
  const std::optional<PolygonMoments> direct =
      internal::IsotropicMomentsAboutPoint(polygon, s, sigma, c);
  return direct ? *direct : shifted;
}

namespace internal {

SitePairIntegrals IsotropicSitePairIntegrals(
    const Points& polygon, const Vec2& s, double sigma, const Vec2& p, EdgeTermSource& source) {
  const Vec2 r = p - s;
  // A pair whose shift is predicted ill-conditioned goes straight to the
  // moments about p (exact for any s outside the cell), saving the central
  // moments it would discard; they return nullopt when s is inside.
  if (PredictedShiftCondition(polygon, s, p) > kShiftConditionLimit) {
    if (const std::optional<PolygonMoments> about =
            IsotropicMomentsAboutPoint(polygon, s, sigma, p)) {
      return SitePairFromAbout(*about, r);
    }
  }
  const PolygonMoments central = GaussianPolygonMoments(polygon, s, sigma, source);
  double kappa = 1.0;
  const SitePairIntegrals pair = SitePairFromCentral(central, r, kappa);
  if (!PreferMomentsAboutPoint(kappa, polygon, s, sigma)) return pair;
  const std::optional<PolygonMoments> about = IsotropicMomentsAboutPoint(polygon, s, sigma, p);
  return about ? SitePairFromAbout(*about, r) : pair;
}

}  // namespace internal

SitePairIntegrals GaussianSitePairIntegrals(const Points& polygon,
                                            const Vec2& s,
                                            double sigma,
                                            const Vec2& p) {
  internal::EdgeTermSource plain;
  return internal::IsotropicSitePairIntegrals(polygon, s, sigma, p, plain);
}

}  // namespace covgame
