// Output writers: JSON, CSV and atomic multi-file writes.
#include "covgame/io/run_directory.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace covgame {
namespace {

namespace fs = std::filesystem;

// JSON has no inf/NaN: a non-finite number is written as null (io.h).
nlohmann::json Number(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

nlohmann::json Point(const Vec2& q) {
  return nlohmann::json::array({Number(q.x()), Number(q.y())});
}

nlohmann::json PointList(const Points& points) {
  nlohmann::json list = nlohmann::json::array();
  for (const Vec2& q : points) list.push_back(Point(q));
  return list;
}

void RequireSize(std::size_t actual, std::size_t expected, const char* what) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("EvalToJson: ") + what + " has " +
                                std::to_string(actual) + " entries, expected " +
                                std::to_string(expected));
  }
}

std::string FormatFull(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::string SystemReason(const std::error_code& error) { return error.message(); }

// Writes `contents` to `path`; returns false and sets `reason` on failure.
bool WriteWholeFile(const fs::path& path, const std::string& contents, std::string& reason) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    reason = std::strerror(errno);
    return false;
  }
  const bool wrote = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  const int write_errno = errno;
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!wrote || !flushed || !closed) {
    reason = std::strerror(!wrote ? write_errno : !flushed ? flush_errno : errno);
    return false;
  }
  return true;
}

}  // namespace

nlohmann::json EvalToJson(const GameState& state, const GameEvaluation& evaluation) {
  const std::size_t M = state.p.size();
  const std::size_t N = state.s.size();
  RequireSize(evaluation.mass_p.size(), M, "mass_p");
  RequireSize(evaluation.centroid_p.size(), M, "centroid_p");
  RequireSize(evaluation.velocity_p.size(), M, "velocity_p");
  RequireSize(evaluation.weighted_mass_s.size(), N, "weighted_mass_s");
  RequireSize(evaluation.centroid_s.size(), N, "centroid_s");
  RequireSize(evaluation.velocity_s.size(), N, "velocity_s");

  nlohmann::json agents = nlohmann::json::array();
  for (std::size_t i = 0; i < M; ++i) {
    agents.push_back({{"position", Point(state.p[i])},
                      {"mass", Number(evaluation.mass_p[i])},
                      {"centroid", Point(evaluation.centroid_p[i])},
                      {"velocity", Point(evaluation.velocity_p[i])}});
  }
  nlohmann::json adversaries = nlohmann::json::array();
  for (std::size_t j = 0; j < N; ++j) {
    adversaries.push_back({{"position", Point(state.s[j])},
                           {"centroid", Point(evaluation.centroid_s[j])},
                           {"weighted_mass", Number(evaluation.weighted_mass_s[j])},
                           {"velocity", Point(evaluation.velocity_s[j])}});
  }
  return {{"H", Number(evaluation.H)},
          {"lyapunov_ratio", Number(evaluation.lyapunov_ratio)},
          {"agents", std::move(agents)},
          {"adversaries", std::move(adversaries)}};
}

nlohmann::json ScenarioToJson(const Scenario& scenario) {
  const GameParameters& params = scenario.params;
  const SimulationOptions& sim = scenario.simulation;
  nlohmann::json sigma = nlohmann::json::array();
  for (double value : params.sigma) sigma.push_back(Number(value));
  return {{"source", scenario.source},
          {"domain", {{"vertices", PointList(params.domain.vertices())}}},
          {"agents", {{"positions", PointList(scenario.initial.p)}, {"gain", Number(params.k_p)}}},
          {"adversaries",
           {{"positions", PointList(scenario.initial.s)},
            {"gain", Number(params.k_s)},
            {"sigma", std::move(sigma)}}},
          {"simulation",
           {{"t_end", Number(sim.t_end)},
            {"output_dt", Number(sim.output_dt)},
            {"rtol", Number(sim.rtol)},
            {"atol", Number(sim.atol)},
            {"converge_tol", Number(sim.convergence_tol)}}}};
}

std::string TrajectoryCsv(const std::vector<TrajectorySample>& samples, int M, int N) {
  std::string csv = "t,H,lyapunov_ratio";
  for (int i = 1; i <= M; ++i) {
    csv += ",p" + std::to_string(i) + "x,p" + std::to_string(i) + "y";
  }
  for (int j = 1; j <= N; ++j) {
    csv += ",s" + std::to_string(j) + "x,s" + std::to_string(j) + "y";
  }
  csv += '\n';
  const Eigen::Index state_size = 2 * (M + N);
  for (const TrajectorySample& sample : samples) {
    if (sample.x.size() != state_size) {
      throw std::invalid_argument("TrajectoryCsv: sample at t = " + FormatFull(sample.t) + " has " +
                                  std::to_string(sample.x.size()) + " state entries, expected " +
                                  std::to_string(state_size));
    }
    csv += FormatFull(sample.t);
    csv += ',' + FormatFull(sample.H);
    csv += ',' + FormatFull(sample.lyapunov_ratio);
    for (Eigen::Index k = 0; k < state_size; ++k) csv += ',' + FormatFull(sample.x[k]);
    csv += '\n';
  }
  return csv;
}

nlohmann::json CycleToJson(const DetectedCycle& orbit) {
  nlohmann::json amplitude = nlohmann::json::array();
  for (Eigen::Index k = 0; k < orbit.amplitude.size(); ++k) {
    amplitude.push_back(Number(orbit.amplitude[k]));
  }
  nlohmann::json section_point = nlohmann::json::array();
  for (Eigen::Index k = 0; k < orbit.section_point.size(); ++k) {
    section_point.push_back(Number(orbit.section_point[k]));
  }
  return {{"period", Number(orbit.period)},
          {"multiplicity", orbit.multiplicity},
          {"amplitude", amplitude},
          {"H_min", Number(orbit.H_min)},
          {"H_max", Number(orbit.H_max)},
          {"section_coordinate", orbit.coordinate},
          {"section_level", Number(orbit.level)},
          {"t_section", Number(orbit.t_section)},
          {"section_point", section_point},
          {"return_residual", Number(orbit.return_residual)},
          {"period_residual", Number(orbit.period_residual)},
          {"crossings", orbit.crossings}};
}

double LyapunovRatioMaxTail(const std::vector<TrajectorySample>& samples) {
  if (samples.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = samples.size();
  const std::size_t tail = (n + kLyapunovTailDivisor - 1) / kLyapunovTailDivisor;  // >= 1
  double sup = -std::numeric_limits<double>::infinity();
  for (std::size_t k = n - tail; k < n; ++k) sup = std::max(sup, samples[k].lyapunov_ratio);
  return sup;
}

nlohmann::json SummaryToJson(const Scenario& scenario,
                             const SimulationResult& result,
                             const GameEvaluation* final_evaluation) {
  return {{"status", ToString(result.status)},
          {"period", result.cycle ? Number(result.cycle->period) : nlohmann::json(nullptr)},
          {"cycle", result.cycle ? CycleToJson(*result.cycle) : nlohmann::json(nullptr)},
          {"reason", result.reason},
          {"t_final", Number(result.t_final)},
          {"field_evaluations", result.field_evaluations},
          {"steps_accepted", result.steps_accepted},
          {"samples", result.samples.size()},
          {"lyapunov_ratio_max_tail",
           result.samples.empty() ? nlohmann::json(nullptr)
                                  : Number(LyapunovRatioMaxTail(result.samples))},
          {"final",
           final_evaluation != nullptr ? EvalToJson(result.final_state, *final_evaluation)
                                       : nlohmann::json(nullptr)},
          {"scenario", ScenarioToJson(scenario)}};
}

void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files) {
  const fs::path dir(directory.empty() ? "." : directory);
  for (const auto& [name, contents] : files) {
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      throw std::invalid_argument("WriteFilesAtomically: '" + name + "' is not a plain file name");
    }
  }

  // Create the directory, remembering the first ancestor we created so a
  // failure can remove what this call made.
  std::error_code error;
  fs::path first_created;
  {
    fs::path missing = fs::absolute(dir, error);
    if (error) throw OutputError(directory + ": cannot resolve path: " + SystemReason(error));
    while (!missing.empty() && !fs::exists(missing, error)) {
      first_created = missing;
      missing = missing.parent_path();
    }
  }
  fs::create_directories(dir, error);
  if (error) {
    throw OutputError(directory + ": cannot create directory: " + SystemReason(error));
  }
  if (!fs::is_directory(dir, error)) {
    throw OutputError(directory + ": is not a directory");
  }

  std::vector<fs::path> temporaries;
  std::vector<fs::path> renamed;
  auto fail = [&](const std::string& message) {
    std::error_code ignored;
    for (const fs::path& path : temporaries) fs::remove(path, ignored);
    for (const fs::path& path : renamed) fs::remove(path, ignored);
    if (!first_created.empty()) {
      // Removes only empty directories, innermost first.
      for (fs::path path = fs::absolute(dir, ignored); !path.empty(); path = path.parent_path()) {
        if (!fs::remove(path, ignored)) break;  // not empty, or error: stop
        if (path == first_created) break;
      }
    }
    throw OutputError(message);
  };

  for (const auto& [name, contents] : files) {
    const fs::path temporary = dir / ("." + name + ".tmp");
    temporaries.push_back(temporary);
    std::string reason;
    if (!WriteWholeFile(temporary, contents, reason)) {
      fail((dir / name).string() + ": cannot write: " + reason);
    }
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    const fs::path target = dir / files[k].first;
    fs::rename(temporaries[k], target, error);
    if (error) fail(target.string() + ": cannot write: " + SystemReason(error));
    renamed.push_back(target);
  }
}

void WriteSimulationOutputs(const std::string& directory,
                            const Scenario& scenario,
                            const SimulationResult& result,
                            const GameEvaluation* final_evaluation) {
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  WriteFilesAtomically(
      directory,
      {{"trajectory.csv", TrajectoryCsv(result.samples, M, N)},
       {"summary.json", SummaryToJson(scenario, result, final_evaluation).dump(2) + "\n"}});
}

}  // namespace covgame
