// The mass beyond one edge (the far-regime mass term of
// internal::ComputeGaussianEdgeTerms), against a long-double reference, over
// distances, edge positions and lengths where it is computed by certified
// Gauss-Legendre panels (and, for edges that reach past 2 lo, by Owen's T).
// Also the near-regime fan triangle, whose Owen's T is taken to an absolute
// tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <sstream>
#include <string>

#include "covgame/integrals/gaussian_moments.h"

namespace covgame {
namespace {

using Real = long double;

// B(h, lo, hi) = (h / 2 pi) \int_lo^hi exp(-(h^2 + tau^2)/2) / (h^2 + tau^2) dtau
// for 0 <= lo < hi, by 20-point Gauss-Legendre on panels of half-width
// w <= min(h / 2, 1 / (4 (1 + tau_max))). On each panel the integrand is
// analytic in the Bernstein ellipse rho = 3 (semi-minor axis 4w/3 < h: the
// poles +-ih stay outside) and grows there by at most exp(5/3 tau w + w^2)
// (< 2) in its exponential and by 1 / (1 - (2/3)^2) (< 2) in its
// denominator, so the per-panel error is below
// (64/15) 4 3^-40 / 8 (~ 2e-19) of the panel's size: far below the 1e-16 the
// library is checked at. Beyond tau^2 = lo^2 + 150 the integrand is below
// e^-75 of its value at lo and the rest is dropped.
Real ReferenceBeyondEdgeMass(Real h, Real lo, Real hi) {
  using Gauss = boost::math::quadrature::gauss<Real, 20>;
  const Real top = std::min(hi, std::sqrt(lo * lo + 150));
  const Real half_width = std::min(h / 2, 1 / (4 * (1 + top)));
  const int panels = static_cast<int>(std::ceil((top - lo) / (2 * half_width)));
  const Real step = (top - lo) / panels;
  auto f = [h](Real tau) {
    const Real r2 = h * h + tau * tau;
    return std::exp(-r2 / 2) / r2;
  };
  Real total = 0;
  for (int k = 0; k < panels; ++k) total += Gauss::integrate(f, lo + k * step, lo + (k + 1) * step);
  return h * total / (2 * boost::math::constants::pi<Real>());
}

// Largest relative error over a set of cases, and where it occurred.
struct Worst {
  double error = 0.0;
  std::string where;
  void Add(double err, double h, double lo, double length, int side) {
    if (!(err <= error)) {  // NaN counts as worst
      std::ostringstream os;
      os << "h=" << h << " lo=" << lo << " length=" << length << " side=" << side;
      error = err;
      where = os.str();
    }
  }
};

// The library's B for the edge from (ta, -h) to (tb, -h) (arc positions ta,
// tb, the origin at distance h on the inner side). Every input is a dyadic
// rational, so the edge's h, ta and tb are exact in double.
double LibraryBeyondEdgeMass(double h, double ta, double tb) {
  const internal::GaussianEdgeTerms terms = internal::ComputeGaussianEdgeTerms(
      Vec2(ta, -h), Vec2(tb, -h), internal::MassFormula::kBeyondEdge);
  return -terms.mass_term;
}

// Edges no longer than their distance lo from the foot (length <= lo) always
// take the quadrature, whose truncation error is certified below 1e-15
// relative; the rest is rounding: positive sums of at most a few hundred
// terms, each an exp and a division within an ulp or two, and the scale
// exp(-(h^2 + lo^2)/2) with an exact argument here (dyadic inputs), so 2e-15
// (measured: 5e-16). Longer edges may take Owen's T, whose Boost
// implementation is good to a few 1e-14 at h = 16 (measured 2.8e-14): they
// are held to the game's per-pair contract, kExact.
constexpr double kQuadratureBound = 2e-15;
constexpr double kExact = 1e-12;

TEST(BeyondEdgeMass, MatchesLongDoubleReference) {
  Worst quadrature, any;
  const double kHs[] = {1.0 / 128, 0.125, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0};
  const double kLos[] = {0.0, 0.125, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0};
  const double kLengths[] = {1.0 / 64, 0.25, 1.0, 4.0, 16.0, 64.0};
  for (double h : kHs) {
    for (double lo : kLos) {
      for (double length : kLengths) {
        const double hi = lo + length;
        const Real ref = ReferenceBeyondEdgeMass(h, lo, hi);
        // Both sides of the foot: [lo, hi] and its mirror [-hi, -lo].
        for (int side : {1, -1}) {
          const double got =
              side > 0 ? LibraryBeyondEdgeMass(h, lo, hi) : LibraryBeyondEdgeMass(h, -hi, -lo);
          const double err = static_cast<double>(std::abs((got - ref) / ref));
          any.Add(err, h, lo, length, side);
          if (length <= lo) quadrature.Add(err, h, lo, length, side);
        }
      }
    }
  }
  EXPECT_LE(quadrature.error, kQuadratureBound) << quadrature.where;
  EXPECT_LE(any.error, kExact) << any.where;
}

// The near-regime mass term: the fan triangle (O, (ta, -h), (tb, -h)), whose
// mass is the wedge's angle at O over 2 pi minus the mass beyond the edge.
// The library forms it as V(h, tb/h) - V(h, ta/h) with
// V(h, a) = atan(a)/2pi - T(h, a) for h >= 1, taking T to an absolute
// error below 1e-16 of atan(a)/2pi. Its error is therefore measured
// against the scale those terms have, S = (atan(|ta|/h) + atan(|tb|/h))/2pi:
// the atans and the subtractions round to an ulp or two of S each and the
// T values add at most 1e-16 S (2e-16 for both ends), so 1e-15 S
// (measured: 3.1e-16 S, 3.8e-16 S on the scalar path; 9.1e-14 S when T is
// taken to 1e-12 instead).
double LibraryFanTriangleMass(double h, double ta, double tb) {
  const internal::GaussianEdgeTerms terms =
      internal::ComputeGaussianEdgeTerms(Vec2(ta, -h), Vec2(tb, -h), internal::MassFormula::kFan);
  return terms.mass_term;
}

TEST(FanTriangleMass, MatchesLongDoubleReference) {
  constexpr Real kTwoPi = 2 * boost::math::constants::pi<Real>();
  Worst worst;
  const double kHs[] = {1.0, 1.25, 1.75, 2.5, 3.5, 5.0, 7.0, 9.0};
  const double kEnds[] = {-24.0, -6.0, -2.0, -1.0, -0.25, 0.0, 0.125, 0.5, 1.5, 3.0, 8.0, 20.0};
  for (double h : kHs) {
    for (double ta : kEnds) {
      for (double tb : kEnds) {
        if (!(tb > ta)) continue;
        const Real hl = h;
        const Real angle = std::atan2(hl * (Real(tb) - ta), hl * hl + Real(ta) * tb);
        Real beyond;
        if (ta < 0.0 && tb > 0.0) {
          beyond = ReferenceBeyondEdgeMass(h, 0, tb) + ReferenceBeyondEdgeMass(h, 0, -ta);
        } else if (ta >= 0.0) {
          beyond = ReferenceBeyondEdgeMass(h, ta, tb);
        } else {
          beyond = ReferenceBeyondEdgeMass(h, -tb, -ta);
        }
        const Real ref = angle / kTwoPi - beyond;
        const double scale =
            (std::atan(std::abs(ta) / h) + std::atan(std::abs(tb) / h)) / (2.0 * std::acos(-1.0));
        const double err =
            static_cast<double>(std::abs(LibraryFanTriangleMass(h, ta, tb) - ref)) / scale;
        worst.Add(err, h, ta, tb - ta, 1);
      }
    }
  }
  EXPECT_LE(worst.error, 1e-15) << worst.where;
}

}  // namespace
}  // namespace covgame
