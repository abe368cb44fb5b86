// The self-contained HTML viewer: frames are precomputed here (cells, masses,
// centroids from EvaluateGame) and embedded as JSON into the page template
// src/render/viewer_template.inc.
#include "covgame/render/html_viewer.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "covgame/game/game.h"
#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/io/atomic_write.h"
#include "covgame/render/run_figures.h"
#include "internal/number_format.h"

namespace covgame {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char kTemplate[] =
#include "viewer_template.inc"
    ;

// Coordinates are rounded to a fixed grid of 1e-6 of the domain size
// (invisible on screen) so the embedded JSON stays compact.
class CoordinateRounder {
 public:
  explicit CoordinateRounder(double domain_size) {
    const int exponent =
        static_cast<int>(std::floor(std::log10(domain_size > 0 ? domain_size : 1.0)));
    scale_ = std::pow(10.0, 6 - exponent);  // integral for domain sizes below 1e6
  }
  json operator()(double value) const {
    if (!std::isfinite(value)) return nullptr;
    return std::round(value * scale_) / scale_;
  }

 private:
  double scale_ = 1.0;
};

// Six significant digits, or null when not finite.
json Significant(double value) {
  if (!std::isfinite(value)) return nullptr;
  return std::strtod(internal::FormatSignificant(value, 6).c_str(), nullptr);
}

json FlatPoints(const Points& points, const CoordinateRounder& round) {
  json flat = json::array();
  for (const Vec2& q : points) {
    flat.push_back(round(q.x()));
    flat.push_back(round(q.y()));
  }
  return flat;
}

std::string HtmlEscape(const std::string& text) {
  std::string escaped;
  for (char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

void ReplaceAll(std::string& text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

}  // namespace

std::string RenderHtmlViewer(const RunData& run,
                             const ViewerOptions& options,
                             const std::string& title) {
  const ConvexPolygon& domain = run.params.domain;
  const CoordinateRounder round(domain.diameter());
  const std::vector<int> rows = SubsampleIndices(run.size(), std::max(2, options.max_frames));

  json data;
  data["status"] = run.status;
  data["reason"] = run.reason;
  data["M"] = run.M();
  data["N"] = run.N();
  data["k_p"] = run.params.k_p;
  data["k_s"] = run.params.k_s;
  data["sigma"] = run.params.sigma;
  // The full Sigma_j (eq. phij) as [a, b, c] for [[a, b], [b, c]]; absent for sigma_j^2 I.
  if (!run.params.covariance.empty()) {
    json covariance = json::array();
    for (const Eigen::Matrix2d& m : run.params.covariance) {
      covariance.push_back({m(0, 0), m(0, 1), m(1, 1)});
    }
    data["covariance"] = covariance;
  }
  data["rows"] = run.size();
  data["subsampled"] = static_cast<int>(rows.size()) < run.size();
  json domain_json = json::array();
  for (const Vec2& v : domain.vertices()) domain_json.push_back({round(v.x()), round(v.y())});
  data["domain"] = domain_json;

  json t = json::array(), H = json::array(), ratio = json::array(), p = json::array(),
       s = json::array();
  json cells = json::array(), mass = json::array(), wmass = json::array(), cp = json::array(),
       cs = json::array();
  for (int row : rows) {
    const GameState& state = run.states[static_cast<size_t>(row)];
    t.push_back(run.t[static_cast<size_t>(row)]);
    H.push_back(Significant(run.H[static_cast<size_t>(row)]));
    // +inf (agents centroidal, adversaries not) is written as null; the page shows "inf".
    ratio.push_back(Significant(run.lyapunov_ratio[static_cast<size_t>(row)]));
    p.push_back(FlatPoints(state.p, round));
    s.push_back(FlatPoints(state.s, round));
    std::vector<VoronoiCell> frame_cells;
    try {
      const GameEvaluation evaluation = EvaluateGame(run.params, state);
      frame_cells = evaluation.cells;
      json m = json::array(), w = json::array();
      for (double value : evaluation.mass_p) m.push_back(Significant(value));
      for (double value : evaluation.weighted_mass_s) w.push_back(Significant(value));
      mass.push_back(m);
      wmass.push_back(w);
      cp.push_back(FlatPoints(evaluation.centroid_p, round));
      cs.push_back(FlatPoints(evaluation.centroid_s, round));
    } catch (const std::invalid_argument&) {
      // No partition at this state (e.g. the last state of a failed run).
      mass.push_back(nullptr);
      wmass.push_back(nullptr);
      cp.push_back(nullptr);
      cs.push_back(nullptr);
    }
    json frame_cells_json = json::array();
    for (const VoronoiCell& cell : frame_cells)
      frame_cells_json.push_back(FlatPoints(cell.vertices, round));
    cells.push_back(frame_cells_json);
  }
  data["t"] = t;
  data["H"] = H;
  data["ratio"] = ratio;
  data["p"] = p;
  data["s"] = s;
  data["cells"] = cells;
  data["mass"] = mass;
  data["wmass"] = wmass;
  data["cp"] = cp;
  data["cs"] = cs;

  // "</" inside a <script> element would end it early.
  std::string data_text = data.dump(-1, ' ', false, json::error_handler_t::replace);
  ReplaceAll(data_text, "</", "<\\/");

  std::string page = kTemplate;
  ReplaceAll(page, "__COVGAME_TITLE__", HtmlEscape(title));
  ReplaceAll(page, "__COVGAME_DATA__", data_text);
  return page;
}

fs::path WriteHtmlViewer(const RunData& run, const ViewerOptions& options) {
  const fs::path out_file =
      options.out_file.empty() ? run.run_dir / "viewer.html" : options.out_file;
  fs::path name_source = fs::absolute(run.run_dir).lexically_normal();
  if (name_source.filename().empty()) name_source = name_source.parent_path();
  const std::string page = RenderHtmlViewer(run, options, name_source.filename().string());
  WriteFilesAtomically(out_file.parent_path().string(), {{out_file.filename().string(), page}});
  return out_file;
}

}  // namespace covgame
