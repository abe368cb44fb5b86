// Phase diagrams of a sweep (phase.h): results.csv -> (x, y, regime) ->
// a gnuplot figure.
#include "covgame/phase.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "covgame/scenario.h"
#include "covgame/sweep.h"

namespace covgame {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAgentsGain = "agents.gain";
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

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

// One CSV line into fields; double-quoted fields may hold commas and
// doubled quotes. False on an unterminated quote.
bool SplitCsvLine(const std::string& line, std::vector<std::string>& fields) {
  fields.assign(1, std::string());
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c != '"') {
        fields.back() += c;
      } else if (k + 1 < line.size() && line[k + 1] == '"') {
        fields.back() += '"';
        ++k;
      } else {
        quoted = false;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return !quoted;
}

std::optional<double> ParseNumber(const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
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
                          "' (not a column of " + results.filename().string() + "): " + error.what());
      }
    }
    const GameParameters& params = scenario_->params;
    if (key == kAgentsGain) return params.k_p;
    if (key == kAdversariesGain) return params.k_s;
    const bool uniform = std::all_of(params.sigma.begin(), params.sigma.end(),
                                     [&](double s) { return s == params.sigma.front(); });
    if (params.sigma.empty() || !uniform) {
      throw RunDirError(path_.string() + ": adversaries.sigma differs between adversaries; "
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
  if (key == kAgentsGain) return "{/:Italic k_p}";
  if (key == kAdversariesGain) return "{/:Italic k_s}";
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

}  // namespace

const char* ToString(PhaseRegime regime) {
  switch (regime) {
    case PhaseRegime::kConvergedNash: return "converged_nash";
    case PhaseRegime::kConvergedNotNash: return "converged_not_nash";
    case PhaseRegime::kConvergedUnknown: return "converged_unknown";
    case PhaseRegime::kPeriodic: return "periodic";
    case PhaseRegime::kOther: return "other";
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

PhaseData LoadPhaseData(const fs::path& sweep_dir, const std::string& x_key,
                        const std::string& y_key) {
  const fs::path results = sweep_dir / kSweepResultsName;
  std::ifstream in(results, std::ios::binary);
  if (!in) {
    throw RunDirError(results.string() + ": cannot read; give the --out directory of a "
                      "finished `covgame sweep`");
  }
  std::string line;
  std::vector<std::string> header;
  if (!std::getline(in, line) || !SplitCsvLine(line, header) || header.front() != "index") {
    throw RunDirError(results.string() + ": line 1 is not a sweep results header");
  }
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const char* required : {"status", "nash_class"}) {
    if (column.count(required) == 0) {
      throw RunDirError(results.string() + ": no '" + required + "' column; not a sweep results file");
    }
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
  const auto value_of = [&](const Source& source, const std::vector<std::string>& fields,
                            const std::string& key, int line_number) {
    if (!source.column) return source.value;
    const std::optional<double> value = ParseNumber(fields[*source.column]);
    if (!value) {
      throw RunDirError(results.string() + ": line " + std::to_string(line_number) + ": " + key +
                        " = '" + fields[*source.column] + "' is not a number");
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
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (!SplitCsvLine(line, fields) || fields.size() != header.size()) {
      throw RunDirError(results.string() + ": line " + std::to_string(line_number) + " has " +
                        std::to_string(fields.size()) + " fields, the header " +
                        std::to_string(header.size()) + " (truncated? finish it with --resume)");
    }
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
  std::sort(data.points.begin(), data.points.end(),
            [](const PhasePoint& a, const PhasePoint& b) { return a.index < b.index; });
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
      << "; regime: 0 converged_nash, 1 converged_not_nash, 2 converged_unknown, 3 periodic, 4 other\n"
      << "# x y regime half_width half_height index\n";
  for (const PhasePoint& point : data.points) {
    dat << Num(point.x) << ' ' << Num(point.y) << ' ' << static_cast<int>(point.regime) << ' '
        << Num(half_width) << ' ' << Num(half_height) << ' ' << point.index << '\n';
  }
  const auto [x_lo, x_hi] = std::minmax_element(xs.begin(), xs.end());
  const auto [y_lo, y_hi] = std::minmax_element(ys.begin(), ys.end());
  std::ostringstream settings;
  settings << "set xlabel '" << AxisLabel(data.x_key) << "'\n"
           << "set ylabel '" << AxisLabel(data.y_key) << "'\n"
           << "set xrange [" << Num(*x_lo - half_width) << ":" << Num(*x_hi + half_width) << "]\n"
           << "set yrange [" << Num(*y_lo - half_height) << ":" << Num(*y_hi + half_height) << "]\n"
           << "set style fill solid 1.0 noborder\n"
           << "set key outside below center horizontal font ',16' samplen 1.5 width 1\n"
           << "set bmargin 7\n"
           << "unset grid\n";
  std::string plot = "plot";
  bool first = true;
  for (int r = 0; r < kPhaseRegimeCount; ++r) {
    if (data.count[r] == 0) continue;  // gnuplot rejects an all-undefined curve in some versions
    plot += first ? " " : ", \\\n     ";
    first = false;
    plot += "'phase.dat' using 1:($3 == " + std::to_string(r) + " ? $2 : NaN):4:5 with boxxyerror lc rgb '" +
            kRegimeStyles[r].colour + "' title '" + kRegimeStyles[r].label + " (" +
            std::to_string(data.count[r]) + ")'";
  }
  GnuplotFigure figure;
  figure.name = "phase";
  figure.data_files.emplace_back("phase.dat", dat.str());
  figure.script = GnuplotFigureScript(figure.name, "phase diagram of a sweep, coloured by regime",
                                      settings.str(), plot);
  return figure;
}

std::vector<fs::path> WritePhaseDiagram(const PhaseData& data, const fs::path& out_dir) {
  return RenderGnuplotFigures({PhaseFigure(data)}, out_dir);
}

}  // namespace covgame
