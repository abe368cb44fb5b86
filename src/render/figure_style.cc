// Shared figure style of the run figures and the animation (figure_style.h).
#include "figure_style.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "internal/number_format.h"

namespace covgame::internal {

std::string GnuplotNumber(double value) {
  return FormatGnuplot(std::isfinite(value) ? value : std::numeric_limits<double>::quiet_NaN());
}

double NiceStep(double span, int target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double multiple : {1.0, 2.0, 2.5, 5.0}) {
    if (multiple * magnitude >= raw) return multiple * magnitude;
  }
  return 10.0 * magnitude;
}

std::pair<double, double> PositiveRange(const std::vector<double>& series) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  for (double v : series) {
    if (!std::isfinite(v) || v <= 0.0) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

bool WantsLogScale(const std::vector<double>& series) {
  for (double v : series) {
    if (std::isfinite(v) && v < 0.0) return false;
  }
  const auto [lo, hi] = PositiveRange(series);
  return hi > 0.0 && hi / lo > 100.0;
}

std::string LogAxisSettings(char axis, double lo, double hi) {
  std::ostringstream gp;
  gp << "set logscale " << axis << "\n";
  if (!(hi > 0.0) || !(lo <= hi)) return gp.str();
  const double range_lo = lo / 1.15;
  const double range_hi = hi * 1.15;
  gp << "set " << axis << "range [" << GnuplotNumber(range_lo) << ":" << GnuplotNumber(range_hi)
     << "]\n";
  if (range_hi / range_lo > 1e4) {
    gp << "set format " << axis << " '10^{%T}'\n";
    return gp.str();
  }
  std::vector<double> ticks;
  for (int exponent = static_cast<int>(std::floor(std::log10(range_lo)));
       exponent <= static_cast<int>(std::ceil(std::log10(range_hi)));
       ++exponent) {
    const std::vector<double> multiples = range_hi / range_lo < 10.0
                                              ? std::vector<double>{1, 2, 3, 5, 7}
                                              : std::vector<double>{1, 2, 5};
    for (double multiple : multiples) {
      const double tick = multiple * std::pow(10.0, exponent);
      if (tick >= range_lo && tick <= range_hi) ticks.push_back(tick);
    }
  }
  gp << "set format " << axis << " '%g'\n";
  if (ticks.size() >= 2) {
    gp << "set " << axis << "tics (";
    for (size_t k = 0; k < ticks.size(); ++k) gp << (k ? ", " : "") << GnuplotNumber(ticks[k]);
    gp << ")\n";
  }
  gp << "set m" << axis << "tics 10\n";
  return gp.str();
}

std::string ColourBoxTics(double top, int target) {
  const double step = NiceStep(top, target);
  std::ostringstream gp;
  gp << "set cbtics (";
  for (int k = 0; k * step <= top - 0.35 * step; ++k)
    gp << "'" << FormatSignificant(k * step, 6) << "' " << GnuplotNumber(k * step) << ", ";
  gp << "'" << FormatSignificant(top, 3) << "' " << GnuplotNumber(top) << ")\n";
  return gp.str();
}

Box BoundingBox(const ConvexPolygon& domain) {
  Box box{std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  for (const Vec2& v : domain.vertices()) {
    box.x_min = std::min(box.x_min, v.x());
    box.x_max = std::max(box.x_max, v.x());
    box.y_min = std::min(box.y_min, v.y());
    box.y_max = std::max(box.y_max, v.y());
  }
  return box;
}

std::string PolygonLines(const Points& polygon) {
  if (polygon.empty()) return "";
  std::string out;
  for (const Vec2& v : polygon) out += GnuplotNumber(v.x()) + ' ' + GnuplotNumber(v.y()) + '\n';
  out += GnuplotNumber(polygon.front().x()) + ' ' + GnuplotNumber(polygon.front().y()) + "\n\n";
  return out;
}

std::vector<VoronoiCell> CellsOrEmpty(const ConvexPolygon& domain, const Points& p) {
  try {
    return ComputeClippedVoronoi(domain, p);
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace covgame::internal
