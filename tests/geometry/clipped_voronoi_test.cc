#include "covgame/geometry/clipped_voronoi.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "covgame/common/threads.h"
#include "covgame/geometry/convex_polygon.h"

namespace covgame {
namespace {

using internal::NeighborSearch;
using internal::VoronoiOptions;

// Cell areas are sums of O(M) shoelace terms, each exact to a few ulps, so
// their total matches the domain area to ~1e-14 relative; 1e-12 leaves room
// for M = 1000 cells without hiding a missing or overlapping sliver (a lost
// cell of a 1000-site partition is ~1e-3 of the area).
constexpr double kAreaRel = 1e-12;
// Cell vertices come from intersecting bisectors; rounding is ~1e-15 of the
// diameter for well-separated sites and grows like 1/|p_i - p_k| for nearly
// coincident ones. 1e-9 (times the diameter) covers sites 1e-9 apart.
constexpr double kVertexRel = 1e-9;

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

ConvexPolygon Square(double side) {
  return ConvexPolygon({{0, 0}, {side, 0}, {side, side}, {0, side}});
}

// A random convex polygon: sorted random angles on an ellipse, off-origin.
ConvexPolygon RandomConvexPolygon(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  std::vector<double> angles(9);
  for (double& a : angles) a = angle(rng);
  std::sort(angles.begin(), angles.end());
  Points vertices;
  for (double a : angles)
    vertices.push_back(Vec2(300.0, -120.0) + Vec2(80.0 * std::cos(a), 45.0 * std::sin(a)));
  return ConvexPolygon(vertices);
}

// Uniform random points in the domain, by rejection from its bounding box.
Points RandomSites(const ConvexPolygon& domain, int m, std::uint32_t seed) {
  Vec2 lo = domain.vertices()[0];
  Vec2 hi = lo;
  for (const Vec2& v : domain.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x());
  std::uniform_real_distribution<double> uy(lo.y(), hi.y());
  Points sites;
  while (static_cast<int>(sites.size()) < m) {
    const Vec2 q(ux(rng), uy(rng));
    if (domain.Contains(q)) sites.push_back(q);
  }
  return sites;
}

// True when q lies in the convex CCW polygon, with slack `tolerance`.
bool CellContains(const VoronoiCell& cell, const Vec2& q, double tolerance) {
  const std::size_t n = cell.vertices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = cell.vertices[k];
    const Vec2& b = cell.vertices[(k + 1) % n];
    if (Cross(b - a, q - a) < -tolerance * (b - a).norm()) return false;
  }
  return true;
}

int BruteForceNearest(const Points& sites, const Vec2& q) {
  int best = 0;
  for (int k = 1; k < static_cast<int>(sites.size()); ++k) {
    if ((sites[k] - q).squaredNorm() < (sites[best] - q).squaredNorm()) best = k;
  }
  return best;
}

// Checks every property that defines a right clipped Voronoi partition.
// Returns the number of failed checks so callers can stop early.
void ExpectValidPartition(const ConvexPolygon& domain,
                          const Points& sites,
                          const std::vector<VoronoiCell>& cells,
                          int samples = 2000) {
  const double diam = domain.diameter();
  const double vertex_tol = kVertexRel * diam;
  const int m = static_cast<int>(sites.size());
  ASSERT_EQ(static_cast<int>(cells.size()), m);
  double total_area = 0.0;
  int failures = 0;
  auto fail = [&failures]() { return ++failures <= 10; };  // print at most 10
  for (int i = 0; i < m; ++i) {
    const VoronoiCell& cell = cells[i];
    const int n = static_cast<int>(cell.vertices.size());
    ASSERT_GE(n, 3) << "cell " << i;
    ASSERT_EQ(cell.edge_neighbor.size(), cell.vertices.size());
    ASSERT_EQ(cell.edge_domain_side.size(), cell.vertices.size());
    const double area = SignedArea(cell.vertices);
    EXPECT_GT(area, 0.0) << "cell " << i << " is not counter-clockwise";
    total_area += area;
    if (!CellContains(cell, sites[i], vertex_tol) && fail()) {
      ADD_FAILURE() << "site " << i << " is outside its own cell";
    }
    for (int e = 0; e < n; ++e) {
      const Vec2& a = cell.vertices[e];
      const Vec2& b = cell.vertices[(e + 1) % n];
      const int k = cell.edge_neighbor[e];
      // Convexity: each vertex turns left (or straight within rounding).
      const Vec2& c = cell.vertices[(e + 2) % n];
      if (Cross(b - a, c - b) < -vertex_tol * diam && fail()) {
        ADD_FAILURE() << "cell " << i << " is not convex at vertex " << (e + 1) % n;
      }
      if ((b - a).norm() <= 0.0 && fail()) ADD_FAILURE() << "cell " << i << " zero-length edge";
      if (k == kDomainBoundary) {
        const int side = cell.edge_domain_side[e];
        if ((side < 0 || side >= domain.size()) && fail()) {
          ADD_FAILURE() << "cell " << i << " edge " << e << " has bad side " << side;
          continue;
        }
        if ((std::abs(domain.EdgeDistance(side, a)) > vertex_tol ||
             std::abs(domain.EdgeDistance(side, b)) > vertex_tol) &&
            fail()) {
          ADD_FAILURE() << "cell " << i << " edge " << e << " is not on domain side " << side;
        }
        continue;
      }
      if (cell.edge_domain_side[e] != -1 && fail()) {
        ADD_FAILURE() << "cell " << i << " interior edge " << e << " has a domain side";
      }
      if ((k < 0 || k >= m || k == i) && fail()) {
        ADD_FAILURE() << "cell " << i << " edge " << e << " has bad neighbour " << k;
        continue;
      }
      // Both endpoints on the bisector of (i, k).
      for (const Vec2& v : {a, b}) {
        const double gap = (v - sites[i]).norm() - (v - sites[k]).norm();
        if (std::abs(gap) > vertex_tol && fail()) {
          ADD_FAILURE() << "cell " << i << " vertex " << v.transpose()
                        << " is not equidistant from sites " << i << " and " << k << " (" << gap
                        << ")";
        }
      }
      // Symmetry: cell k has the edge labelled i, from b to a.
      const VoronoiCell& other = cells[k];
      const int no = static_cast<int>(other.vertices.size());
      bool matched = false;
      for (int f = 0; f < no; ++f) {
        if (other.edge_neighbor[f] != i) continue;
        matched = matched || ((other.vertices[f] - b).norm() <= vertex_tol &&
                              (other.vertices[(f + 1) % no] - a).norm() <= vertex_tol);
      }
      if (!matched && fail()) {
        ADD_FAILURE() << "cell " << i << " edge " << e << " labelled " << k
                      << " has no matching edge labelled " << i << " in cell " << k;
      }
    }
  }
  EXPECT_NEAR(total_area, domain.area(), kAreaRel * domain.area());

  // Ownership: a random point found in cell i is no farther from p_i than
  // from the nearest site (ties within rounding allowed), and every point is
  // in some cell.
  std::mt19937 rng(12345);
  const Points probes = RandomSites(domain, samples, 777);
  for (const Vec2& q : probes) {
    int owner = -1;
    for (int i = 0; i < m && owner < 0; ++i) {
      if (CellContains(cells[i], q, 0.0)) owner = i;
    }
    if (owner < 0) {
      if (fail()) ADD_FAILURE() << "point " << q.transpose() << " is in no cell";
      continue;
    }
    const int nearest = BruteForceNearest(sites, q);
    if ((q - sites[owner]).norm() > (q - sites[nearest]).norm() + vertex_tol && fail()) {
      ADD_FAILURE() << "point " << q.transpose() << " lies in cell " << owner
                    << " but its nearest site is " << nearest;
    }
  }
  EXPECT_EQ(failures, 0);
}

std::vector<VoronoiCell> Compute(const ConvexPolygon& domain,
                                 const Points& sites,
                                 NeighborSearch search) {
  VoronoiOptions options;
  options.search = search;
  return internal::ComputeClippedVoronoi(domain, sites, options);
}

class RandomPartition : public ::testing::TestWithParam<int> {};

TEST_P(RandomPartition, SquareDomain) {
  const int m = GetParam();
  const ConvexPolygon domain = Square(1000.0);
  const Points sites = RandomSites(domain, m, 100 + static_cast<std::uint32_t>(m));
  {
    SCOPED_TRACE("default");
    ExpectValidPartition(domain, sites, ComputeClippedVoronoi(domain, sites));
  }
  if (m <= 100) {
    SCOPED_TRACE("k-d tree");
    ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kKdTree));
    SCOPED_TRACE("brute force");
    ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kBruteForce));
  }
}

TEST_P(RandomPartition, RandomConvexDomain) {
  const int m = GetParam();
  const ConvexPolygon domain = RandomConvexPolygon(7 + static_cast<std::uint32_t>(m));
  const Points sites = RandomSites(domain, m, 200 + static_cast<std::uint32_t>(m));
  ExpectValidPartition(domain, sites, ComputeClippedVoronoi(domain, sites));
  if (m <= 100) {
    SCOPED_TRACE("k-d tree");
    ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kKdTree));
  }
}

// Neighbouring cells list their common edge with bitwise identical end points
// (each vertex is computed once). EvaluateGame relies on this to integrate a
// shared edge once per adversary; an edge that failed it would only be
// integrated twice, so this guards speed, not correctness.
TEST(ClippedVoronoi, SharedEdgesHaveIdenticalEndPoints) {
  const ConvexPolygon domain = Square(1000.0);
  const Points sites = RandomSites(domain, 2000, 31);
  const std::vector<VoronoiCell> cells = ComputeClippedVoronoi(domain, sites);
  int interior = 0, identical = 0;
  for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
    const VoronoiCell& cell = cells[i];
    const int n = static_cast<int>(cell.vertices.size());
    for (int e = 0; e < n; ++e) {
      const int k = cell.edge_neighbor[e];
      if (k < 0) continue;
      ++interior;
      const VoronoiCell& other = cells[k];
      const int no = static_cast<int>(other.vertices.size());
      for (int f = 0; f < no; ++f) {
        if (other.edge_neighbor[f] == i && other.vertices[f] == cell.vertices[(e + 1) % n] &&
            other.vertices[(f + 1) % no] == cell.vertices[e]) {
          ++identical;
          break;
        }
      }
    }
  }
  ASSERT_GT(interior, 5000);
  EXPECT_EQ(identical, interior);
}

INSTANTIATE_TEST_SUITE_P(SiteCounts, RandomPartition, ::testing::Values(1, 2, 3, 10, 100, 1000));

TEST(ClippedVoronoi, SingleSiteCellIsTheDomain) {
  const ConvexPolygon domain = RandomConvexPolygon(3);
  const auto cells = ComputeClippedVoronoi(domain, {domain.centroid()});
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].vertices, domain.vertices());
  for (int k = 0; k < domain.size(); ++k) {
    EXPECT_EQ(cells[0].edge_neighbor[k], kDomainBoundary);
    EXPECT_EQ(cells[0].edge_domain_side[k], k);
  }
}

// Finds the rotation of `cell` that starts at `first`; -1 if none.
int FindVertex(const VoronoiCell& cell, const Vec2& first, double tol) {
  for (int k = 0; k < static_cast<int>(cell.vertices.size()); ++k) {
    if ((cell.vertices[k] - first).norm() <= tol) return k;
  }
  return -1;
}

// Expects `cell` to be the polygon `vertices` (CCW, any start vertex) with
// edge labels `neighbor` and domain sides `side`.
void ExpectCell(const VoronoiCell& cell,
                const Points& vertices,
                const std::vector<int>& neighbor,
                const std::vector<int>& side,
                double tol) {
  ASSERT_EQ(cell.vertices.size(), vertices.size());
  const int n = static_cast<int>(vertices.size());
  const int start = FindVertex(cell, vertices[0], tol);
  ASSERT_GE(start, 0) << "vertex " << vertices[0].transpose() << " missing";
  for (int k = 0; k < n; ++k) {
    const int j = (start + k) % n;
    EXPECT_NEAR((cell.vertices[j] - vertices[k]).norm(), 0.0, tol) << "vertex " << k;
    EXPECT_EQ(cell.edge_neighbor[j], neighbor[k]) << "edge " << k;
    EXPECT_EQ(cell.edge_domain_side[j], side[k]) << "edge " << k;
  }
}

TEST(ClippedVoronoi, PaperThreeAgentsInThe150Square) {
  // Paper, Section "Simulations": agents at (33,17), (45,35), (54,10) in the
  // square of side 150. By hand, the bisectors are
  //   (0,1): 2x + 3y = 156,  (0,2): 3x - y = 117,  (1,2): 9x - 25y = -117,
  // meeting at the circumcentre (507/11, 234/11).
  const ConvexPolygon domain = Square(150.0);
  const Points sites = {{33, 17}, {45, 35}, {54, 10}};
  const Vec2 centre(507.0 / 11.0, 234.0 / 11.0);
  // Hand-derived vertices are exact rationals; 1e-12 of the side is rounding.
  const double tol = 1e-12 * 150.0;
  for (NeighborSearch search : {NeighborSearch::kBruteForce, NeighborSearch::kKdTree}) {
    const auto cells = Compute(domain, sites, search);
    ExpectValidPartition(domain, sites, cells);
    // Domain edges: 0 bottom, 1 right, 2 top, 3 left.
    ExpectCell(cells[0], {{0, 0}, {39, 0}, centre, {0, 52}}, {-1, 2, 1, -1}, {0, -1, -1, 3}, tol);
    ExpectCell(
        cells[2], {{39, 0}, {150, 0}, {150, 58.68}, centre}, {-1, -1, 1, 0}, {0, 1, -1, -1}, tol);
    ExpectCell(cells[1],
               {{0, 52}, centre, {150, 58.68}, {150, 150}, {0, 150}},
               {0, 2, -1, -1, -1},
               {-1, -1, 1, 2, 3},
               tol);
  }
}

TEST(ClippedVoronoi, CollinearSitesGiveStrips) {
  // Sites on the line y = 40 with uneven spacing: the cells are the vertical
  // strips between midpoints. M = 50 uses the k-d tree with re-queries, since
  // every strip spans the whole height.
  const ConvexPolygon domain = Square(150.0);
  Points sites;
  for (int i = 0; i < 50; ++i) sites.push_back({1.0 + 3.0 * i + 0.7 * std::sin(i), 40.0});
  std::shuffle(sites.begin(), sites.end(), std::mt19937(5));
  const auto cells = ComputeClippedVoronoi(domain, sites);
  ExpectValidPartition(domain, sites, cells);
  Points sorted = sites;
  std::sort(
      sorted.begin(), sorted.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x(); });
  for (int i = 0; i < 50; ++i) {
    const auto it = std::find(sorted.begin(), sorted.end(), sites[i]);
    const int r = static_cast<int>(it - sorted.begin());
    const double left = r == 0 ? 0.0 : 0.5 * (sorted[r - 1].x() + sorted[r].x());
    const double right = r == 49 ? 150.0 : 0.5 * (sorted[r].x() + sorted[r + 1].x());
    EXPECT_NEAR(SignedArea(cells[i].vertices), 150.0 * (right - left), 1e-9) << "site " << i;
    EXPECT_EQ(cells[i].vertices.size(), 4u);
  }
}

TEST(ClippedVoronoi, CollinearSitesOnADiagonal) {
  const ConvexPolygon domain = Square(10.0);
  Points sites;
  for (int i = 0; i < 30; ++i) sites.push_back(Vec2(0.1 + 0.33 * i, 0.1 + 0.33 * i));
  ExpectValidPartition(domain, sites, ComputeClippedVoronoi(domain, sites));
  ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kBruteForce));
}

TEST(ClippedVoronoi, GridSitesWithCocircularVertices) {
  // A regular grid: every interior Voronoi vertex is shared by four cells, the
  // most degenerate case for labels. Cells are equal squares, the corner and
  // edge sites at the domain boundary included.
  const ConvexPolygon domain = Square(2.0);
  Points sites;
  for (int y = 0; y <= 2; ++y) {
    for (int x = 0; x <= 2; ++x) sites.push_back(Vec2(x, y));
  }
  const auto cells = ComputeClippedVoronoi(domain, sites);
  ExpectValidPartition(domain, sites, cells);
  for (int i = 0; i < 9; ++i) {
    const int on_boundary = (sites[i].x() != 1.0) + (sites[i].y() != 1.0);
    const double expected = on_boundary == 2 ? 0.25 : (on_boundary == 1 ? 0.5 : 1.0);
    EXPECT_NEAR(SignedArea(cells[i].vertices), expected, 1e-14) << "site " << i;
    EXPECT_EQ(cells[i].vertices.size(), 4u) << "site " << i;
  }
  // A finer grid through the k-d tree path.
  const ConvexPolygon big = Square(150.0);
  Points grid;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) grid.push_back(Vec2(3.75 + 7.5 * x, 3.75 + 7.5 * y));
  }
  const auto grid_cells = Compute(big, grid, NeighborSearch::kKdTree);
  ExpectValidPartition(big, grid, grid_cells);
  for (const VoronoiCell& cell : grid_cells) {
    EXPECT_NEAR(SignedArea(cell.vertices), 7.5 * 7.5, 1e-10);
    EXPECT_EQ(cell.vertices.size(), 4u);
  }
}

TEST(ClippedVoronoi, SitesOnTheBoundaryAndAtVertices) {
  const ConvexPolygon domain = RandomConvexPolygon(11);
  Points sites = domain.vertices();  // every domain vertex is a site
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = domain.size();
  for (int k = 0; k < 3 * n; ++k) {  // points on the edges
    const Vec2& a = domain.vertices()[k % n];
    const Vec2& b = domain.vertices()[(k + 1) % n];
    sites.push_back(a + u(rng) * (b - a));
  }
  for (const Vec2& p : RandomSites(domain, 40, 9)) sites.push_back(p);
  ExpectValidPartition(domain, sites, ComputeClippedVoronoi(domain, sites));
  ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kBruteForce));
}

TEST(ClippedVoronoi, NearlyCoincidentSites) {
  const ConvexPolygon domain = Square(150.0);
  const double gap = 1e-9 * domain.diameter();
  Points sites = RandomSites(domain, 30, 4);
  sites.push_back(sites[3] + Vec2(gap, 0.3 * gap));  // pair in the interior
  sites.push_back(Vec2(0, 0));                       // pair at a domain vertex
  sites.push_back(Vec2(gap, gap));
  sites.push_back(Vec2(150, 70));  // pair on an edge, across the edge normal
  sites.push_back(Vec2(150 - gap, 70));
  for (NeighborSearch search : {NeighborSearch::kBruteForce, NeighborSearch::kKdTree}) {
    const auto cells = Compute(domain, sites, search);
    ExpectValidPartition(domain, sites, cells, 4000);
    // The interior pair splits along its bisector: each gets an edge labelled
    // with the other.
    const int a = 3;
    const int b = 30;
    EXPECT_NE(std::find(cells[a].edge_neighbor.begin(), cells[a].edge_neighbor.end(), b),
              cells[a].edge_neighbor.end());
    EXPECT_NE(std::find(cells[b].edge_neighbor.begin(), cells[b].edge_neighbor.end(), a),
              cells[b].edge_neighbor.end());
  }
}

// A cluster of nearly collinear sites about 1e-10 diameters apart (0 and 3
// are just beyond the coincidence tolerance), seen from a site 0.2 diameters
// away: from there the bisectors with the cluster's sites are one line to
// within the clipping tolerance, and cell 5 labelled part of its boundary 1
// where cells 3, 8 and 2 each border it. The label repair once removed or
// reported that edge before the insertions of cells 8 and 2 covered it, and
// threw "cell 5 borders cell 1 but not conversely" (a fuzzer's input).
TEST(ClippedVoronoi, NearlyCollinearClusterSeenFromAfar) {
  const ConvexPolygon domain({{0.015568449044359767, -0.099999999999905637},
                              {0.025568449044359766, -0.099999999999905637},
                              {0.025568449044359766, -0.089999999999905642},
                              {0.015568449044359767, -0.089999999999905642}});
  const Points sites = {{0.023246209321280856, -0.097677760276826717},
                        {0.023246209322694871, -0.097677760276802944},
                        {0.023246209324108886, -0.097677760276779171},
                        {0.023246209321294998, -0.097677760276826481},
                        {0.023246223464245326, -0.097677760038994726},
                        {0.021122339418400339, -0.099751888420821208},
                        {0.015568449044359767, -0.099999999999905637},
                        {0.022664992876668694, -0.089999999999905642},
                        {0.023246209322507042, -0.097677760276806108}};
  for (NeighborSearch search : {NeighborSearch::kBruteForce, NeighborSearch::kKdTree}) {
    std::vector<VoronoiCell> cells;
    ASSERT_NO_THROW(cells = Compute(domain, sites, search));
    ExpectValidPartition(domain, sites, cells);
  }
}

// The same kind of cluster in a domain 1e-6 wide, at 1e-6 from the origin:
// sites 1, 7, 8 and 2 lie on a line about 4e-11 diameters apart, so their
// cells are strips whose bisectors the rounding of the sites (1e-21 against
// separations of 1e-16) turns by ~1e-5. Cell 6, 0.3 diameters away, sees the
// strip of 8 reach it (an edge 5e-5 diameters long, 7e-11 diameters from
// the bisector of 6 and 7), while cell 8's own clipping ends its strip at the
// cluster. Neither insertion nor removal applies, and the repair threw "cell
// 6 borders cell 8 but not conversely" (a fuzzer's input); the edge is now
// relabelled with the cluster site it is equidistant from. The cluster's
// strips are not resolved at that distance, so shared edges need not match
// point for point (ExpectValidPartition asks that to 1e-9 diameters); what
// holds is the labels' symmetry, each cell containing its site, the tiling
// of the domain's area, and every vertex being on the bisector it names to
// within the repair tolerance.
TEST(ClippedVoronoi, StripOfACollinearClusterEndingEarly) {
  const ConvexPolygon domain({{-9.9999999999999991e-06, -6.6406249999905645e-06},
                              {-8.9999999999999985e-06, -6.6406249999905645e-06},
                              {-8.9999999999999985e-06, -5.6406249999905648e-06},
                              {-9.9999999999999991e-06, -5.6406249999905648e-06}});
  const Points sites = {{-9.2322239723078893e-06, -6.4084010276826729e-06},
                        {-9.2322239721664873e-06, -6.4084010276802953e-06},
                        {-9.2322239720250853e-06, -6.4084010276779177e-06},
                        {-9.2322239723064748e-06, -6.4084010276826729e-06},
                        {-9.2322225580091625e-06, -6.4084010040354011e-06},
                        {-9.7901000976560341e-06, -6.430725097647029e-06},
                        {-9.1602738566327127e-06, -5.6406249999905648e-06},
                        {-9.2322239721071967e-06, -6.4084010276792983e-06},
                        {-9.2322239721852694e-06, -6.4084010276806112e-06}};
  const double diam = domain.diameter();
  for (NeighborSearch search : {NeighborSearch::kBruteForce, NeighborSearch::kKdTree}) {
    std::vector<VoronoiCell> cells;
    ASSERT_NO_THROW(cells = Compute(domain, sites, search));
    ASSERT_EQ(cells.size(), sites.size());
    double total_area = 0.0;
    double worst_gap = 0.0;
    for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
      const VoronoiCell& cell = cells[i];
      const int n = static_cast<int>(cell.vertices.size());
      ASSERT_GE(n, 3) << "cell " << i;
      EXPECT_GT(SignedArea(cell.vertices), 0.0) << "cell " << i;
      total_area += SignedArea(cell.vertices);
      EXPECT_TRUE(CellContains(cell, sites[i], kVertexRel * diam)) << "cell " << i;
      for (int e = 0; e < n; ++e) {
        const int k = cell.edge_neighbor[e];
        if (k == kDomainBoundary) continue;
        EXPECT_NE(std::find(cells[k].edge_neighbor.begin(), cells[k].edge_neighbor.end(), i),
                  cells[k].edge_neighbor.end())
            << "cell " << i << " borders " << k << " but not conversely";
        for (const Vec2& v : {cell.vertices[e], cell.vertices[(e + 1) % n]}) {
          worst_gap = std::max(worst_gap, std::abs((v - sites[i]).norm() - (v - sites[k]).norm()));
        }
      }
    }
    EXPECT_NEAR(total_area, domain.area(), kAreaRel * domain.area());
    // The relabelled edge lies within the repair tolerance (1e-10
    // diameters) of its new bisector; measured 1.7e-14.
    EXPECT_LE(worst_gap, 1e-10 * diam);
  }
}

TEST(ClippedVoronoi, LatticeSubsetsWithManyCocircularSites) {
  // Random subsets of an integer lattice, boundary included: Voronoi vertices
  // shared by four or more cells everywhere.
  const ConvexPolygon domain = Square(29.0);
  for (std::uint32_t seed = 0; seed < 5; ++seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution keep(0.5);
    Points sites;
    for (int y = 0; y <= 29; ++y) {
      for (int x = 0; x <= 29; ++x) {
        if (keep(rng)) sites.push_back(Vec2(x, y));
      }
    }
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectValidPartition(domain, sites, ComputeClippedVoronoi(domain, sites), 500);
  }
}

TEST(ClippedVoronoi, ManyNearlyCoincidentPairs) {
  // 150 random sites, each with a twin 1e-9 diameters away in a random
  // direction: slivers and nearly parallel bisectors everywhere.
  const ConvexPolygon domain = RandomConvexPolygon(40);
  const double gap = 1e-9 * domain.diameter();
  Points sites = RandomSites(domain, 150, 41);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  for (int i = 0; i < 150; ++i) {
    const double a = angle(rng);
    const Vec2 twin = sites[i] + gap * Vec2(std::cos(a), std::sin(a));
    if (domain.Contains(twin)) sites.push_back(twin);
  }
  ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kKdTree), 3000);
  ExpectValidPartition(domain, sites, Compute(domain, sites, NeighborSearch::kBruteForce), 500);
}

::testing::AssertionResult ThrowsInvalidArgumentWith(const ConvexPolygon& domain,
                                                     const Points& sites,
                                                     const std::vector<std::string>& needles) {
  try {
    ComputeClippedVoronoi(domain, sites);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const std::string& needle : needles) {
      if (what.find(needle) == std::string::npos) {
        return ::testing::AssertionFailure() << "\"" << what << "\" lacks \"" << needle << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no std::invalid_argument";
}

TEST(ClippedVoronoi, CoincidentSitesThrowNamingBoth) {
  const ConvexPolygon domain = Square(150.0);
  Points sites = {{10, 10}, {20, 30}, {40, 40}, {70, 20}};
  sites.push_back(sites[2]);
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, sites, {"sites 2 and 4", "coincide"}));
  // Closer than kCoincidentSiteTolerance * diameter counts as coincident, on
  // the k-d tree path too.
  Points many = RandomSites(domain, 100, 8);
  many[57] = many[12] + Vec2(0.1 * kCoincidentSiteTolerance * domain.diameter(), 0.0);
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, many, {"sites 12 and 57"}));
}

// Far from the origin, sites a few roundings of their coordinates apart
// are coincident too: a sliver domain 1.24 long at 8e5 from the origin, and
// a cluster of sites 1e-10 to 6e-10 apart at its vertex (one rounding is
// 1.2e-10; 4e-10 diameters, well above kCoincidentSiteTolerance). Their cells
// once came back with a negative area (a fuzzer's input); now they are
// rejected naming two of them, while sites 100 roundings apart are fine.
TEST(ClippedVoronoi, SitesWithinAFewRoundingsOfTheirCoordinatesAreCoincident) {
  const ConvexPolygon domain({{-513182.5122622801, -804748.80073946586},
                              {-513182.51270406146, -804747.80612772517},
                              {-513182.51224447216, -804749.04452549887},
                              {-513182.51224447216, -804749.04450660269}});
  const double rounding = std::numeric_limits<double>::epsilon() * 804749.04452549887;
  EXPECT_DOUBLE_EQ(CoincidentSiteDistance(domain), kCoincidentSiteUlps * rounding);
  const Points cluster = {{-513182.5122622801, -804748.80073946586},
                          {-513182.51226227952, -804748.8007394647},
                          {-513182.51226227969, -804748.80073946505},
                          {-513182.51226227958, -804748.80073946505},
                          {-513182.51224447216, -804749.04450660269}};
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, cluster, {"coincide"}));
  const Vec2 tip = cluster[0];
  const Vec2 inward = (Vec2(-513182.51224447216, -804749.04452549887) - tip).normalized();
  const Points spaced = {tip, tip + 100 * rounding * inward, tip + 0.1 * inward};
  std::vector<VoronoiCell> cells;
  ASSERT_NO_THROW(cells = ComputeClippedVoronoi(domain, spaced));
  for (const VoronoiCell& cell : cells) {
    if (cell.vertices.size() >= 3) EXPECT_GT(SignedArea(cell.vertices), 0.0);
  }
}

TEST(ClippedVoronoi, SitesOutsideOrNonFiniteThrowNamingTheIndex) {
  const ConvexPolygon domain = Square(150.0);
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, {{10, 10}, {151, 20}}, {"site 1", "outside"}));
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, {{10, 10}, {20, -1e-3}, {5, 5}}, {"site 1"}));
  EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, {{std::nan(""), 10}, {20, 20}}, {"site 0"}));
  // Rounding-size excursions across the boundary are accepted.
  EXPECT_NO_THROW(ComputeClippedVoronoi(domain, {{10, 10}, {150 + 1e-12, 20}}));
}

TEST(ClippedVoronoi, KdTreeMatchesBruteForce) {
  const ConvexPolygon domain = RandomConvexPolygon(21);
  const Points sites = RandomSites(domain, 2000, 22);
  const auto fast = Compute(domain, sites, NeighborSearch::kKdTree);
  const auto slow = Compute(domain, sites, NeighborSearch::kBruteForce);
  ASSERT_EQ(fast.size(), slow.size());
  const double tol = kVertexRel * domain.diameter();
  int mismatches = 0;
  for (std::size_t i = 0; i < fast.size(); ++i) {
    const VoronoiCell& a = fast[i];
    const VoronoiCell& b = slow[i];
    if (a.vertices.size() != b.vertices.size()) {
      ++mismatches;
      continue;
    }
    const int n = static_cast<int>(a.vertices.size());
    const int start = FindVertex(b, a.vertices[0], tol);
    if (start < 0) {
      ++mismatches;
      continue;
    }
    for (int k = 0; k < n; ++k) {
      const int j = (start + k) % n;
      if ((a.vertices[k] - b.vertices[j]).norm() > tol ||
          a.edge_neighbor[k] != b.edge_neighbor[j] ||
          a.edge_domain_side[k] != b.edge_domain_side[j]) {
        ++mismatches;
        break;
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  ExpectValidPartition(domain, sites, fast, 1000);
}

// 20000 sites: 4 chunks of kMinSitesPerThread, so 3 threads all take part.
TEST(ClippedVoronoi, ResultDoesNotDependOnThreadCount) {
  const ConvexPolygon domain = Square(1000.0);
  const Points sites = RandomSites(domain, 20000, 31);
  SetThreadCount(1);
  const auto one = Compute(domain, sites, NeighborSearch::kKdTree);
  SetThreadCount(3);
  const auto three = Compute(domain, sites, NeighborSearch::kKdTree);
  SetThreadCount(0);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].vertices, three[i].vertices) << "cell " << i;  // bitwise
    ASSERT_EQ(one[i].edge_neighbor, three[i].edge_neighbor) << "cell " << i;
  }
  double total = 0.0;
  for (const VoronoiCell& cell : three) total += SignedArea(cell.vertices);
  EXPECT_NEAR(total, domain.area(), kAreaRel * domain.area());
}

// Two coincident pairs in different chunks: every thread count reports the
// lower pair, as a serial loop would.
TEST(ClippedVoronoi, ReportsTheLowestFailingCellForAnyThreadCount) {
  const ConvexPolygon domain = Square(1000.0);
  Points sites = RandomSites(domain, 20000, 37);
  sites[15001] = sites[15000];
  sites[9001] = sites[9000];
  for (const int threads : {1, 2, 4}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    SetThreadCount(threads);
    EXPECT_TRUE(ThrowsInvalidArgumentWith(domain, sites, {"sites 9000 and 9001"}));
  }
  SetThreadCount(0);
}

}  // namespace
}  // namespace covgame
