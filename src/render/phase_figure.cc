// Phase diagrams of a sweep (covgame/render/phase_figure.h): results.csv ->
// (x, y, regime) -> a gnuplot figure.
#include "covgame/render/phase_figure.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "covgame/game/reduced_game.h"
#include "covgame/io/scenario.h"
#include "covgame/io/sweep_file.h"
#include "covgame/io/sweep_results.h"
#include "internal/number_format.h"

namespace covgame {
namespace fs = std::filesystem;
namespace {

using internal::FormatGnuplot;

constexpr const char* kAgentsGain = "agents.gain";
constexpr const char* kAgentsDelay = "agents.delay";
constexpr const char* kAdversariesDelay = "adversaries.delay";
constexpr const char* kAdversariesGain = "adversaries.gain";
constexpr const char* kAdversariesSigma = "adversaries.sigma";

struct RegimeStyle {
  const char* label;
  const char* colour;
};
// Colour-blind-safe (ColorBrewer Dark2 plus grey), in PhaseRegime order.
constexpr RegimeStyle kRegimeStyles[kPhaseRegimeCount] = {
    {"converged, local Nash", "#1b9e77"},
    {"converged, not Nash", "#d95f02"},
    {"converged, Nash not analysed", "#66a3d2"},
    {"periodic", "#7570b3"},
    {"other (t\\_end, failed)", "#9a9a9a"},
};

// The results reader's errors as RunDirError, the error of `covgame phase`.
template <class Read>
auto AsRunDirError(const Read& read) {
  try {
    return read();
  } catch (const SweepResultsError& error) {
    throw RunDirError(error.what());
  }
}

std::optional<double> ParseNumber(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// The error for an axis cell of results.csv that holds no number: an empty
// cell means the column has values only for some runs, which the message
// names so the user can pick another axis.
RunDirError AxisValueError(const std::string& where,
                           const std::string& key,
                           const std::string& text) {
  if (text.empty()) {
    return RunDirError(where + ": column '" + key +
                       "' is empty in this row: it has values only for some runs (period and "
                       "amplitude_max for periodic runs, hopf_gamma for analysed ones), so it "
                       "cannot be a phase axis; choose another --x / --y");
  }
  return RunDirError(where + ": " + key + " = '" + text + "' is not a number");
}

// Value of an unswept scalar key, from the scenario of run 0 of
// DIR/sweep.toml (loaded once).
class FixedValues {
 public:
  explicit FixedValues(fs::path sweep_copy) : path_(std::move(sweep_copy)) {}

  double Get(const std::string& key, const fs::path& results) {
    if (key != kAgentsGain && key != kAdversariesGain && key != kAdversariesSigma) {
      throw RunDirError(results.string() + ": no column '" + key +
                        "'; give --x/--y a column of this file or gamma");
    }
    if (!scenario_) {
      try {
        const SweepSpec spec = LoadSweep(path_.string());
        scenario_ = BuildRunScenario(spec, 0);
      } catch (const ScenarioError& error) {
        throw RunDirError(path_.string() + ": cannot read the sweep copy for key '" + key +
                          "' (not a column of " + results.filename().string() +
                          "): " + error.what());
      }
    }
    const GameParameters& params = scenario_->params;
    if (key == kAgentsGain) return params.k_p;
    if (key == kAdversariesGain) return params.k_s;
    const bool uniform = std::all_of(params.sigma.begin(), params.sigma.end(), [&](double s) {
      return s == params.sigma.front();
    });
    if (params.sigma.empty() || !uniform) {
      throw RunDirError(path_.string() +
                        ": adversaries.sigma differs between adversaries; "
                        "give --y another key");
    }
    return params.sigma.front();
  }

 private:
  fs::path path_;
  std::optional<Scenario> scenario_;
};

std::string AxisLabel(const std::string& key) {
  if (key == kGammaKey) return "{/:Italic γ} = {/:Italic k_p} / {/:Italic k_s}";
  if (key == kAdversariesSigma) return "{/:Italic σ}";
  if (key == kEpsilonKey) return "{/:Italic ε} = ({/:Italic b} − {/:Italic a}) / (2{/:Italic σ})";
  if (key == kAgentsGain) return "{/:Italic k_p}";
  if (key == kAdversariesGain) return "{/:Italic k_s}";
  if (key == kAgentsDelay) return "agents’ delay {/:Italic τ_p}";
  if (key == kAdversariesDelay) return "adversaries’ delay {/:Italic τ_s}";
  std::string escaped;  // enhanced text: '_' would start a subscript
  for (char c : key) {
    if (c == '_') escaped += '\\';
    escaped += c;
  }
  return escaped;
}

// Half the smallest gap between distinct values (a grid's cell half-size);
// for a single value, 5% of its magnitude (or 0.5 at 0).
double HalfSpacing(std::vector<double> values) {
  constexpr double kSingleValueFraction = 0.05;
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  double gap = INFINITY;
  for (std::size_t k = 1; k < values.size(); ++k) gap = std::min(gap, values[k] - values[k - 1]);
  if (std::isfinite(gap)) return gap / 2.0;
  const double magnitude = values.empty() ? 0.0 : std::abs(values.front());
  return magnitude > 0.0 ? kSingleValueFraction * magnitude : 0.5;
}

// Whether DIR/sweep.toml says task = "reduced" (IsReducedSweepFile).
bool SweepCopyIsReduced(const fs::path& sweep_copy) {
  try {
    return IsReducedSweepFile(sweep_copy);
  } catch (const ScenarioError& error) {
    throw RunDirError(error.what());
  }
}

// A reduced sweep: every key is a column of results.csv or a parameter of
// the run, from BuildReducedRun on DIR/sweep.toml (whose runs must match the
// rows' key columns).
PhaseData LoadReducedPhaseData(const fs::path& sweep_dir,
                               const fs::path& results,
                               SweepResultsReader& reader,
                               std::map<std::string, std::size_t>& column,
                               const std::string& x_key,
                               const std::string& y_key) {
  const fs::path copy = sweep_dir / kSweepCopyName;
  SweepSpec spec;
  try {
    spec = LoadSweep(copy.string());
  } catch (const ScenarioError& error) {
    throw RunDirError(copy.string() + ": cannot read the sweep copy: " + error.what());
  }
  for (const std::string& key : {x_key, y_key}) {
    const bool known = key == kGammaKey || key == kEpsilonKey ||
                       std::find(kReducedSweepKeys.begin(), kReducedSweepKeys.end(), key) !=
                           kReducedSweepKeys.end();
    if (column.count(key) == 0 && !known) {
      throw RunDirError(results.string() + ": no column '" + key +
                        "'; give --x/--y a column of this file, gamma, epsilon or a key of the "
                        "reduced game");
    }
  }
  const auto derived = [](const ReducedRun& run, const std::string& key) {
    if (key == kGammaKey) return run.gamma();
    if (key == kEpsilonKey) return run.epsilon();
    if (key == "domain.a") return run.params.a;
    if (key == "domain.b") return run.params.b;
    if (key == kAdversariesSigma) return run.params.sigma;
    if (key == kAgentsGain) return run.params.k_p;
    if (key == kAdversariesGain) return run.params.k_s;
    if (key == "agents.position") return run.p0;
    if (key == "adversaries.position") return run.s0;
    if (key == "simulation.t_end") return run.simulation.t_end;
    if (key == "simulation.output_dt") return run.simulation.output_dt;
    if (key == "simulation.rtol") return run.simulation.rtol;
    if (key == "simulation.atol") return run.simulation.atol;
    if (key == kAgentsDelay) return run.simulation.tau_p;
    if (key == kAdversariesDelay) return run.simulation.tau_s;
    return run.simulation.convergence_tol;  // simulation.converge_tol
  };
  // The runs' common interval, sigma, k_s and delays (PhaseData::reduced_common).
  bool first_run = true;
  bool common = true, common_tau_p = true, common_tau_s = true;
  ReducedPhaseCommon shared;

  PhaseData data;
  data.x_key = x_key;
  data.y_key = y_key;
  data.reduced = true;
  std::vector<std::string> fields;
  while (AsRunDirError([&] { return reader.Next(fields); })) {
    const std::string where = results.string() + ": line " + std::to_string(reader.line_number());
    const std::optional<double> index = ParseNumber(fields[0]);
    if (!index || *index < 0 || *index >= spec.size()) {
      throw RunDirError(where + ": index '" + fields[0] + "' is not a run of " + copy.string());
    }
    PhasePoint point;
    point.index = static_cast<int>(*index);
    for (std::size_t k = 0; k < spec.keys.size(); ++k) {
      const auto it = column.find(spec.keys[k]);
      if (it == column.end() ||
          fields[it->second] != spec.values[static_cast<std::size_t>(point.index)][k]) {
        throw RunDirError(where + ": " + spec.keys[k] + " differs from run " + fields[0] + " of " +
                          copy.string() + "; the two files are from different sweeps");
      }
    }
    const ReducedRun run = BuildReducedRun(spec, point.index);
    if (first_run) {
      first_run = false;
      shared = {run.params.a,
                run.params.b,
                run.params.sigma,
                run.params.k_s,
                run.simulation.tau_p,
                run.simulation.tau_s};
    }
    common = common && run.params.a == shared.a && run.params.b == shared.b &&
             run.params.sigma == shared.sigma && run.params.k_s == shared.k_s;
    common_tau_p = common_tau_p && run.simulation.tau_p == shared.tau_p;
    common_tau_s = common_tau_s && run.simulation.tau_s == shared.tau_s;
    const auto value = [&](const std::string& key) {
      const auto it = column.find(key);
      if (it == column.end()) return derived(run, key);
      const std::optional<double> v = ParseNumber(fields[it->second]);
      if (!v) throw AxisValueError(where, key, fields[it->second]);
      return *v;
    };
    point.x = value(x_key);
    point.y = value(y_key);
    point.regime = ClassifyRegime(fields[column["status"]], fields[column["nash_class"]]);
    ++data.count[static_cast<int>(point.regime)];
    data.points.push_back(point);
  }
  if (data.points.empty()) throw RunDirError(results.string() + ": no result rows");
  std::sort(data.points.begin(), data.points.end(), [](const PhasePoint& a, const PhasePoint& b) {
    return a.index < b.index;
  });
  if (common) {
    if (!common_tau_p) shared.tau_p = NAN;
    if (!common_tau_s) shared.tau_s = NAN;
    data.reduced_common = shared;
  }
  return data;
}

// A warning per axis on which every run has the same value (the sweep did
// not vary that key): the diagram then collapses to one row or column.
void AddConstantAxisWarnings(PhaseData& data) {
  if (data.points.size() < 2) return;
  for (const bool is_x : {true, false}) {
    const double first = is_x ? data.points.front().x : data.points.front().y;
    const bool constant = std::all_of(data.points.begin(), data.points.end(), [&](const auto& q) {
      return (is_x ? q.x : q.y) == first;
    });
    if (!constant) continue;
    const std::string& key = is_x ? data.x_key : data.y_key;
    data.warnings.push_back(std::string(is_x ? "--x " : "--y ") + key + ": every run has " + key +
                            " = " + internal::FormatSignificant(first, 6) +
                            " (the sweep did not vary it), so the diagram is a single " +
                            (is_x ? "column" : "row"));
  }
}

}  // namespace

const char* ToString(PhaseRegime regime) {
  switch (regime) {
    case PhaseRegime::kConvergedNash:
      return "converged_nash";
    case PhaseRegime::kConvergedNotNash:
      return "converged_not_nash";
    case PhaseRegime::kConvergedUnknown:
      return "converged_unknown";
    case PhaseRegime::kPeriodic:
      return "periodic";
    case PhaseRegime::kOther:
      return "other";
  }
  return "other";
}

PhaseRegime ClassifyRegime(const std::string& status, const std::string& nash_class) {
  if (status == "periodic") return PhaseRegime::kPeriodic;
  if (status != "converged") return PhaseRegime::kOther;
  if (nash_class == "local_nash") return PhaseRegime::kConvergedNash;
  if (nash_class == "not_nash" || nash_class == "degenerate") return PhaseRegime::kConvergedNotNash;
  return PhaseRegime::kConvergedUnknown;
}

PhaseData LoadPhaseData(const fs::path& sweep_dir,
                        const std::string& x_key_in,
                        const std::string& y_key_in) {
  const fs::path results = sweep_dir / kSweepResultsName;
  const bool reduced = SweepCopyIsReduced(sweep_dir / kSweepCopyName);
  const std::string x_key = !x_key_in.empty() ? x_key_in : (reduced ? kEpsilonKey : kGammaKey);
  const std::string y_key =
      !y_key_in.empty() ? y_key_in : (reduced ? kGammaKey : kAdversariesSigma);
  SweepResultsReader reader = AsRunDirError([&] { return SweepResultsReader(sweep_dir); });
  const std::vector<std::string>& header = reader.header();
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const char* required : {"status", "nash_class"}) {
    if (column.count(required) == 0) {
      throw RunDirError(results.string() + ": no '" + required +
                        "' column; not a sweep results file");
    }
  }

  if (reduced) {
    PhaseData data = LoadReducedPhaseData(sweep_dir, results, reader, column, x_key, y_key);
    AddConstantAxisWarnings(data);
    return data;
  }

  FixedValues fixed(sweep_dir / kSweepCopyName);
  // Per key: a column index, or a fixed value for every row.
  struct Source {
    std::optional<std::size_t> column;
    double value = 0.0;
  };
  const auto source_of = [&](const std::string& key) {
    Source source;
    if (column.count(key) != 0) {
      source.column = column[key];
    } else {
      source.value = fixed.Get(key, results);
    }
    return source;
  };
  const auto value_of = [&](const Source& source,
                            const std::vector<std::string>& fields,
                            const std::string& key,
                            int line_number) {
    if (!source.column) return source.value;
    const std::optional<double> value = ParseNumber(fields[*source.column]);
    if (!value) {
      throw AxisValueError(
          results.string() + ": line " + std::to_string(line_number), key, fields[*source.column]);
    }
    return *value;
  };
  std::optional<Source> x_source, y_source, kp_source, ks_source;
  if (x_key == kGammaKey || y_key == kGammaKey) {
    kp_source = source_of(kAgentsGain);
    ks_source = source_of(kAdversariesGain);
  }
  if (x_key != kGammaKey) x_source = source_of(x_key);
  if (y_key != kGammaKey) y_source = source_of(y_key);

  PhaseData data;
  data.x_key = x_key;
  data.y_key = y_key;
  std::vector<std::string> fields;
  while (AsRunDirError([&] { return reader.Next(fields); })) {
    const int line_number = reader.line_number();
    PhasePoint point;
    const std::optional<double> index = ParseNumber(fields[0]);
    if (!index) {
      throw RunDirError(results.string() + ": line " + std::to_string(line_number) +
                        ": index is not a number");
    }
    point.index = static_cast<int>(*index);
    double gamma = 0.0;
    if (kp_source) {
      const double k_s = value_of(*ks_source, fields, kAdversariesGain, line_number);
      if (!(k_s > 0.0)) {
        throw RunDirError(results.string() + ": line " + std::to_string(line_number) +
                          ": adversaries.gain must be > 0 for gamma");
      }
      gamma = value_of(*kp_source, fields, kAgentsGain, line_number) / k_s;
    }
    point.x = x_source ? value_of(*x_source, fields, x_key, line_number) : gamma;
    point.y = y_source ? value_of(*y_source, fields, y_key, line_number) : gamma;
    point.regime = ClassifyRegime(fields[column["status"]], fields[column["nash_class"]]);
    ++data.count[static_cast<int>(point.regime)];
    data.points.push_back(point);
  }
  if (data.points.empty()) throw RunDirError(results.string() + ": no result rows");
  std::sort(data.points.begin(), data.points.end(), [](const PhasePoint& a, const PhasePoint& b) {
    return a.index < b.index;
  });
  AddConstantAxisWarnings(data);
  return data;
}

GnuplotFigure PhaseFigure(const PhaseData& data) {
  std::vector<double> xs, ys;
  for (const PhasePoint& point : data.points) {
    xs.push_back(point.x);
    ys.push_back(point.y);
  }
  const double half_width = HalfSpacing(xs);
  const double half_height = HalfSpacing(ys);
  std::ostringstream dat;
  dat << "# x = " << data.x_key << ", y = " << data.y_key
      << "; regime: 0 converged_nash, 1 converged_not_nash, 2 converged_unknown, 3 periodic, 4 "
         "other\n"
      << "# x y regime half_width half_height index\n";
  for (const PhasePoint& point : data.points) {
    dat << FormatGnuplot(point.x) << ' ' << FormatGnuplot(point.y) << ' '
        << static_cast<int>(point.regime) << ' ' << FormatGnuplot(half_width) << ' '
        << FormatGnuplot(half_height) << ' ' << point.index << '\n';
  }
  const auto [x_lo, x_hi] = std::minmax_element(xs.begin(), xs.end());
  const auto [y_lo, y_hi] = std::minmax_element(ys.begin(), ys.end());
  std::ostringstream settings;
  settings << "set xlabel '" << AxisLabel(data.x_key) << "'\n"
           << "set ylabel '" << AxisLabel(data.y_key) << "'\n"
           << "set xrange [" << FormatGnuplot(*x_lo - half_width) << ":"
           << FormatGnuplot(*x_hi + half_width) << "]\n"
           << "set yrange [" << FormatGnuplot(*y_lo - half_height) << ":"
           << FormatGnuplot(*y_hi + half_height) << "]\n"
           << "set style fill solid 1.0 noborder\n"
           // The key in the terminal's font, as in every other figure; below
           // the plot, three entries a row at most (gnuplot makes room).
           << "set key outside below center horizontal Left reverse samplen 1.2 width 1 maxcols "
              "3\n"
           << "unset grid\n";
  std::string plot = "plot";
  bool first = true;
  for (int r = 0; r < kPhaseRegimeCount; ++r) {
    if (data.count[r] == 0) continue;  // gnuplot rejects an all-undefined curve in some versions
    plot += first ? " " : ", \\\n     ";
    first = false;
    plot += "'phase.dat' using 1:($3 == " + std::to_string(r) +
            " ? $2 : NaN):4:5 with boxxyerror lc rgb '" + kRegimeStyles[r].colour + "' title '" +
            kRegimeStyles[r].label + " (" + std::to_string(data.count[r]) + ")'";
  }
  GnuplotFigure figure;
  figure.name = "phase";
  figure.data_files.emplace_back("phase.dat", dat.str());
  // The 1-D game's analytic curves, in the (epsilon, gamma) plane.
  const bool eps_x = data.x_key == kEpsilonKey && data.y_key == kGammaKey;
  const bool eps_y = data.x_key == kGammaKey && data.y_key == kEpsilonKey;
  if (data.reduced && (eps_x || eps_y)) {
    const double eps_lo = eps_x ? *x_lo - half_width : *y_lo - half_height;
    const double eps_hi = eps_x ? *x_hi + half_width : *y_hi + half_height;
    const double gamma_lo = eps_x ? *y_lo - half_height : *x_lo - half_width;
    const double gamma_hi = eps_x ? *y_hi + half_height : *x_hi + half_width;
    const double eps_c = EpsilonCritical();
    std::ostringstream overlay;
    overlay
        << "# 1-D game (reduced_game.h): block 0 the Hopf curve gamma_H(epsilon) = mu4/mu2 - 1\n"
        << "# (AnalyzeReducedGame), block 1 the line epsilon = epsilon_c = " << FormatGnuplot(eps_c)
        << "\n"
        << "# epsilon gamma\n";
    std::string overlay_plot;
    const std::string columns = eps_x ? "1:2" : "2:1";
    if (eps_hi > eps_c) {
      const double from = std::max(eps_c, eps_lo);
      for (int k = 0; k < kPhaseOverlaySamples; ++k) {
        const double eps = from + (eps_hi - from) * k / (kPhaseOverlaySamples - 1.0);
        // The midpoint analysis depends on epsilon only: [-eps, eps], sigma = 1.
        const double gamma_h = AnalyzeReducedGame(-eps, eps, 1.0, 1.0, 1.0).gamma_hopf;
        overlay << FormatGnuplot(eps) << ' ' << FormatGnuplot(gamma_h) << '\n';
      }
      overlay_plot += ", \\\n     'phase_overlay.dat' index 0 using " + columns +
                      " with lines lw 3 lc rgb '#000000' title '{/:Italic γ_H}({/:Italic ε}) = "
                      "{/:Italic μ}_4/{/:Italic μ}_2 − 1'";
    } else {
      overlay << "# (epsilon range below epsilon_c: no Hopf curve)\n"
              << FormatGnuplot(eps_lo) << " NaN\n";
    }
    overlay << "\n\n";
    overlay << FormatGnuplot(eps_c) << ' ' << FormatGnuplot(gamma_lo) << '\n'
            << FormatGnuplot(eps_c) << ' ' << FormatGnuplot(gamma_hi) << '\n';
    if (eps_c > eps_lo && eps_c < eps_hi) {
      char label[64];
      std::snprintf(label, sizeof(label), "%.4f", eps_c);
      overlay_plot += ", \\\n     'phase_overlay.dat' index 1 using " + columns +
                      " with lines lw 3 dt 2 lc rgb '#000000' title '{/:Italic ε_c} = " + label +
                      "'";
    }
    figure.data_files.emplace_back("phase_overlay.dat", overlay.str());
    plot += overlay_plot;
  }
  // The delayed 1-D game's crossing delays, in the (gamma, tau) plane.
  const auto is_delay = [](const std::string& key) {
    return key == kAgentsDelay || key == kAdversariesDelay;
  };
  const bool tau_y = data.x_key == kGammaKey && is_delay(data.y_key);
  const bool tau_x = data.y_key == kGammaKey && is_delay(data.x_key);
  if (data.reduced && data.reduced_common && (tau_x || tau_y)) {
    const ReducedPhaseCommon& c = *data.reduced_common;
    const std::string& tau_key = tau_y ? data.y_key : data.x_key;
    // Only the total delay enters; the axis shows one part, the other is fixed.
    const double other = tau_key == kAgentsDelay ? c.tau_s : c.tau_p;
    if (std::isfinite(other)) {
      const double gamma_lo = tau_y ? *x_lo - half_width : *y_lo - half_height;
      const double gamma_hi = tau_y ? *x_hi + half_width : *y_hi + half_height;
      const double tau_lo = tau_y ? *y_lo - half_height : *x_lo - half_width;
      const double tau_hi = tau_y ? *y_hi + half_height : *x_hi + half_width;
      // gamma_H depends on epsilon only; above it the midpoint is stable without delay
      // and the crossings tau_0 < tau_1 < ... are continuous in gamma (theta in (0, pi)).
      const double gamma_h = AnalyzeReducedGame(c.a, c.b, c.sigma, c.k_s, c.k_s).gamma_hopf;
      std::ostringstream overlay;
      overlay << "# delayed 1-D game (reduced_game.h, ReducedGameDelayCrossings) on ["
              << FormatGnuplot(c.a) << ", " << FormatGnuplot(c.b)
              << "], sigma = " << FormatGnuplot(c.sigma) << ", k_s = " << FormatGnuplot(c.k_s)
              << "\n"
              << "# block 0: gamma and the crossing delays tau_n - " << FormatGnuplot(other)
              << " (the fixed other delay), n = 0.." << kPhaseDelayCrossings - 1
              << ", for gamma > gamma_H; block 1: the line gamma = gamma_H = "
              << FormatGnuplot(gamma_h) << "\n";
      std::string overlay_plot;
      const auto using_column = [&](int n) {
        const std::string tau_column = std::to_string(n + 2);
        return tau_y ? "1:" + tau_column : tau_column + ":1";
      };
      const double from = std::max(gamma_lo, gamma_h);
      bool crossings_exist = false;
      // Per crossing, whether it enters the plotted delays (only those are drawn).
      std::vector<bool> in_range(kPhaseDelayCrossings, false);
      if (gamma_hi > from) {
        for (int k = 0; k < kPhaseOverlaySamples; ++k) {
          // The first sample just above gamma_H, where tau_0 -> 0.
          const double gamma =
              from + (gamma_hi - from) * (k + (k == 0 ? 1e-9 : 0.0)) / (kPhaseOverlaySamples - 1.0);
          const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(
              c.a, c.b, c.sigma, gamma * c.k_s, c.k_s, kPhaseDelayCrossings);
          if (!crossings.omega) break;  // |delta| >= D: no crossing at any gamma
          crossings_exist = true;
          overlay << FormatGnuplot(gamma);
          for (int n = 0; n < kPhaseDelayCrossings; ++n) {
            const double tau = crossings.tau[n] - other;
            overlay << ' ' << FormatGnuplot(tau);
            if (tau >= tau_lo && tau <= tau_hi) in_range[n] = true;
          }
          overlay << '\n';
        }
      }
      if (!crossings_exist) {
        overlay
            << "# (no crossing in the gamma range: stable for every delay, or gamma < gamma_H)\n"
            << FormatGnuplot(gamma_lo);
        for (int n = 0; n < kPhaseDelayCrossings; ++n) overlay << " NaN";
        overlay << '\n';
      } else {
        overlay_plot +=
            ", \\\n     'phase_overlay.dat' index 0 using " + using_column(0) +
            " with lines lw 3 lc rgb '#000000' title 'critical delay {/:Italic τ_0}({/:Italic γ})'";
        bool titled = false;
        for (int n = 1; n < kPhaseDelayCrossings; ++n) {
          if (!in_range[n]) continue;
          overlay_plot +=
              ", \\\n     'phase_overlay.dat' index 0 using " + using_column(n) +
              " with lines lw 2 dt 2 lc rgb '#000000' " +
              (titled ? "notitle" : "title 'further crossings {/:Italic τ_n}({/:Italic γ})'");
          titled = true;
        }
      }
      overlay << "\n\n";
      overlay << FormatGnuplot(gamma_h) << ' ' << FormatGnuplot(tau_lo) << '\n'
              << FormatGnuplot(gamma_h) << ' ' << FormatGnuplot(tau_hi) << '\n';
      if (gamma_h > gamma_lo && gamma_h < gamma_hi) {
        char label[64];
        std::snprintf(label, sizeof(label), "%.4f", gamma_h);
        overlay_plot +=
            ", \\\n     'phase_overlay.dat' index 1 using " + std::string(tau_y ? "1:2" : "2:1") +
            " with lines lw 3 dt 3 lc rgb '#000000' title '{/:Italic γ_H} = " + label + "'";
      }
      figure.data_files.emplace_back("phase_overlay.dat", overlay.str());
      plot += overlay_plot;
    }
  }
  figure.script = GnuplotFigureScript(
      figure.name, "phase diagram of a sweep, coloured by regime", settings.str(), plot);
  return figure;
}

std::vector<fs::path> WritePhaseDiagram(const PhaseData& data,
                                        const fs::path& out_dir,
                                        const std::vector<std::string>& formats) {
  return RenderGnuplotFigures({PhaseFigure(data)}, out_dir, formats);
}

}  // namespace covgame
