// Clipped Voronoi partition by half-plane clipping (paper, eq. Voronoi).
//
// Each cell V_i starts as the domain and is clipped, in order of increasing
// distance, by the bisector half-planes
//   H_ik = { q : (q - (p_i + p_k)/2) . (p_k - p_i) <= 0 }
// of its nearest neighbours k. The loop stops by the security-radius rule: with
// R_i = max over vertices v of |v - p_i|, a site k with |p_k - p_i| > 2 R_i has
// its bisector beyond every vertex and cannot cut the cell, nor can any farther
// site. Neighbours come from a k-d tree (nanoflann) queried for the k nearest
// sites, with k doubled when the rule has not stopped yet.
#include "covgame/geometry/clipped_voronoi.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "internal/kd_tree.h"
#include "internal/parallel_for.h"

namespace covgame {
namespace {

// Half-plane clipping tolerance, times the domain diameter. Coordinates are
// centred on the domain centroid, so they are at most a diameter in size and
// rounding in a signed distance is a few 1e-16 diameters; 1e-14 is well above
// that noise yet far below the 0.5e-12 diameters that separate a site from the
// bisector of any non-coincident neighbour (kCoincidentSiteTolerance / 2).
constexpr double kClipTolerance = 1e-14;

// Label symmetry repair (see RepairLabelSymmetry), times the diameter: an
// unmatched edge is inserted into the neighbour when the neighbour's boundary
// passes this close to it, or removed when it is this short. Four orders of
// magnitude above kClipTolerance, which creates the asymmetries, and far below
// any length the moments downstream resolve.
constexpr double kLabelRepairTolerance = 1e-10;

// How far (times the diameter) the canonical intersection of two lines may
// lie off the clipped segment and still replace the interpolated point. In
// exact arithmetic it lies on the segment, at least kClipTolerance from both
// ends; a canonical point farther off signals a degenerate (nearly collinear)
// triple, for which the interpolated point is better. 100 times kClipTolerance
// absorbs the rounding in the segment ends.
constexpr double kVertexSlack = 1e-12;

// Up to this many sites, sorting all sites by distance beats building a tree.
constexpr std::size_t kBruteForceMaxSites = 16;

// Neighbours requested from the k-d tree in the first query of a cell (the
// site itself included); a cell whose security radius is not reached asks
// again for twice as many. Measured by bench/callgrind.sh on the M = 1000
// case (Ir per evaluation): 12 -> 86.5 M, 16 -> 85.7 M, 20 -> 85.7 M,
// 24 -> 86.1 M, 32 -> 88.0 M; the cells are the same for any count.
constexpr std::size_t kInitialNeighborCount = 20;

// Below this many sites per thread, threads do not pay for their wake-up
// and the cache traffic of sharing the output.
constexpr int kMinSitesPerThread = 5000;
// Chunks per thread: cells near the boundary or in dense clusters cost more,
// so threads claim several chunks each.
constexpr int kChunksPerThread = 4;

// A cell under construction: vertices plus the label of each outgoing edge.
struct WorkCell {
  Points vertices;
  std::vector<int> neighbor;
  std::vector<int> domain_side;

  void Clear() {
    vertices.clear();
    neighbor.clear();
    domain_side.clear();
  }
  // Appends vertex v whose outgoing edge has the given labels; a vertex within
  // `merge_length` of the previous one closes a zero-length edge, so only the
  // label of the later edge is kept.
  void Append(const Vec2& v, int nb, int side, double merge_length) {
    if (!vertices.empty() && (v - vertices.back()).norm() <= merge_length) {
      neighbor.back() = nb;
      domain_side.back() = side;
      return;
    }
    vertices.push_back(v);
    neighbor.push_back(nb);
    domain_side.push_back(side);
  }
  // Closes the polygon: a last vertex on top of the first one is dropped (the
  // edge into it then runs into the first vertex, with its own label).
  void Close(double merge_length) {
    while (vertices.size() > 1 && (vertices.back() - vertices.front()).norm() <= merge_length) {
      vertices.pop_back();
      neighbor.pop_back();
      domain_side.pop_back();
    }
  }
};

// Problem data in coordinates centred on the domain centroid.
struct Frame {
  Vec2 origin;
  Points domain;
  Points sites;
  double diameter = 0.0;
  double coincident = 0.0;      // CoincidentSiteDistance, a length
  double clip_tolerance = 0.0;  // a length
  double vertex_slack = 0.0;    // a length, see CrossingPoint
};

// Circumcentre of three sites: the Voronoi vertex they share. Computed from
// the sorted indices, with the origin at the vertex opposite the longest side
// (the best-conditioned choice), so every cell that meets at the vertex gets
// the same bits. Not finite for collinear sites.
Vec2 Circumcentre(const Points& sites, int i, int j, int k) {
  int idx[3] = {i, j, k};
  std::sort(idx, idx + 3);
  const Vec2* p[3] = {&sites[idx[0]], &sites[idx[1]], &sites[idx[2]]};
  // Side s is opposite vertex s.
  const double side2[3] = {
      (*p[1] - *p[2]).squaredNorm(), (*p[0] - *p[2]).squaredNorm(), (*p[0] - *p[1]).squaredNorm()};
  const int o = static_cast<int>(std::max_element(side2, side2 + 3) - side2);
  const Vec2& a = *p[o];
  const Vec2 b = *p[(o + 1) % 3] - a;
  const Vec2 c = *p[(o + 2) % 3] - a;
  const double d = 2.0 * (b.x() * c.y() - b.y() * c.x());
  const double b2 = b.squaredNorm();
  const double c2 = c.squaredNorm();
  return a + Vec2(c.y() * b2 - b.y() * c2, b.x() * c2 - c.x() * b2) / d;
}

// Intersection of the bisector of sites i and k with the line of domain edge
// `side`; symmetric in (i, k). Not finite when they are parallel.
Vec2 BisectorMeetsSide(const Frame& frame, int i, int k, int side) {
  const Vec2& lo = frame.sites[std::min(i, k)];
  const Vec2& hi = frame.sites[std::max(i, k)];
  const Vec2& v = frame.domain[side];
  const Vec2 edge = frame.domain[(side + 1) % frame.domain.size()] - v;
  const Vec2 normal = hi - lo;
  const Vec2 mid = 0.5 * (lo + hi);
  return v + (normal.dot(mid - v) / normal.dot(edge)) * edge;
}

// The point where the bisector of (i, k) crosses the cell edge a -> b, which
// lies on the bisector of (i, neighbor) or on domain edge `side`. The
// canonical intersection of the two lines is used when it is finite and on the
// segment (within `slack`), so that neighbouring cells share vertices to the
// last bit; else the interpolated point a + t (b - a).
Vec2 CrossingPoint(const Frame& frame,
                   int i,
                   int k,
                   int neighbor,
                   int side,
                   const Vec2& a,
                   const Vec2& b,
                   double t,
                   double slack) {
  const Vec2 interpolated = a + t * (b - a);
  Vec2 canonical;
  if (neighbor >= 0) {
    canonical = Circumcentre(frame.sites, i, neighbor, k);
  } else if (side >= 0) {
    canonical = BisectorMeetsSide(frame, i, k, side);
  } else {
    return interpolated;
  }
  if (!canonical.allFinite()) return interpolated;
  const Vec2 edge = b - a;
  const double s = std::clamp((canonical - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
  return (canonical - (a + s * edge)).norm() <= slack ? canonical : interpolated;
}

// Clips `cell` by the bisector half-plane of sites i and k (the side of p_i),
// labelling the new edge k. Returns false when nothing changed. `out` is
// scratch space swapped with `cell`.
bool ClipByBisector(
    const Frame& frame, int i, int k, WorkCell& cell, WorkCell& out, std::vector<double>& dist) {
  const Vec2& p_i = frame.sites[i];
  const Vec2& p_k = frame.sites[k];
  const double eps = frame.clip_tolerance;
  // Unit normal towards p_k and midpoint; both are computed symmetrically in
  // (i, k), so cells i and k see the same line with opposite orientation.
  const Vec2 normal = (p_k - p_i).normalized();
  const Vec2 mid = 0.5 * (p_i + p_k);
  const std::size_t n = cell.vertices.size();
  dist.resize(n);
  bool any_out = false;
  for (std::size_t j = 0; j < n; ++j) {
    dist[j] = normal.dot(cell.vertices[j] - mid);
    any_out = any_out || dist[j] > eps;
  }
  if (!any_out) return false;

  // Sutherland-Hodgman with three classes: in (d < -eps), on (|d| <= eps), out.
  // On-line vertices are kept, never cut, so no edge shorter than the tolerance
  // is created by a bisector through a vertex.
  auto side = [eps](double d) { return d > eps ? 1 : (d < -eps ? -1 : 0); };
  out.Clear();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t jn = (j + 1 == n) ? 0 : j + 1;
    const Vec2& a = cell.vertices[j];
    const Vec2& b = cell.vertices[jn];
    const int sa = side(dist[j]);
    const int sb = side(dist[jn]);
    const int label = cell.neighbor[j];
    const int dside = cell.domain_side[j];
    if (sa < 0) {
      out.Append(a, label, dside, eps);
      if (sb > 0) {
        const double t = dist[j] / (dist[j] - dist[jn]);
        out.Append(
            CrossingPoint(frame, i, k, label, dside, a, b, t, frame.vertex_slack), k, -1, eps);
      }
    } else if (sa == 0) {
      if (sb > 0) {
        out.Append(a, k, -1, eps);
      } else {
        out.Append(a, label, dside, eps);
      }
    } else if (sb < 0) {
      const double t = dist[j] / (dist[j] - dist[jn]);
      out.Append(
          CrossingPoint(frame, i, k, label, dside, a, b, t, frame.vertex_slack), label, dside, eps);
    }
  }
  out.Close(eps);
  std::swap(cell, out);
  return true;
}

double SecurityRadiusSquared(const WorkCell& cell, const Vec2& p_i) {
  double r2 = 0.0;
  for (const Vec2& v : cell.vertices) r2 = std::max(r2, (v - p_i).squaredNorm());
  return r2;
}

[[noreturn]] void ThrowCoincident(int i, int k, const Vec2& p, double distance) {
  const int a = std::min(i, k);
  const int b = std::max(i, k);
  throw std::invalid_argument(
      "ComputeClippedVoronoi: sites " + std::to_string(a) + " and " + std::to_string(b) +
      " coincide (distance " + std::to_string(distance) + " near (" + std::to_string(p.x()) + ", " +
      std::to_string(p.y()) + ")); move one of them or remove the duplicate");
}

// Scratch space, reused by the cells of one chunk.
struct Workspace {
  WorkCell cell;
  WorkCell scratch;
  std::vector<double> dist;
  std::vector<std::uint32_t> knn_index;
  std::vector<double> knn_dist2;
  std::vector<std::pair<double, int>> sorted;  // brute force: (|p_k - p_i|^2, k)
};

void StartCell(const Frame& frame, WorkCell& cell) {
  cell.Clear();
  const int n = static_cast<int>(frame.domain.size());
  for (int k = 0; k < n; ++k) {
    cell.vertices.push_back(frame.domain[k]);
    cell.neighbor.push_back(kDomainBoundary);
    cell.domain_side.push_back(k);
  }
}

// Processes the candidates (squared distance, index), sorted by distance, from
// position `begin`. Returns true when the security radius rule has stopped.
template <class Candidate>
bool ClipByCandidates(const Frame& frame,
                      int i,
                      std::size_t begin,
                      std::size_t end,
                      Candidate candidate,
                      Workspace& ws,
                      double& radius2) {
  const Vec2& p_i = frame.sites[i];
  const double coincident2 = frame.coincident * frame.coincident;
  for (std::size_t c = begin; c < end; ++c) {
    const auto [d2, k] = candidate(c);
    if (k == i) continue;
    if (d2 < coincident2) ThrowCoincident(i, k, p_i, std::sqrt(d2));
    // |p_k - p_i| > 2 R  <=>  d2 > 4 R^2.
    if (d2 > 4.0 * radius2) return true;
    if (ClipByBisector(frame, i, k, ws.cell, ws.scratch, ws.dist)) {
      radius2 = SecurityRadiusSquared(ws.cell, p_i);
    }
  }
  return false;
}

void BuildCellBruteForce(const Frame& frame, int i, Workspace& ws) {
  const Vec2& p_i = frame.sites[i];
  const int m = static_cast<int>(frame.sites.size());
  ws.sorted.clear();
  for (int k = 0; k < m; ++k) ws.sorted.emplace_back((frame.sites[k] - p_i).squaredNorm(), k);
  std::sort(ws.sorted.begin(), ws.sorted.end());
  StartCell(frame, ws.cell);
  double radius2 = SecurityRadiusSquared(ws.cell, p_i);
  ClipByCandidates(
      frame, i, 0, ws.sorted.size(), [&](std::size_t c) { return ws.sorted[c]; }, ws, radius2);
}

void BuildCellKdTree(const Frame& frame, const internal::KdTree& tree, int i, Workspace& ws) {
  const Vec2& p_i = frame.sites[i];
  const std::size_t m = frame.sites.size();
  StartCell(frame, ws.cell);
  double radius2 = SecurityRadiusSquared(ws.cell, p_i);
  std::size_t want = std::min(kInitialNeighborCount, m);
  std::size_t begin = 0;
  double last_d2 = -1.0;
  for (;;) {
    ws.knn_index.resize(want);
    ws.knn_dist2.resize(want);
    const std::size_t found = tree.KNearest(p_i, want, ws.knn_index.data(), ws.knn_dist2.data());
    // The previous query's candidates are a prefix of this one up to ties in
    // distance; restart at the first candidate not nearer than the last one
    // processed (re-clipping by an applied bisector changes nothing).
    begin = 0;
    while (begin < found && ws.knn_dist2[begin] < last_d2) ++begin;
    auto candidate = [&](std::size_t c) {
      return std::pair<double, int>(ws.knn_dist2[c], static_cast<int>(ws.knn_index[c]));
    };
    if (ClipByCandidates(frame, i, begin, found, candidate, ws, radius2)) return;
    if (found >= m || found < want) return;  // every site has been used
    last_d2 = ws.knn_dist2[found - 1];
    want = std::min(2 * want, m);
  }
}

// Writes `cell`, moved back to absolute coordinates, over `out` (whose
// vectors keep their capacity).
void ToOutput(const WorkCell& cell, const Vec2& origin, VoronoiCell& out) {
  out.vertices.clear();
  out.vertices.reserve(cell.vertices.size());
  for (const Vec2& v : cell.vertices) out.vertices.push_back(v + origin);
  out.edge_neighbor.assign(cell.neighbor.begin(), cell.neighbor.end());
  out.edge_domain_side.assign(cell.domain_side.begin(), cell.domain_side.end());
}

// Removes edge e of `cell` (its end vertex merges into its start vertex).
void RemoveEdge(VoronoiCell& cell, std::size_t e) {
  const std::size_t n = cell.vertices.size();
  const std::size_t next = (e + 1) % n;
  cell.vertices[e] = 0.5 * (cell.vertices[e] + cell.vertices[next]);
  cell.edge_neighbor[e] = cell.edge_neighbor[next];
  cell.edge_domain_side[e] = cell.edge_domain_side[next];
  cell.vertices.erase(cell.vertices.begin() + static_cast<std::ptrdiff_t>(next));
  cell.edge_neighbor.erase(cell.edge_neighbor.begin() + static_cast<std::ptrdiff_t>(next));
  cell.edge_domain_side.erase(cell.edge_domain_side.begin() + static_cast<std::ptrdiff_t>(next));
}

bool HasNeighbor(const VoronoiCell& cell, int k) {
  return std::find(cell.edge_neighbor.begin(), cell.edge_neighbor.end(), k) !=
         cell.edge_neighbor.end();
}

double SegmentDistance(const Vec2& q, const Vec2& u, const Vec2& w) {
  const Vec2 edge = w - u;
  const double length2 = edge.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((q - u).dot(edge) / length2, 0.0, 1.0) : 0.0;
  return (q - (u + t * edge)).norm();
}

// Index of the edge of `cell` nearest to q, if within `tolerance`; else -1.
int FindEdgeThrough(const VoronoiCell& cell, const Vec2& q, double tolerance) {
  const int n = static_cast<int>(cell.vertices.size());
  int best = -1;
  double best_distance = tolerance;
  for (int f = 0; f < n; ++f) {
    const double d = SegmentDistance(q, cell.vertices[f], cell.vertices[(f + 1) % n]);
    if (d <= best_distance) {
      best = f;
      best_distance = d;
    }
  }
  return best;
}

// Inserts the edge from -> to, labelled `label`, into `cell`, whose boundary
// passes within `thickness` of both points (from before to, counter-
// clockwise). Vertices of `cell` between the two points are dropped; each must
// lie within `thickness` of the new edge, so the cell changes by a sliver of
// at most that width. Returns false, leaving `cell` unchanged, otherwise.
bool InsertEdge(VoronoiCell& cell,
                const Vec2& from,
                const Vec2& to,
                int label,
                double thickness,
                double merge_length) {
  const int n = static_cast<int>(cell.vertices.size());
  const int f = FindEdgeThrough(cell, from, thickness);
  const int g = FindEdgeThrough(cell, to, thickness);
  if (f < 0 || g < 0) return false;
  const Points& v = cell.vertices;
  if (f == g) {
    // Both on one edge: `from` must come first along it.
    const Vec2 edge = v[(f + 1) % n] - v[f];
    if ((to - from).dot(edge) <= 0.0) return false;
  }
  // Dropped vertices f+1 .. g (none when f == g).
  for (int j = (f + 1) % n; f != g; j = (j + 1) % n) {
    if (SegmentDistance(v[j], from, to) > thickness) return false;
    if (j == g) break;
  }
  WorkCell out;
  for (int c = 0, j = (g + 1) % n; c < n; ++c, j = (j + 1) % n) {
    out.Append(v[j], cell.edge_neighbor[j], cell.edge_domain_side[j], merge_length);
    if (j == f) break;
  }
  out.Append(from, label, -1, merge_length);
  out.Append(to, cell.edge_neighbor[g], cell.edge_domain_side[g], merge_length);
  out.Close(merge_length);
  if (out.vertices.size() < 3) return false;
  cell.vertices = std::move(out.vertices);
  cell.edge_neighbor = std::move(out.neighbor);
  cell.edge_domain_side = std::move(out.domain_side);
  return true;
}

// A site j other than `skip` that borders cell i in both cells' labels and
// is as near as p_i, to within `tolerance`, to both ends of segment a-b: the
// segment lies on the bisector of p_i and p_j up to that tolerance. -1 if
// none.
int EquidistantMatchedNeighbor(const std::vector<VoronoiCell>& cells,
                               const Points& sites,
                               int i,
                               int skip,
                               const Vec2& a,
                               const Vec2& b,
                               double tolerance) {
  const Vec2& p = sites[static_cast<std::size_t>(i)];
  int best = -1;
  double best_gap = tolerance;
  for (int j : cells[static_cast<std::size_t>(i)].edge_neighbor) {
    if (j < 0 || j == skip || !HasNeighbor(cells[static_cast<std::size_t>(j)], i)) continue;
    const Vec2& q = sites[static_cast<std::size_t>(j)];
    const double gap = std::max(std::abs((a - p).norm() - (a - q).norm()),
                                std::abs((b - p).norm() - (b - q).norm()));
    if (gap <= best_gap) {
      best = j;
      best_gap = gap;
    }
  }
  return best;
}

// Enforces label symmetry: cell i has an edge labelled k iff cell k has one
// labelled i. The half-plane tolerance can make two cells decide differently
// about a sliver at a nearly degenerate vertex: four nearly cocircular sites,
// or two nearly coincident sites whose bisectors with a third are almost the
// same line. Then cell k's boundary passes within the tolerance of the
// unmatched edge, and the edge is inserted into cell k; failing that, a short
// unmatched edge is removed.
//
// Sites nearly collinear and closer together than the rounding of their
// bisectors' directions resolves (a few 1e-11 diameters) have strip-shaped
// cells whose far ends no cell can place consistently: cell i may see the
// strip of k reach it while cell k's own clipping ends the strip early. Such
// an edge is equidistant, to within the repair tolerance, from p_i and from a
// cluster site j that borders i in both labels, and it is relabelled j: the
// cell keeps its shape, and the boundary between i and the cluster keeps a
// label symmetric pair. Anything else is a bug.
void RepairLabelSymmetry(std::vector<VoronoiCell>& cells, const Points& sites, double diameter) {
  const double max_repair = kLabelRepairTolerance * diameter;
  const double merge_length = kClipTolerance * diameter;
  // Calls f(i, e, k) for each edge e of cell i labelled k whose cell k has no
  // edge labelled i; f returns whether it removed edge e.
  const auto for_each_unmatched = [&](const auto& f) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      for (std::size_t e = 0; e < cells[i].vertices.size();) {
        const int k = cells[i].edge_neighbor[e];
        if (k >= 0 && !HasNeighbor(cells[k], static_cast<int>(i)) && f(i, e, k)) continue;
        ++e;
      }
    }
  };
  // Insertions first, until none applies; only then are the unmatched edges
  // left over removed (or reported). An edge of cell i labelled k may be
  // matched by no edge of k yet be covered by the edges that other cells j
  // insert into cell i later: next to a cluster of sites closer than the
  // clipping tolerance resolves at i's distance, the bisectors of i with the
  // cluster's sites are one line to within that tolerance along the whole
  // edge, and cell i's clipping may name any of them. Removing such an edge
  // before the insertions cover it would leave a long unmatched edge.
  // Each pass can only add matches, relabel or drop sliver edges; a few
  // settle it.
  constexpr int kMaxPasses = 8;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    bool inserted = false;
    for_each_unmatched([&](std::size_t i, std::size_t e, int k) {
      const VoronoiCell& cell = cells[i];
      const Vec2 a = cell.vertices[e];
      const Vec2 b = cell.vertices[(e + 1) % cell.vertices.size()];
      // Cell k runs along the shared edge the other way, from b to a.
      inserted =
          InsertEdge(cells[k], b, a, static_cast<int>(i), max_repair, merge_length) || inserted;
      return false;
    });
    if (inserted) continue;
    bool changed = false;
    for_each_unmatched([&](std::size_t i, std::size_t e, int k) {
      VoronoiCell& cell = cells[i];
      const Vec2& a = cell.vertices[e];
      const Vec2& b = cell.vertices[(e + 1) % cell.vertices.size()];
      if ((b - a).norm() > max_repair || cell.vertices.size() <= 3) {
        const int j =
            EquidistantMatchedNeighbor(cells, sites, static_cast<int>(i), k, a, b, max_repair);
        if (j >= 0) {
          cell.edge_neighbor[e] = j;
          changed = true;
          return false;
        }
        throw std::logic_error("ComputeClippedVoronoi: internal error, cell " + std::to_string(i) +
                               " borders cell " + std::to_string(k) + " but not conversely");
      }
      RemoveEdge(cell, e);
      changed = true;
      return true;
    });
    if (!changed) return;
  }
}

// Fills `frame` (its vectors keep their capacity).
void MakeFrame(const ConvexPolygon& domain, const Points& sites, Frame& frame) {
  frame.domain.clear();
  frame.sites.clear();
  frame.origin = domain.centroid();
  frame.diameter = domain.diameter();
  frame.coincident = CoincidentSiteDistance(domain);
  frame.clip_tolerance = kClipTolerance * frame.diameter;
  frame.vertex_slack = kVertexSlack * frame.diameter;
  for (const Vec2& v : domain.vertices()) frame.domain.push_back(v - frame.origin);
  const double outside = kSiteOutsideTolerance * frame.diameter;
  frame.sites.reserve(sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const Vec2& p = sites[i];
    if (!p.allFinite()) {
      throw std::invalid_argument("ComputeClippedVoronoi: site " + std::to_string(i) +
                                  " has a non-finite coordinate; use finite positions");
    }
    if (!domain.Contains(p, outside)) {
      throw std::invalid_argument("ComputeClippedVoronoi: site " + std::to_string(i) + " (" +
                                  std::to_string(p.x()) + ", " + std::to_string(p.y()) +
                                  ") lies outside the domain; move it inside");
    }
    frame.sites.push_back(p - frame.origin);
  }
}

}  // namespace

namespace internal {

struct VoronoiWorkspace::Buffers {
  Frame frame;
  Workspace cells;  // the scratch of a partition built in one chunk
};

VoronoiWorkspace::VoronoiWorkspace() : buffers(std::make_unique<Buffers>()) {}
VoronoiWorkspace::~VoronoiWorkspace() = default;
VoronoiWorkspace::VoronoiWorkspace(VoronoiWorkspace&&) noexcept = default;
VoronoiWorkspace& VoronoiWorkspace::operator=(VoronoiWorkspace&&) noexcept = default;

void ComputeClippedVoronoi(const ConvexPolygon& domain,
                           const Points& sites,
                           const VoronoiOptions& options,
                           VoronoiWorkspace& workspace,
                           std::vector<VoronoiCell>& cells) {
  Frame& frame = workspace.buffers->frame;
  MakeFrame(domain, sites, frame);
  const std::size_t m = frame.sites.size();
  cells.resize(m);
  if (m == 0) return;

  const bool brute_force = options.search == NeighborSearch::kBruteForce ||
                           (options.search == NeighborSearch::kAuto && m <= kBruteForceMaxSites);
  std::unique_ptr<internal::KdTree> tree;
  if (!brute_force) tree = std::make_unique<internal::KdTree>(frame.sites);

  // Cells are independent and each is written by index, so the result is the
  // same for any thread count; the error reported is the one of the
  // lowest-numbered failing cell, as in a serial loop (ParallelFor).
  const int count = static_cast<int>(m);
  const int chunk = count <= kMinSitesPerThread ? count : kMinSitesPerThread / kChunksPerThread;
  const auto build = [&](int begin, int end, Workspace& ws) {
    for (int i = begin; i < end; ++i) {
      if (brute_force) {
        BuildCellBruteForce(frame, i, ws);
      } else {
        BuildCellKdTree(frame, *tree, i, ws);
      }
      ToOutput(ws.cell, frame.origin, cells[static_cast<std::size_t>(i)]);
    }
  };
  if (chunk >= count) {
    // One chunk: ParallelFor would make the one call build(0, count) on
    // this thread; made directly, it reuses the workspace's scratch.
    build(0, count, workspace.buffers->cells);
  } else {
    internal::ParallelFor(count, chunk, kMinSitesPerThread, [&](int begin, int end) {
      Workspace ws;
      build(begin, end, ws);
    });
  }

  RepairLabelSymmetry(cells, sites, frame.diameter);
}

std::vector<VoronoiCell> ComputeClippedVoronoi(const ConvexPolygon& domain,
                                               const Points& sites,
                                               const VoronoiOptions& options) {
  VoronoiWorkspace workspace;
  std::vector<VoronoiCell> cells;
  ComputeClippedVoronoi(domain, sites, options, workspace, cells);
  return cells;
}

}  // namespace internal

double CoincidentSiteDistance(const ConvexPolygon& domain) {
  double magnitude = 0.0;
  for (const Vec2& v : domain.vertices()) magnitude = std::max(magnitude, v.cwiseAbs().maxCoeff());
  return std::max(kCoincidentSiteTolerance * domain.diameter(),
                  kCoincidentSiteUlps * std::numeric_limits<double>::epsilon() * magnitude);
}

std::vector<VoronoiCell> ComputeClippedVoronoi(const ConvexPolygon& domain, const Points& sites) {
  return internal::ComputeClippedVoronoi(domain, sites, internal::VoronoiOptions{});
}

}  // namespace covgame
