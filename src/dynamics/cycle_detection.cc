// Limit-cycle detection: Poincare section crossings refined by cubic
// interpolation, and the return-map convergence test (cycle_detection.h).
#include "covgame/dynamics/cycle_detection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace covgame {
namespace {

// Bisection on the interpolating cubic stops when the bracket is below this
// fraction of the sample interval: far below the O(h^4) interpolation error.
constexpr double kCrossingBracketFraction = 1e-13;
constexpr int kMaxBisections = 200;

// Up to four consecutive sample indices around the interval [i, i+1]:
// i-1, i, i+1, i+2 where they exist.
struct Stencil {
  std::array<int, 4> index{};
  int size = 0;
};

Stencil CubicStencil(int i, int n) {
  Stencil stencil;
  const int first = std::max(0, i - 1);
  const int last = std::min(n - 1, i + 2);
  for (int j = first; j <= last; ++j) stencil.index[stencil.size++] = j;
  return stencil;
}

// Lagrange basis weights of the stencil's nodes at time s.
std::array<double, 4> LagrangeWeights(const Stencil& stencil,
                                      const std::vector<double>& t,
                                      double s) {
  std::array<double, 4> w{};
  for (int a = 0; a < stencil.size; ++a) {
    double weight = 1.0;
    const double t_a = t[stencil.index[a]];
    for (int b = 0; b < stencil.size; ++b) {
      if (b == a) continue;
      const double t_b = t[stencil.index[b]];
      weight *= (s - t_b) / (t_a - t_b);
    }
    w[a] = weight;
  }
  return w;
}

double InterpolateScalar(const Stencil& stencil,
                         const std::vector<double>& t,
                         const std::vector<double>& y,
                         double s) {
  const std::array<double, 4> w = LagrangeWeights(stencil, t, s);
  double value = 0.0;
  for (int a = 0; a < stencil.size; ++a) value += w[a] * y[stencil.index[a]];
  return value;
}

Eigen::VectorXd InterpolateState(const Stencil& stencil,
                                 const std::vector<double>& t,
                                 const std::vector<Eigen::VectorXd>& x,
                                 double s) {
  const std::array<double, 4> w = LagrangeWeights(stencil, t, s);
  Eigen::VectorXd value = Eigen::VectorXd::Zero(x[stencil.index[0]].size());
  for (int a = 0; a < stencil.size; ++a) value += w[a] * x[stencil.index[a]];
  return value;
}

// Extreme value of the parabola through (t0,y0), (t1,y1), (t2,y2) when its
// vertex lies in [t0, t2]; y1 otherwise. Used to refine a sampled extremum
// (y1 the largest or smallest of the three).
double ParabolaExtreme(double t0, double y0, double t1, double y1, double t2, double y2) {
  const double d01 = (y1 - y0) / (t1 - t0);
  const double d12 = (y2 - y1) / (t2 - t1);
  const double curvature = (d12 - d01) / (t2 - t0);  // half the second derivative
  if (curvature == 0.0) return y1;
  // p(s) = y1 + b (s - t1) + curvature (s - t0)(s - t1)... written in Newton
  // form around t1: p(s) = y1 + slope1 (s - t1) + curvature (s - t1)^2 with
  // slope1 = d01 + curvature (t1 - t0).
  const double slope1 = d01 + curvature * (t1 - t0);
  const double s_vertex = t1 - slope1 / (2.0 * curvature);
  if (s_vertex < t0 || s_vertex > t2) return y1;
  const double ds = s_vertex - t1;
  return y1 + slope1 * ds + curvature * ds * ds;
}

struct Crossing {
  double tau = 0.0;
  Eigen::VectorXd x;
  double H = 0.0;
};

// Min and max of y over samples first..last (inclusive) plus the two end
// values, sampled extrema refined by ParabolaExtreme.
void RangeOver(const std::vector<double>& t,
               const std::vector<double>& y,
               int first,
               int last,
               double end_a,
               double end_b,
               double& lo,
               double& hi) {
  lo = std::min(end_a, end_b);
  hi = std::max(end_a, end_b);
  const int n = static_cast<int>(y.size());
  for (int j = first; j <= last; ++j) {
    double value = y[j];
    if (j > 0 && j + 1 < n) {
      const bool is_max = y[j] >= y[j - 1] && y[j] >= y[j + 1];
      const bool is_min = y[j] <= y[j - 1] && y[j] <= y[j + 1];
      if (is_max || is_min) {
        value = ParabolaExtreme(t[j - 1], y[j - 1], t[j], y[j], t[j + 1], y[j + 1]);
      }
    }
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
}

void CheckInputs(const std::vector<double>& t,
                 const std::vector<Eigen::VectorXd>& x,
                 const std::vector<double>& H,
                 const CycleDetectorOptions& options) {
  if (x.size() != t.size() || H.size() != t.size()) {
    throw std::invalid_argument("DetectCycle: t, x and H have different lengths (" +
                                std::to_string(t.size()) + ", " + std::to_string(x.size()) + ", " +
                                std::to_string(H.size()) + ")");
  }
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) {
      throw std::invalid_argument("DetectCycle: sample times must increase (t[" +
                                  std::to_string(k) + "] = " + std::to_string(t[k]) + ")");
    }
    if (x[k].size() != x[0].size()) {
      throw std::invalid_argument("DetectCycle: sample " + std::to_string(k) +
                                  " has a state of a different size");
    }
  }
  if (!x.empty() && options.coordinate >= x[0].size()) {
    throw std::invalid_argument("DetectCycle: coordinate " + std::to_string(options.coordinate) +
                                " is out of range for a state of size " +
                                std::to_string(x[0].size()));
  }
}

}  // namespace

std::optional<DetectedCycle> DetectCycle(const std::vector<double>& t,
                                         const std::vector<Eigen::VectorXd>& x,
                                         const std::vector<double>& H,
                                         const CycleDetectorOptions& options) {
  CheckInputs(t, x, H, options);
  const int n = static_cast<int>(t.size());
  const int first = std::clamp(static_cast<int>(options.transient_fraction * n), 0, n);
  if (n - first < 4) return std::nullopt;
  const Eigen::Index dim = x[0].size();
  if (dim == 0) return std::nullopt;

  // The section: coordinate c (given, or the widest over the tail) at the
  // tail's mean.
  Eigen::VectorXd lo = x[first];
  Eigen::VectorXd hi = x[first];
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(dim);
  for (int j = first; j < n; ++j) {
    lo = lo.cwiseMin(x[j]);
    hi = hi.cwiseMax(x[j]);
    sum += x[j];
  }
  const Eigen::VectorXd tail_range = hi - lo;
  Eigen::Index widest = 0;
  if (!(tail_range.maxCoeff(&widest) > options.min_range)) return std::nullopt;
  const Eigen::Index c = options.coordinate < 0 ? widest : options.coordinate;
  if (!(tail_range[c] > options.min_range)) return std::nullopt;
  const double level = sum[c] / (n - first);

  // Upward crossings x_c = level over the whole record (the return test looks
  // only at the last few, so early transient crossings do no harm).
  std::vector<Crossing> crossings;
  std::vector<double> xc(n);
  for (int j = 0; j < n; ++j) xc[j] = x[j][c];
  for (int i = 0; i + 1 < n; ++i) {
    if (!(xc[i] < level && xc[i + 1] >= level)) continue;
    const Stencil stencil = CubicStencil(i, n);
    double a = t[i];
    double b = t[i + 1];
    const double bracket_tol = kCrossingBracketFraction * (b - a);
    // The interpolant equals the samples at the nodes, so it changes sign on
    // [a, b]; bisection keeps the bracket.
    for (int iteration = 0; iteration < kMaxBisections && b - a > bracket_tol; ++iteration) {
      const double mid = 0.5 * (a + b);
      if (InterpolateScalar(stencil, t, xc, mid) < level) {
        a = mid;
      } else {
        b = mid;
      }
    }
    Crossing crossing;
    crossing.tau = 0.5 * (a + b);
    crossing.x = InterpolateState(stencil, t, x, crossing.tau);
    crossing.H = InterpolateScalar(stencil, t, H, crossing.tau);
    crossings.push_back(std::move(crossing));
  }
  const int nc = static_cast<int>(crossings.size());

  for (int m = 1; m <= options.max_multiplicity; ++m) {
    if (nc < m + options.confirm_returns + 1) break;
    // Orbit size D: the widest coordinate range over the samples the test
    // spans, from the earliest crossing it compares to the end.
    const double t_span = crossings[nc - 1 - options.confirm_returns - m].tau;
    const int j_span = static_cast<int>(std::lower_bound(t.begin(), t.end(), t_span) - t.begin());
    Eigen::VectorXd span_lo = x[j_span];
    Eigen::VectorXd span_hi = x[j_span];
    for (int j = j_span; j < n; ++j) {
      span_lo = span_lo.cwiseMin(x[j]);
      span_hi = span_hi.cwiseMax(x[j]);
    }
    const double size_D = (span_hi - span_lo).maxCoeff();
    if (!(size_D > options.min_range)) continue;
    bool confirmed = true;
    double return_residual = 0.0;
    double period_residual = 0.0;
    for (int k = nc - 1; k >= nc - options.confirm_returns && confirmed; --k) {
      const double T_k = crossings[k].tau - crossings[k - m].tau;
      const double T_prev = crossings[k - 1].tau - crossings[k - 1 - m].tau;
      const double r_x = (crossings[k].x - crossings[k - m].x).cwiseAbs().maxCoeff() / size_D;
      const double r_T = std::abs(T_k - T_prev) / T_k;
      confirmed = r_x <= options.return_tol && r_T <= options.period_rtol;
      if (k == nc - 1) {
        return_residual = r_x;
        period_residual = r_T;
      }
    }
    if (!confirmed) continue;

    const Crossing& end = crossings[nc - 1];
    const Crossing& start = crossings[nc - 1 - m];
    DetectedCycle orbit;
    orbit.period = end.tau - start.tau;
    orbit.multiplicity = m;
    orbit.coordinate = static_cast<int>(c);
    orbit.level = level;
    orbit.t_section = end.tau;
    orbit.section_point = end.x;
    orbit.return_residual = return_residual;
    orbit.period_residual = period_residual;
    orbit.crossings = nc;
    // Samples strictly inside (start.tau, end.tau).
    const int j_first =
        static_cast<int>(std::upper_bound(t.begin(), t.end(), start.tau) - t.begin());
    const int j_last =
        static_cast<int>(std::lower_bound(t.begin(), t.end(), end.tau) - t.begin()) - 1;
    orbit.amplitude.resize(dim);
    std::vector<double> y(n);
    for (Eigen::Index d = 0; d < dim; ++d) {
      for (int j = 0; j < n; ++j) y[j] = x[j][d];
      double y_lo = 0.0, y_hi = 0.0;
      RangeOver(t, y, j_first, j_last, start.x[d], end.x[d], y_lo, y_hi);
      orbit.amplitude[d] = 0.5 * (y_hi - y_lo);
    }
    RangeOver(t, H, j_first, j_last, start.H, end.H, orbit.H_min, orbit.H_max);
    return orbit;
  }
  return std::nullopt;
}

CycleDetector::CycleDetector(const CycleDetectorOptions& options) : options_(options) {}

bool CycleDetector::Add(double t, const Eigen::VectorXd& x, double H) {
  if (orbit_) return true;
  t_.push_back(t);
  x_.push_back(x);
  H_.push_back(H);
  ++added_;
  // Bound the memory: keep the most recent 2 * kMaxWindowSamples samples.
  if (t_.size() > 2 * static_cast<std::size_t>(kMaxWindowSamples)) {
    const auto drop = static_cast<std::ptrdiff_t>(t_.size() - kMaxWindowSamples);
    t_.erase(t_.begin(), t_.begin() + drop);
    x_.erase(x_.begin(), x_.begin() + drop);
    H_.erase(H_.begin(), H_.begin() + drop);
  }
  if (added_ % kCheckInterval != 0) return false;
  orbit_ = DetectCycle(t_, x_, H_, options_);
  return orbit_.has_value();
}

}  // namespace covgame
