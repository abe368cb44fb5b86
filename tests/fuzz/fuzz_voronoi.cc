// Fuzzes the clipped Voronoi partition (ComputeClippedVoronoi) on random
// convex domains and site sets, with near-degenerate sites: on vertices and
// edges of the domain, collinear, nearly coincident (down to below the
// coincidence tolerance), and arbitrary doubles (outside, NaN, inf).
//
// Either the call throws std::invalid_argument and the sites justify it (a
// non-finite site, a site outside the domain, two sites closer than
// CoincidentSiteDistance), or it returns one cell per site and
// the cells tile the domain: every cell is a counter-clockwise polygon that
// contains its site, boundary edges lie on the domain side they name, every
// vertex of cell i is no closer to another site than to p_i, and the cell
// areas sum to the domain area.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "covgame/geometry/clipped_voronoi.h"
#include "fuzz_support.h"
#include "geometry_inputs.h"

namespace covgame {
namespace {

// Rounding of cell vertices, in diameters. A vertex is the intersection of
// bisectors; for sites d apart its error is ~1e-16 diameters times diam / d
// (the bisector's direction comes from p_k - p_i). 1e-13 * diam / d leaves
// three orders of magnitude over that, with a floor of kVertexRelFloor for
// well-separated sites (the bound of tests/geometry/clipped_voronoi_test.cc).
constexpr double kVertexRelPerSeparation = 1e-13;
constexpr double kVertexRelFloor = 1e-9;
// The cell areas sum to the domain area up to the shoelace rounding (~1e-14
// relative, see clipped_voronoi_test.cc's kAreaRel) plus the slivers that
// the vertex rounding above can open or overlap along each edge (vertex error
// times the total edge length).
constexpr double kAreaRel = 1e-12;
// The cells come back in absolute coordinates, each vertex rounded to its
// ulp (eps |v|), and the checks below form their distances there too: for a
// domain a few 1e-6 wide at |v| ~ 100, that rounding (1e-14) exceeds the
// relative bounds above. Four ulps cover a vertex and the differences taken
// from it.
constexpr double kRoundingPerCoordinate = 4.0 * std::numeric_limits<double>::epsilon();

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double MinSeparation(const Points& sites) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sites.size(); ++i) {
    for (std::size_t k = i + 1; k < sites.size(); ++k)
      d = std::min(d, (sites[i] - sites[k]).norm());
  }
  return d;
}

Vec2 ConsumeSite(FuzzedDataProvider& in, const ConvexPolygon& domain, const Points& sites) {
  const double diam = domain.diameter();
  const int kind = in.ConsumeIntegralInRange<int>(0, 5);
  if (sites.empty() || kind <= 2) return fuzz::ConsumePointIn(in, domain);
  const Vec2& a = sites[in.ConsumeIntegralInRange<std::size_t>(0, sites.size() - 1)];
  const Vec2& b = sites[in.ConsumeIntegralInRange<std::size_t>(0, sites.size() - 1)];
  switch (kind) {
    case 3:  // nearly coincident with a: 1e-15 .. 1e-6 diameters away
    {
      const double angle = in.ConsumeFloatingPointInRange<double>(0.0, 6.3);
      return a + fuzz::PowerOfTen(in, -15, -6) * diam * Vec2(std::cos(angle), std::sin(angle));
    }
    case 4:  // collinear with a and b (inside: the domain is convex)
      return a + in.ConsumeProbability<double>() * (b - a);
    default:  // any double
      return Vec2(in.ConsumeFloatingPoint<double>(), in.ConsumeFloatingPoint<double>());
  }
}

// Site i's exact cell, by clipping the domain with the bisector half-plane
// of every other site in long double (an independent reference): its area
// and perimeter, in the frame of site i.
struct ReferenceCell {
  long double area = 0.0L;
  long double perimeter = 0.0L;
};

ReferenceCell ExactCell(const ConvexPolygon& domain, const Points& sites, int i) {
  using P = std::pair<long double, long double>;
  const long double px = sites[i].x(), py = sites[i].y();
  std::vector<P> poly;
  for (const Vec2& v : domain.vertices()) poly.emplace_back(v.x() - px, v.y() - py);
  for (int k = 0; k < static_cast<int>(sites.size()) && !poly.empty(); ++k) {
    if (k == i) continue;
    // Keep q with q . d <= |d|^2 / 2, d = p_k - p_i (closer to p_i).
    const long double dx = sites[k].x() - px, dy = sites[k].y() - py;
    const long double half = 0.5L * (dx * dx + dy * dy);
    std::vector<P> out;
    for (std::size_t a = 0; a < poly.size(); ++a) {
      const P& u = poly[a];
      const P& w = poly[(a + 1) % poly.size()];
      const long double fu = u.first * dx + u.second * dy - half;
      const long double fw = w.first * dx + w.second * dy - half;
      if (fu <= 0.0L) out.push_back(u);
      if ((fu < 0.0L && fw > 0.0L) || (fu > 0.0L && fw < 0.0L)) {
        const long double s = fu / (fu - fw);
        out.emplace_back(u.first + s * (w.first - u.first), u.second + s * (w.second - u.second));
      }
    }
    poly = std::move(out);
  }
  ReferenceCell cell;
  for (std::size_t a = 0; a < poly.size(); ++a) {
    const P& u = poly[a];
    const P& w = poly[(a + 1) % poly.size()];
    cell.area += 0.5L * (u.first * w.second - u.second * w.first);
    cell.perimeter += std::hypot(w.first - u.first, w.second - u.second);
  }
  return cell;
}

void CheckRejection(const ConvexPolygon& domain, const Points& sites, const std::string& what) {
  const double diam = domain.diameter();
  for (const Vec2& p : sites) {
    if (!p.allFinite() || !domain.Contains(p, kSiteOutsideTolerance * diam)) return;
  }
  // The implementation compares distances in a frame shifted to the
  // domain's centroid: each shifted coordinate rounds by up to eps of the
  // coordinates' magnitude (1.4e-17 for sites 1.4e-13 apart at |p| ~ 1, 1e-4
  // of that tolerance), so allow kRoundingPerCoordinate of it at the
  // threshold, and 1e-6 relative for the squared comparison.
  double magnitude = 0.0;
  for (const Vec2& v : domain.vertices()) magnitude = std::max(magnitude, v.cwiseAbs().maxCoeff());
  FUZZ_CHECK(MinSeparation(sites) <
                 (1.0 + 1e-6) * CoincidentSiteDistance(domain) + kRoundingPerCoordinate * magnitude,
             "rejected valid sites: " + what);
}

void CheckPartition(const ConvexPolygon& domain,
                    const Points& sites,
                    const std::vector<VoronoiCell>& cells) {
  const int m = static_cast<int>(sites.size());
  const double diam = domain.diameter();
  const double separation = std::min(MinSeparation(sites), diam);
  double magnitude = 0.0;
  for (const Vec2& v : domain.vertices()) magnitude = std::max(magnitude, v.cwiseAbs().maxCoeff());
  const double vertex_tol =
      std::max(kVertexRelFloor, kVertexRelPerSeparation * diam / separation) * diam +
      kRoundingPerCoordinate * magnitude;
  FUZZ_CHECK(static_cast<int>(cells.size()) == m, "one cell per site");
  double total_area = 0.0;
  double total_length = 0.0;
  for (int i = 0; i < m; ++i) {
    const VoronoiCell& cell = cells[i];
    const int n = static_cast<int>(cell.vertices.size());
    const std::string name = "cell " + std::to_string(i) + ": ";
    // A site outside the domain by less than kSiteOutsideTolerance counts as
    // inside, but the part of the domain nearest to it may be empty (e.g. two
    // sites 1e-10 diameters beyond a vertex, next to a site on it).
    if (n == 0 && !domain.Contains(sites[i])) continue;
    // A cell narrower than the vertices' rounding everywhere (a site at the
    // tip of a needle-shaped domain, next to sites a few 1e-10 diameters
    // away, or a cluster of sites at a needle's tip where the domain is
    // narrower than one rounding of its coordinates) may collapse to fewer
    // than 3 vertices, or keep 3 or more whose rounded positions enclose no
    // area: its exact area is then below its perimeter times the rounding.
    const double area = n >= 3 ? SignedArea(cell.vertices) : 0.0;
    if (n < 3 || !(area > 0.0)) {
      const ReferenceCell exact = ExactCell(domain, sites, i);
      FUZZ_CHECK(exact.area <= vertex_tol * exact.perimeter,
                 name + std::to_string(n) + " vertices enclosing area " + fuzz::Num(area) +
                     ", but its exact cell has area " + fuzz::Num(static_cast<double>(exact.area)) +
                     " and perimeter " + fuzz::Num(static_cast<double>(exact.perimeter)));
      // Its exact area is missing from the sum below: allow for it there.
      total_length += static_cast<double>(exact.perimeter);
      continue;
    }
    FUZZ_CHECK(cell.edge_neighbor.size() == cell.vertices.size() &&
                   cell.edge_domain_side.size() == cell.vertices.size(),
               name + "edge labels");
    FUZZ_CHECK(std::isfinite(area), name + "area not finite");
    total_area += area;
    for (int e = 0; e < n; ++e) {
      const Vec2& a = cell.vertices[e];
      const Vec2& b = cell.vertices[(e + 1) % n];
      FUZZ_CHECK(a.allFinite(), name + "vertex not finite");
      total_length += (b - a).norm();
      // The site is on the inner side of the edge's line. With a and b each
      // within vertex_tol (delta) of their exact positions, the cross product
      // (b - a) x (p_i - a) moves by at most delta (|b - a| + 2 |p_i - a|) +
      // 2 delta^2: on a short edge the rounding tilts its line, and the site
      // lies |p_i - a| away from it.
      const double cross_tol =
          vertex_tol * ((b - a).norm() + 2.0 * (sites[i] - a).norm() + 2.0 * vertex_tol);
      FUZZ_CHECK(Cross(b - a, sites[i] - a) >= -cross_tol,
                 name + "does not contain its site: cross product " +
                     fuzz::Num(Cross(b - a, sites[i] - a)) + ", tolerance " + fuzz::Num(cross_tol));
      const int k = cell.edge_neighbor[e];
      if (k == kDomainBoundary) {
        const int side = cell.edge_domain_side[e];
        FUZZ_CHECK(side >= 0 && side < domain.size(), name + "bad domain side");
        FUZZ_CHECK(std::abs(domain.EdgeDistance(side, a)) <= vertex_tol &&
                       std::abs(domain.EdgeDistance(side, b)) <= vertex_tol,
                   name + "boundary edge off its domain side");
      } else {
        FUZZ_CHECK(k >= 0 && k < m && k != i, name + "bad neighbour");
      }
      // Voronoi property at the vertex.
      const double own = (a - sites[i]).norm();
      for (int j = 0; j < m; ++j) {
        FUZZ_CHECK(own <= (a - sites[j]).norm() + vertex_tol,
                   name + "vertex " + fuzz::Num(a.x()) + ", " + fuzz::Num(a.y()) +
                       " closer to site " + std::to_string(j) + " by " +
                       fuzz::Num(own - (a - sites[j]).norm()) + ", tolerance " +
                       fuzz::Num(vertex_tol) + ", sites " + std::to_string(m));
      }
      FUZZ_CHECK(domain.Contains(a, vertex_tol), name + "vertex outside the domain");
    }
  }
  const double area_tol = kAreaRel * domain.area() + vertex_tol * total_length;
  FUZZ_CHECK(
      std::abs(total_area - domain.area()) <= area_tol,
      "cell areas sum to " + fuzz::Num(total_area) + ", domain area " + fuzz::Num(domain.area()));
}

}  // namespace
}  // namespace covgame

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace covgame;
  FuzzedDataProvider in(data, size);
  const std::optional<ConvexPolygon> domain = fuzz::ConsumeConvexPolygon(in);
  if (!domain) return 0;
  internal::VoronoiOptions options;
  options.search = static_cast<internal::NeighborSearch>(in.ConsumeIntegralInRange<int>(0, 2));
  const int m = in.ConsumeIntegralInRange<int>(1, 64);
  Points sites;
  for (int i = 0; i < m; ++i) sites.push_back(ConsumeSite(in, *domain, sites));
  std::string& context = fuzz::Context();
  context = "domain";
  for (const Vec2& v : domain->vertices())
    context += " " + fuzz::Num(v.x()) + "," + fuzz::Num(v.y());
  context += "; sites";
  for (const Vec2& p : sites) context += " " + fuzz::Num(p.x()) + "," + fuzz::Num(p.y());
  std::vector<VoronoiCell> cells;
  try {
    cells = internal::ComputeClippedVoronoi(*domain, sites, options);
  } catch (const std::invalid_argument& error) {
    CheckRejection(*domain, sites, error.what());
    return 0;
  }
  CheckPartition(*domain, sites, cells);
  return 0;
}
