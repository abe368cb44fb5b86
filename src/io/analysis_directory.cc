// The analysis directory: writer and reader of analysis.json and loci.csv,
// and the reader of a Newton start state (covgame/io/analysis_directory.h).
#include "covgame/io/analysis_directory.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "covgame/io/atomic_write.h"
#include "internal/csv.h"
#include "internal/number_format.h"
#include "run_directory_json.h"

namespace covgame {
namespace fs = std::filesystem;
using internal::FormatShortest;
using nlohmann::json;

namespace {

constexpr const char* kLociHeader = "gamma,index,re,im";

// ---- writing ----

json VectorJson(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(v[k]);
  return out;
}

json ComplexJson(const Eigen::VectorXcd& v) {
  json out = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back({v[k].real(), v[k].imag()});
  return out;
}

// `params` null: the equilibrium without covariances (AnalysisJson(result)).
json AnalysisToJson(const GameParameters* params, const AnalysisResult& result) {
  const bool converged = result.newton.status == NewtonStatus::kConverged;
  json out;
  out["start"] = result.start_description;
  out["newton_status"] = ToString(result.newton.status);
  out["newton_reason"] = result.newton.reason;
  out["equilibrium"] = nullptr;
  if (converged) {
    out["equilibrium"] =
        params != nullptr ? internal::EvalToJson(*params, result.newton.state, *result.evaluation)
                          : internal::EvalToJson(result.newton.state, *result.evaluation);
  }
  out["residual"] = internal::JsonNumber(result.newton.residual);
  out["newton_iterations"] = result.newton.iterations;
  out["residual_history"] = json::array();
  for (double r : result.newton.residual_history) {
    out["residual_history"].push_back(internal::JsonNumber(r));
  }
  if (!converged) {
    out["hessian"] = nullptr;
    out["nash"] = nullptr;
    out["stability"] = nullptr;
    out["bifurcations"] = nullptr;
    out["loci"] = nullptr;
    return out;
  }
  out["hessian"] = {{"pp_eigenvalues", VectorJson(result.nash->pp_eigenvalues)},
                    {"ss_eigenvalues", VectorJson(result.nash->ss_eigenvalues)},
                    {"pp_tolerance", result.nash->pp_tolerance},
                    {"ss_tolerance", result.nash->ss_tolerance}};
  out["nash"] = ToString(result.nash->nash);
  out["stability"] = {{"gamma", result.gamma},
                      {"eigenvalues", ComplexJson(result.eigenvalues)},
                      {"stable", result.stable}};
  out["bifurcations"] = json::array();
  for (const Bifurcation& b : result.scan.bifurcations) {
    out["bifurcations"].push_back({{"type", b.type},
                                   {"gamma", b.gamma},
                                   {"omega", b.omega},
                                   {"real_part", b.real_part},
                                   {"unstable_below", b.unstable_below},
                                   {"unstable_above", b.unstable_above},
                                   {"direction", b.direction}});
  }
  out["gamma_range"] = {result.scan.loci.front().gamma, result.scan.loci.back().gamma};
  out["loci"] = kLociFileName;
  return out;
}

// ---- reading ----

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunDirError(path.string() + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Eigen::VectorXd JsonVector(const json& node, const fs::path& file, const char* what) {
  if (!node.is_array()) throw RunDirError(file.string() + ": " + what + " is not an array");
  Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
  for (size_t k = 0; k < node.size(); ++k) {
    if (!node[k].is_number())
      throw RunDirError(file.string() + ": " + what + " holds a non-number");
    v[static_cast<Eigen::Index>(k)] = node[k].get<double>();
  }
  return v;
}

// One loci.csv field as a number (strtod: the shortest round-trip spelling,
// "inf", "nan"); nullopt when it is not one.
std::optional<double> ParseNumber(const std::string& field) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (field.empty() || end == begin || *end != '\0') return std::nullopt;
  return value;
}

std::vector<EigenvalueLociPoint> ParseLociCsv(const fs::path& file) {
  std::istringstream lines(ReadFile(file));
  std::string line;
  std::vector<std::string> fields;
  if (!std::getline(lines, line) || !internal::ParseCsvRecord(line, fields) ||
      internal::CsvRecord(fields) != kLociHeader) {
    throw RunDirError(file.string() + ": expected the header gamma,index,re,im");
  }
  std::vector<EigenvalueLociPoint> loci;
  std::vector<std::complex<double>> current;
  double current_gamma = std::nan("");
  auto flush = [&] {
    if (current.empty()) return;
    EigenvalueLociPoint point;
    point.gamma = current_gamma;
    point.eigenvalues =
        Eigen::Map<Eigen::VectorXcd>(current.data(), static_cast<Eigen::Index>(current.size()));
    if (!loci.empty() && loci.front().eigenvalues.size() != point.eigenvalues.size()) {
      throw RunDirError(file.string() + ": gamma " + FormatShortest(point.gamma) + " has " +
                        std::to_string(point.eigenvalues.size()) +
                        " eigenvalues, the first gamma has " +
                        std::to_string(loci.front().eigenvalues.size()));
    }
    loci.push_back(point);
    current.clear();
  };
  int line_number = 1;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::optional<double> gamma, index, re, im;
    if (internal::ParseCsvRecord(line, fields) && fields.size() == 4) {
      gamma = ParseNumber(fields[0]);
      index = ParseNumber(fields[1]);
      re = ParseNumber(fields[2]);
      im = ParseNumber(fields[3]);
    }
    if (!gamma || !index || !re || !im || *index != std::floor(*index)) {
      throw RunDirError(file.string() + ":" + std::to_string(line_number) +
                        ": expected gamma,index,re,im numbers");
    }
    if (*gamma != current_gamma) {
      flush();
      current_gamma = *gamma;
    }
    current.emplace_back(*re, *im);
  }
  flush();
  if (loci.empty()) throw RunDirError(file.string() + ": no eigenvalue rows");
  return loci;
}

// A list of points: [[x, y], ...] or [{"position": [x, y]}, ...].
Points ReadPoints(const json& array, const std::string& where) {
  if (!array.is_array()) throw RunDirError(where + ": expected an array of [x, y] pairs");
  Points points;
  for (const json& item : array) {
    const json& xy = item.is_object() && item.contains("position") ? item["position"] : item;
    if (!xy.is_array() || xy.size() != 2 || !xy[0].is_number() || !xy[1].is_number()) {
      throw RunDirError(where + ": expected [x, y] numbers (or {\"position\": [x, y]})");
    }
    points.emplace_back(xy[0].get<double>(), xy[1].get<double>());
  }
  return points;
}

// [[a, b], [b, c]] as text, for messages.
std::string MatrixText(const Eigen::Matrix2d& m) {
  return "[[" + FormatShortest(m(0, 0)) + ", " + FormatShortest(m(0, 1)) + "], [" +
         FormatShortest(m(1, 0)) + ", " + FormatShortest(m(1, 1)) + "]]";
}

// The adversaries' entries of a state object: `entries` is its list of
// adversaries (the EvalJson "adversaries", or {"p", "s"}'s "s") and `key`
// that list's name in the file, for the messages. Every entry that lists a
// "covariance" must list the scenario's Sigma_j (LoadStartState(path,
// params, at), analysis_directory.h).
void CheckStateCovariances(const json& entries,
                           const GameParameters& params,
                           const std::string& path,
                           const std::string& key) {
  const std::size_t N = params.sigma.size();
  if (!entries.is_array() || entries.size() != N) return;  // sizes: the caller's check
  if (!params.covariance.empty() && params.covariance.size() != N) return;
  for (std::size_t j = 0; j < N; ++j) {
    const json& entry = entries[j];
    if (!entry.is_object() || !entry.contains("covariance")) continue;
    const std::string where = key + "[" + std::to_string(j) + "].covariance";
    const json& rows = entry["covariance"];
    Eigen::Matrix2d given;
    bool well_formed = rows.is_array() && rows.size() == 2;
    for (int r = 0; well_formed && r < 2; ++r) {
      const json& row = rows[r];
      well_formed = row.is_array() && row.size() == 2 && row[0].is_number() && row[1].is_number();
      if (well_formed) given.row(r) << row[0].get<double>(), row[1].get<double>();
    }
    if (!well_formed) {
      throw RunDirError(path + ": " + where + " must be a matrix [[a, b], [b, c]] of numbers");
    }
    const Eigen::Matrix2d expected =
        params.covariance.empty()
            ? Eigen::Matrix2d(params.sigma[j] * params.sigma[j] * Eigen::Matrix2d::Identity())
            : params.covariance[j];
    const double scale = expected.cwiseAbs().maxCoeff();
    if (!((given - expected).cwiseAbs().maxCoeff() <= kStateCovarianceSlack * scale)) {
      throw RunDirError(path + ": " + where + " " + MatrixText(given) +
                        " is not the scenario's covariance of adversary " + std::to_string(j + 1) +
                        ", " + MatrixText(expected) +
                        ": the state is from another game; give the scenario that covariance, "
                        "or start from a state without covariances ({\"p\": ..., \"s\": ...} "
                        "or a trajectory.csv row)");
    }
  }
}

// The state of a JSON document as LoadStartState reads it; with `params`,
// its covariances checked (CheckStateCovariances).
GameState StateOfDocument(const json& document,
                          const std::string& path,
                          const GameParameters* params) {
  if (document.is_object() && document.contains("p") && document.contains("s")) {
    GameState state{ReadPoints(document["p"], path + ": p"),
                    ReadPoints(document["s"], path + ": s")};
    if (params != nullptr) CheckStateCovariances(document["s"], *params, path, "s");
    return state;
  }
  const json* eval = &document;
  std::string key = "adversaries";
  if (document.is_object() && document.contains("final")) {
    eval = &document["final"];
    key = "final.adversaries";
  }
  if (document.is_object() && document.contains("equilibrium")) {
    eval = &document["equilibrium"];
    key = "equilibrium.adversaries";
  }
  if (eval->is_object() && eval->contains("agents") && eval->contains("adversaries")) {
    GameState state{ReadPoints((*eval)["agents"], path + ": agents"),
                    ReadPoints((*eval)["adversaries"], path + ": adversaries")};
    if (params != nullptr) CheckStateCovariances((*eval)["adversaries"], *params, path, key);
    return state;
  }
  throw RunDirError(path +
                    ": expected {\"p\": [...], \"s\": [...]}, a simulate summary.json with a "
                    "non-null \"final\", an analysis.json or a trajectory.csv");
}

// LoadStartState with or without the game's parameters.
GameState LoadStartStateChecked(const std::string& path,
                                std::optional<double> at,
                                const GameParameters* params) {
  const bool csv = path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
  if (csv) return LoadTrajectoryState(path, at);
  if (at) {
    throw RunDirError(path + ": --at selects a row of a trajectory.csv; this is not a .csv file");
  }
  std::ifstream in(path);
  if (!in) throw RunDirError(path + ": cannot open the file");
  json document;
  try {
    in >> document;
  } catch (const json::exception& error) {
    throw RunDirError(path + ": not valid JSON (" + error.what() + ")");
  }
  return StateOfDocument(document, path, params);
}

}  // namespace

// ---- writing ----

std::string AnalysisJson(const AnalysisResult& result) {
  return AnalysisToJson(nullptr, result).dump(2);
}

std::string AnalysisJson(const GameParameters& params, const AnalysisResult& result) {
  return AnalysisToJson(&params, result).dump(2);
}

std::string EigenvalueLociCsv(const std::vector<EigenvalueLociPoint>& loci) {
  std::string csv = std::string(kLociHeader) + "\n";
  for (const EigenvalueLociPoint& point : loci) {
    const std::string gamma = FormatShortest(point.gamma);
    for (Eigen::Index k = 0; k < point.eigenvalues.size(); ++k) {
      csv += gamma + ',' + std::to_string(k) + ',' + FormatShortest(point.eigenvalues[k].real()) +
             ',' + FormatShortest(point.eigenvalues[k].imag()) + '\n';
    }
  }
  return csv;
}

std::string DelayLociCsv(const DelayScan& scan) {
  std::string csv = "tau,root,re,im\n";
  char line[160];
  for (const DelayLocus& locus : scan.loci) {
    for (std::size_t k = 0; k < locus.roots.size(); ++k) {
      std::snprintf(line,
                    sizeof(line),
                    "%.17g,%zu,%.17g,%.17g\n",
                    locus.tau,
                    k,
                    locus.roots[k].lambda.real(),
                    locus.roots[k].lambda.imag());
      csv += line;
    }
  }
  return csv;
}

std::string DelayBoundaryCsv(const DelayBoundary& boundary) {
  std::string csv = "gamma,critical_tau,omega,branch\n";
  char line[200];
  for (std::size_t k = 0; k < boundary.boundary.size(); ++k) {
    const DelayBranchPoint& point = boundary.boundary[k];
    std::snprintf(line,
                  sizeof(line),
                  "%.17g,%.17g,%.17g,%d\n",
                  point.gamma,
                  point.tau,
                  point.omega,
                  boundary.boundary_branch[k]);
    csv += line;
  }
  return csv;
}

std::string DelayChartCsv(const std::vector<DelayChartColumn>& chart) {
  std::string csv = "gamma,re_without_delay,critical_tau,omega\n";
  char line[200];
  for (const DelayChartColumn& column : chart) {
    if (column.critical) {
      std::snprintf(line,
                    sizeof(line),
                    "%.17g,%.17g,%.17g,%.17g\n",
                    column.gamma,
                    column.re_without_delay,
                    column.critical->tau,
                    column.critical->omega);
    } else {
      // Unstable without delay (critical delay 0) or stable over the range.
      std::snprintf(line,
                    sizeof(line),
                    "%.17g,%.17g,%s,\n",
                    column.gamma,
                    column.re_without_delay,
                    column.re_without_delay < 0.0 ? "inf" : "0");
    }
    csv += line;
  }
  return csv;
}

void WriteAnalysisOutputs(const std::string& directory,
                          const Scenario& scenario,
                          const AnalysisResult& result) {
  const GameParameters& params = scenario.params;
  json analysis = AnalysisToJson(&params, result);
  if (!params.agent_gain_weight.empty() || !params.adversary_gain_weight.empty()) {
    json agents = json::array();
    for (int i = 0; i < scenario.initial.M(); ++i) agents.push_back(params.AgentGain(i));
    json adversaries = json::array();
    for (int j = 0; j < scenario.initial.N(); ++j) adversaries.push_back(params.AdversaryGain(j));
    analysis["gains"] = {{"agents", std::move(agents)},
                         {"adversaries", std::move(adversaries)},
                         {"note", kGammaScalesAgentGainsNote}};
  }
  if (params.HasSpeedLimit()) {
    analysis["speed_limit"] = {{"agents", internal::JsonNumber(params.agent_max_speed)},
                               {"adversaries", internal::JsonNumber(params.adversary_max_speed)},
                               {"note", kSpeedLimitInactiveNote}};
  }
  std::vector<std::pair<std::string, std::string>> files = {
      {kAnalysisFileName, analysis.dump(2) + "\n"}};
  if (result.newton.status == NewtonStatus::kConverged) {
    files.emplace_back(kLociFileName, EigenvalueLociCsv(result.scan.loci));
  }
  WriteFilesAtomically(directory, files);
  if (result.simulation.has_value() && !result.simulation->samples.empty()) {
    const std::optional<GameEvaluation> final_evaluation =
        FinalEvaluation(scenario.params, *result.simulation);
    WriteSimulationOutputs(
        directory, scenario, *result.simulation, final_evaluation ? &*final_evaluation : nullptr);
  }
}

// ---- reading ----

bool IsAnalysisDir(const fs::path& dir) {
  std::error_code error;
  return fs::is_regular_file(dir / kAnalysisFileName, error) &&
         fs::is_regular_file(dir / kLociFileName, error);
}

// A count of eigenvalues as the writer writes it: a non-negative integer.
// (get<int>() of a float converts it, which is undefined behaviour for a
// value beyond int's range.)
int EigenvalueCount(const json& value, const fs::path& file, const std::string& key) {
  if (!value.is_number_unsigned() ||
      value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    throw RunDirError(file.string() + ": bifurcations: " + key +
                      " must be a non-negative integer count of eigenvalues");
  }
  return static_cast<int>(value.get<std::uint64_t>());
}

AnalysisData LoadAnalysisDir(const fs::path& dir) {
  AnalysisData data;
  data.dir = dir;
  RecoverInterruptedWrites(dir.string());  // read a set written together
  const fs::path file = dir / kAnalysisFileName;
  json root;
  try {
    root = json::parse(ReadFile(file));
  } catch (const json::exception& error) {
    throw RunDirError(file.string() + ": not valid JSON (" + error.what() + ")");
  }
  if (!root.is_object() || !root.contains("hessian") || root["hessian"].is_null()) {
    throw RunDirError(file.string() +
                      ": no equilibrium (newton did not converge); nothing to plot");
  }
  try {
    data.nash = root.at("nash").get<std::string>();
    data.gamma = root.at("stability").at("gamma").get<double>();
    data.pp_eigenvalues =
        JsonVector(root["hessian"].at("pp_eigenvalues"), file, "hessian.pp_eigenvalues");
    data.ss_eigenvalues =
        JsonVector(root["hessian"].at("ss_eigenvalues"), file, "hessian.ss_eigenvalues");
    for (const json& b : root.at("bifurcations")) {
      Bifurcation bifurcation;
      bifurcation.type = b.at("type").get<std::string>();
      bifurcation.gamma = b.at("gamma").get<double>();
      bifurcation.omega = b.at("omega").get<double>();
      bifurcation.real_part = b.at("real_part").get<double>();
      bifurcation.unstable_below = EigenvalueCount(b.at("unstable_below"), file, "unstable_below");
      bifurcation.unstable_above = EigenvalueCount(b.at("unstable_above"), file, "unstable_above");
      bifurcation.direction = b.at("direction").get<std::string>();
      data.bifurcations.push_back(bifurcation);
    }
  } catch (const json::exception& error) {
    throw RunDirError(file.string() + ": missing or malformed field (" + error.what() + ")");
  }
  data.loci = ParseLociCsv(dir / kLociFileName);
  return data;
}

GameState LoadStartState(const std::string& path, std::optional<double> at) {
  return LoadStartStateChecked(path, at, nullptr);
}

GameState LoadStartState(const std::string& path,
                         const GameParameters& params,
                         std::optional<double> at) {
  return LoadStartStateChecked(path, at, &params);
}

}  // namespace covgame
