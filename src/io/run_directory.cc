// The run directory: writer and reader of trajectory.csv and summary.json
// (covgame/io/run_directory.h).
#include "covgame/io/run_directory.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "covgame/io/atomic_write.h"
#include "internal/csv.h"
#include "internal/number_format.h"
#include "run_directory_json.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using internal::FormatShortest;
using nlohmann::json;

constexpr const char* kTrajectoryFile = "trajectory.csv";
constexpr const char* kSummaryFile = "summary.json";
constexpr const char* kPathFile = "path.csv";

// The header line of trajectory.csv (without its line break).
std::string TrajectoryHeader(int M, int N) {
  std::string header = "t,H,lyapunov_ratio";
  for (int i = 1; i <= M; ++i) {
    header += ",p" + std::to_string(i) + "x,p" + std::to_string(i) + "y";
  }
  for (int j = 1; j <= N; ++j) {
    header += ",s" + std::to_string(j) + "x,s" + std::to_string(j) + "y";
  }
  return header;
}

// The header line of path.csv: trajectory.csv's without H and
// lyapunov_ratio, which the path's points do not evaluate.
std::string PathHeader(int M, int N) {
  return "t" + TrajectoryHeader(M, N).substr(std::string("t,H,lyapunov_ratio").size());
}

// ---- reading ----

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw RunDirError(path.string() +
                      ": cannot open (is this a `covgame simulate --out` directory?)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// strtod reads the shortest round-trip spelling, "inf" and "nan" back.
double ParseNumber(const std::string& field, const fs::path& file, int line_number) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (field.empty() || end == begin || *end != '\0') {
    throw RunDirError(file.string() + ":" + std::to_string(line_number) + ": '" + field +
                      "' is not a number");
  }
  return value;
}

// Number of teams' members in a trajectory header: the count of consecutive
// "<team>1x", "<team>2x", ... columns.
int CountMembers(const std::vector<std::string>& header, char team) {
  int count = 0;
  while (std::find(header.begin(), header.end(), team + std::to_string(count + 1) + "x") !=
         header.end()) {
    ++count;
  }
  return count;
}

// The samples of trajectory.csv.
struct Trajectory {
  std::vector<double> t, H, lyapunov_ratio;
  std::vector<GameState> states;
};

// trajectory.csv, or with `path` a path.csv (no H and lyapunov_ratio
// columns; may have no rows).
Trajectory ReadTrajectory(const fs::path& csv_path, bool path = false) {
  std::ifstream csv(csv_path);
  if (!csv)
    throw RunDirError(csv_path.string() +
                      ": cannot open (is this a `covgame simulate --out` directory?)");
  std::string line;
  if (!std::getline(csv, line))
    throw RunDirError(csv_path.string() + ": empty file, expected a header line");
  std::vector<std::string> header;
  const bool parsed = internal::ParseCsvRecord(line, header);
  const int M = parsed ? CountMembers(header, 'p') : 0;
  const int N = parsed ? CountMembers(header, 's') : 0;
  if (M < 1 || N < 1 ||
      internal::CsvRecord(header) != (path ? PathHeader(M, N) : TrajectoryHeader(M, N))) {
    throw RunDirError(csv_path.string() + ": header must be " +
                      (path ? "t" : "t,H,lyapunov_ratio") +
                      ",p1x,p1y,...,pMx,pMy,s1x,s1y,...,sNx,sNy with M >= 1 and N >= 1");
  }
  const std::size_t columns = header.size();

  Trajectory trajectory;
  std::vector<std::string> fields;
  int line_number = 1;
  while (std::getline(csv, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    if (!internal::ParseCsvRecord(line, fields) || fields.size() != columns) {
      throw RunDirError(csv_path.string() + ":" + std::to_string(line_number) + ": " +
                        std::to_string(fields.size()) + " fields, header has " +
                        std::to_string(columns));
    }
    auto get = [&](std::size_t column) {
      return ParseNumber(fields[column], csv_path, line_number);
    };
    const double t = get(0);
    if (!trajectory.t.empty() && t < trajectory.t.back()) {
      throw RunDirError(csv_path.string() + ":" + std::to_string(line_number) + ": t decreases");
    }
    trajectory.t.push_back(t);
    std::size_t column = 1;
    if (!path) {
      trajectory.H.push_back(get(1));
      trajectory.lyapunov_ratio.push_back(get(2));
      column = 3;
    }
    GameState state;
    for (int i = 0; i < M; ++i, column += 2) state.p.emplace_back(get(column), get(column + 1));
    for (int j = 0; j < N; ++j, column += 2) state.s.emplace_back(get(column), get(column + 1));
    trajectory.states.push_back(std::move(state));
  }
  if (trajectory.t.empty() && !path) throw RunDirError(csv_path.string() + ": no data rows");
  return trajectory;
}

// The node at a dotted key path ("scenario.agents.gain"), or null.
const json* FindKey(const json& root, const std::string& dotted) {
  const json* node = &root;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
}

// The number at `key`, or 0 when it is missing or not a number.
double OptionalNumberAt(const json& summary, const std::string& key) {
  const json* node = FindKey(summary, key);
  return node != nullptr && node->is_number() ? node->get<double>() : 0.0;
}

double NumberAt(const json& summary, const std::string& key, const fs::path& file) {
  const json* node = FindKey(summary, key);
  if (node == nullptr || !node->is_number())
    throw RunDirError(file.string() + ": missing number " + key);
  return node->get<double>();
}

std::string StringAt(const json& summary, const std::string& key) {
  const json* node = FindKey(summary, key);
  return node && node->is_string() ? node->get<std::string>() : std::string();
}

ConvexPolygon ReadDomain(const json& summary, const fs::path& file) {
  const std::string key = "scenario.domain.vertices";
  const json* node = FindKey(summary, key);
  if (node == nullptr) throw RunDirError(file.string() + ": missing " + key);
  const std::string malformed = file.string() + ": " + key + " must be a list of [x, y]";
  if (!node->is_array()) throw RunDirError(malformed);
  Points vertices;
  for (const json& item : *node) {
    if (!item.is_array() || item.size() != 2 || !item[0].is_number() || !item[1].is_number()) {
      throw RunDirError(malformed);
    }
    vertices.emplace_back(item[0].get<double>(), item[1].get<double>());
  }
  try {
    return ConvexPolygon(std::move(vertices));
  } catch (const std::invalid_argument& error) {
    throw RunDirError(file.string() + ": scenario.domain: " + error.what());
  }
}

// A gain as ScenarioToJson writes it: one number (the common factor, no
// weights), or a list of `members` per-member gains (the common factor 1 and
// the gains as weights, as the scenario parser reads them).
double ReadGain(const json& summary,
                const std::string& key,
                int members,
                std::vector<double>& weights,
                const fs::path& file) {
  weights.clear();
  const json* node = FindKey(summary, key);
  if (node == nullptr || !node->is_array()) return NumberAt(summary, key, file);
  for (const json& value : *node) {
    if (!value.is_number() || !(value.get<double>() > 0.0)) {
      throw RunDirError(file.string() + ": " + key + " must hold numbers > 0");
    }
    weights.push_back(value.get<double>());
  }
  if (static_cast<int>(weights.size()) != members) {
    throw RunDirError(file.string() + ": " + key + " has " + std::to_string(weights.size()) +
                      " values but trajectory.csv has " + std::to_string(members));
  }
  return 1.0;
}

// A speed limit: absent means none (+inf); present, a number > 0.
double OptionalSpeedAt(const json& summary, const std::string& key, const fs::path& file) {
  const json* node = FindKey(summary, key);
  if (node == nullptr) return std::numeric_limits<double>::infinity();
  if (!node->is_number() || !(node->get<double>() > 0.0)) {
    throw RunDirError(file.string() + ": " + key + " must be a number > 0");
  }
  return node->get<double>();
}

// scenario.importance as ScenarioToJson writes it, or none when absent.
ImportanceDensity ReadImportance(const json& summary, const fs::path& file) {
  ImportanceDensity importance;
  const json* node = FindKey(summary, "scenario.importance");
  if (node == nullptr || node->is_null()) return importance;
  const std::string malformed =
      file.string() +
      ": scenario.importance must have uniform >= 0 and lists positions, weights, sigma of one "
      "size";
  try {
    importance.uniform = node->at("uniform").get<double>();
    for (const json& q : node->at("positions")) {
      importance.centers.emplace_back(q.at(0).get<double>(), q.at(1).get<double>());
    }
    for (const json& w : node->at("weights")) importance.weights.push_back(w.get<double>());
    for (const json& value : node->at("sigma")) importance.sigma.push_back(value.get<double>());
  } catch (const json::exception&) {
    throw RunDirError(malformed);
  }
  if (!(importance.uniform >= 0.0) || importance.weights.size() != importance.centers.size() ||
      importance.sigma.size() != importance.centers.size()) {
    throw RunDirError(malformed);
  }
  return importance;
}

// scenario.adversaries.covariance when present (runs with full covariances):
// one [[a, b], [b, c]] per adversary; empty when absent.
std::vector<Eigen::Matrix2d> ReadCovariance(const json& summary, int N, const fs::path& file) {
  const std::string key = "scenario.adversaries.covariance";
  const json* node = FindKey(summary, key);
  if (node == nullptr) return {};
  const std::string malformed = file.string() + ": " + key + " must be a list of " +
                                std::to_string(N) + " matrices [[a, b], [b, c]], one per adversary";
  if (!node->is_array() || static_cast<int>(node->size()) != N) throw RunDirError(malformed);
  std::vector<Eigen::Matrix2d> covariance;
  for (const json& matrix : *node) {
    Eigen::Matrix2d m;
    if (!matrix.is_array() || matrix.size() != 2) throw RunDirError(malformed);
    for (int r = 0; r < 2; ++r) {
      const json& row = matrix[r];
      if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number()) {
        throw RunDirError(malformed);
      }
      m(r, 0) = row[0].get<double>();
      m(r, 1) = row[1].get<double>();
    }
    covariance.push_back(m);
  }
  return covariance;
}

std::vector<double> ReadSigma(const json& summary, int N, const fs::path& file) {
  const std::string key = "scenario.adversaries.sigma";
  const json* node = FindKey(summary, key);
  if (node == nullptr || !node->is_array())
    throw RunDirError(file.string() + ": missing " + key + " (a list, one per adversary)");
  std::vector<double> sigma;
  for (const json& value : *node) {
    if (!value.is_number()) throw RunDirError(file.string() + ": " + key + " must hold numbers");
    sigma.push_back(value.get<double>());
  }
  if (static_cast<int>(sigma.size()) != N) {
    throw RunDirError(file.string() + ": " + key + " has " + std::to_string(sigma.size()) +
                      " values but trajectory.csv has " + std::to_string(N) + " adversaries");
  }
  for (double value : sigma) {
    if (!(value > 0.0)) throw RunDirError(file.string() + ": " + key + " values must be > 0");
  }
  return sigma;
}

}  // namespace

// ---- writing ----

std::string EvalJson(const GameState& state, const GameEvaluation& evaluation) {
  return internal::EvalToJson(state, evaluation).dump(2);
}

std::string EvalJson(const GameParameters& params,
                     const GameState& state,
                     const GameEvaluation& evaluation) {
  return internal::EvalToJson(params, state, evaluation).dump(2);
}

std::string TrajectoryCsv(const std::vector<TrajectorySample>& samples, int M, int N) {
  std::string csv = TrajectoryHeader(M, N) + '\n';
  const Eigen::Index state_size = 2 * (M + N);
  for (const TrajectorySample& sample : samples) {
    if (sample.x.size() != state_size) {
      throw std::invalid_argument("TrajectoryCsv: sample at t = " + FormatShortest(sample.t) +
                                  " has " + std::to_string(sample.x.size()) +
                                  " state entries, expected " + std::to_string(state_size));
    }
    csv += FormatShortest(sample.t);
    csv += ',' + FormatShortest(sample.H);
    csv += ',' + FormatShortest(sample.lyapunov_ratio);
    for (Eigen::Index k = 0; k < state_size; ++k) csv += ',' + FormatShortest(sample.x[k]);
    csv += '\n';
  }
  return csv;
}

std::string PathCsv(const std::vector<TrajectorySample>& path, int M, int N) {
  std::string csv = PathHeader(M, N) + '\n';
  const Eigen::Index state_size = 2 * (M + N);
  for (const TrajectorySample& point : path) {
    if (point.x.size() != state_size) {
      throw std::invalid_argument("PathCsv: point at t = " + FormatShortest(point.t) + " has " +
                                  std::to_string(point.x.size()) + " state entries, expected " +
                                  std::to_string(state_size));
    }
    csv += FormatShortest(point.t);
    for (Eigen::Index k = 0; k < state_size; ++k) csv += ',' + FormatShortest(point.x[k]);
    csv += '\n';
  }
  return csv;
}

double LyapunovRatioMaxTail(const std::vector<TrajectorySample>& samples) {
  if (samples.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = samples.size();
  const std::size_t tail = (n + kLyapunovTailDivisor - 1) / kLyapunovTailDivisor;  // >= 1
  double sup = -std::numeric_limits<double>::infinity();
  for (std::size_t k = n - tail; k < n; ++k) sup = std::max(sup, samples[k].lyapunov_ratio);
  return sup;
}

std::string SummaryJson(const Scenario& scenario,
                        const SimulationResult& result,
                        const GameEvaluation* final_evaluation) {
  return internal::SummaryToJson(scenario, result, final_evaluation).dump(2);
}

std::optional<GameEvaluation> FinalEvaluation(const GameParameters& params,
                                              const SimulationResult& result) {
  try {
    return EvaluateGame(params, result.final_state);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // no partition at the final state
  }
}

void WriteSimulationOutputs(const std::string& directory,
                            const Scenario& scenario,
                            const SimulationResult& result,
                            const GameEvaluation* final_evaluation) {
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  WriteFilesAtomically(directory,
                       {{kTrajectoryFile, TrajectoryCsv(result.samples, M, N)},
                        {kPathFile, PathCsv(result.path, M, N)},
                        {kSummaryFile, SummaryJson(scenario, result, final_evaluation) + "\n"}});
}

// ---- reading ----

RunData LoadRunDir(const fs::path& run_dir) {
  if (!fs::is_directory(run_dir)) {
    throw RunDirError(run_dir.string() +
                      ": not a directory (expected the --out directory of `covgame simulate`)");
  }
  // A write killed half-way is rolled back first: the pair read is always
  // one written together.
  RecoverInterruptedWrites(run_dir.string());
  const fs::path summary_path = run_dir / kSummaryFile;
  json summary;
  try {
    summary = json::parse(ReadWholeFile(summary_path));
  } catch (const json::exception& error) {  // parse_error, or out_of_range for 1e999
    throw RunDirError(summary_path.string() + ": invalid JSON: " + error.what());
  }
  Trajectory trajectory = ReadTrajectory(run_dir / kTrajectoryFile);
  const int M = trajectory.states.front().M();
  const int N = trajectory.states.front().N();

  ConvexPolygon domain = ReadDomain(summary, summary_path);
  std::vector<double> agent_weight;
  std::vector<double> adversary_weight;
  const double k_p = ReadGain(summary, "scenario.agents.gain", M, agent_weight, summary_path);
  const double k_s =
      ReadGain(summary, "scenario.adversaries.gain", N, adversary_weight, summary_path);
  if (!(k_p > 0.0 && k_s > 0.0)) {  // the writer writes validated gains
    throw RunDirError(summary_path.string() + ": scenario.agents.gain and " +
                      "scenario.adversaries.gain must be > 0");
  }
  std::vector<double> sigma = ReadSigma(summary, N, summary_path);
  GameParameters params{
      .domain = std::move(domain), .k_p = k_p, .k_s = k_s, .sigma = std::move(sigma)};
  params.agent_gain_weight = std::move(agent_weight);
  params.adversary_gain_weight = std::move(adversary_weight);
  params.agent_max_speed = OptionalSpeedAt(summary, "scenario.agents.max_speed", summary_path);
  params.adversary_max_speed =
      OptionalSpeedAt(summary, "scenario.adversaries.max_speed", summary_path);
  params.importance = ReadImportance(summary, summary_path);
  params.covariance = ReadCovariance(summary, N, summary_path);
  if (const json* agents = FindKey(summary, "final.agents");
      agents && agents->is_array() && static_cast<int>(agents->size()) != M) {
    throw RunDirError(summary_path.string() + ": final.agents has " +
                      std::to_string(agents->size()) + " entries but trajectory.csv has " +
                      std::to_string(M) + " agents");
  }
  // path.csv is optional (a run without a drawn path, or written by hand).
  Trajectory path;
  if (fs::exists(run_dir / kPathFile)) {
    path = ReadTrajectory(run_dir / kPathFile, /*path=*/true);
    if (!path.states.empty() && (path.states.front().M() != M || path.states.front().N() != N)) {
      throw RunDirError((run_dir / kPathFile).string() + ": has " +
                        std::to_string(path.states.front().M()) + " agents and " +
                        std::to_string(path.states.front().N()) +
                        " adversaries but trajectory.csv has " + std::to_string(M) + " and " +
                        std::to_string(N) + "; remove the stale path.csv");
    }
  }
  return RunData{.run_dir = run_dir,
                 .status = StringAt(summary, "status"),
                 .reason = StringAt(summary, "reason"),
                 .params = std::move(params),
                 .t = std::move(trajectory.t),
                 .H = std::move(trajectory.H),
                 .lyapunov_ratio = std::move(trajectory.lyapunov_ratio),
                 .states = std::move(trajectory.states),
                 .path_t = std::move(path.t),
                 .path_states = std::move(path.states),
                 .rtol = OptionalNumberAt(summary, "scenario.simulation.rtol"),
                 .atol = OptionalNumberAt(summary, "scenario.simulation.atol")};
}

GameState LoadTrajectoryState(const fs::path& csv_path, std::optional<double> at) {
  const Trajectory trajectory = ReadTrajectory(csv_path);
  if (!at) return trajectory.states.back();
  const double t = *at;
  // Rows are written with shortest round-trip times, so the time of a row
  // typed back matches it exactly; the slack only absorbs a time typed with
  // fewer digits (0.1 for 0.1000000000000000055).
  const double slack = kTrajectoryTimeSlack * std::max(1.0, std::abs(t));
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < trajectory.t.size(); ++k) {
    if (std::abs(trajectory.t[k] - t) <= slack) return trajectory.states[k];
    if (std::abs(trajectory.t[k] - t) < std::abs(trajectory.t[nearest] - t)) nearest = k;
  }
  throw RunDirError(csv_path.string() + ": no row at t = " + FormatShortest(t) +
                    " (rows from t = " + FormatShortest(trajectory.t.front()) + " to " +
                    FormatShortest(trajectory.t.back()) + "; the nearest is t = " +
                    FormatShortest(trajectory.t[nearest]) + "); give --at the time of a row");
}

TrajectoryRows LoadTrajectoryRows(const fs::path& csv_path) {
  // The header's second field decides the format; ReadTrajectory checks it.
  std::ifstream csv(csv_path);
  std::string line;
  std::vector<std::string> header;
  const bool is_path = std::getline(csv, line) && internal::ParseCsvRecord(line, header) &&
                       header.size() > 1 && header[1] != "H";
  Trajectory rows = ReadTrajectory(csv_path, is_path);
  if (rows.t.empty()) throw RunDirError(csv_path.string() + ": no data rows");
  return TrajectoryRows{.t = std::move(rows.t), .states = std::move(rows.states)};
}

RunData MakeRunData(const Scenario& scenario, const SimulationResult& result) {
  RunData run{.run_dir = {},
              .status = ToString(result.status),
              .reason = result.reason,
              .params = scenario.params,
              .t = {},
              .H = {},
              .lyapunov_ratio = {},
              .states = {},
              .path_t = {},
              .path_states = {},
              .rtol = scenario.simulation.rtol,
              .atol = scenario.simulation.atol};
  for (const TrajectorySample& sample : result.samples) {
    run.t.push_back(sample.t);
    run.H.push_back(sample.H);
    run.lyapunov_ratio.push_back(sample.lyapunov_ratio);
    run.states.push_back(
        GameState::Unflatten(sample.x, scenario.initial.M(), scenario.initial.N()));
  }
  for (const TrajectorySample& point : result.path) {
    run.path_t.push_back(point.t);
    run.path_states.push_back(
        GameState::Unflatten(point.x, scenario.initial.M(), scenario.initial.N()));
  }
  return run;
}

}  // namespace covgame
