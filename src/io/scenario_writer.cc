// Scenario -> TOML text (covgame/io/scenario_writer.h).
#include "covgame/io/scenario_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace covgame {
namespace {

// The shortest decimal that strtod reads back to the same double: the fewest
// significant digits N (1..17; 17 always round-trip for IEEE 754 binary64)
// for which "%.{N-1}e" round-trips, written in fixed notation when the
// decimal exponent is in [-5, 16) ("150.0", "0.1", "33.123456789012345")
// and in exponent notation otherwise ("1e-08"). A result without '.' or 'e'
// gets ".0" so that TOML reads a float.
std::string TomlNumber(double value, const char* what) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string("ScenarioToToml: ") + what +
                                " is not finite; a scenario holds finite numbers only");
  }
  char buffer[48];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*e", digits - 1, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  const char* exponent_text = std::strchr(buffer, 'e');
  const int exponent = exponent_text != nullptr ? std::atoi(exponent_text + 1) : 0;
  if (exponent >= -5 && exponent < 16) {
    // Rounding to `digits` significant digits is rounding to this many
    // decimals at this exponent, so the digits are the same.
    const int decimals = std::max(0, digits - 1 - exponent);
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  }
  std::string text(buffer);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string PointList(const Points& points, const char* what) {
  std::string out = "[";
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k > 0) out += ", ";
    out += '[';
    out += TomlNumber(points[k].x(), what);
    out += ", ";
    out += TomlNumber(points[k].y(), what);
    out += ']';
  }
  return out + "]";
}

std::string CommentLines(const std::string& comment) {
  std::string out;
  std::size_t begin = 0;
  while (begin <= comment.size()) {
    std::size_t end = comment.find_first_of("\r\n", begin);
    if (end == std::string::npos) end = comment.size();
    out += "# " + comment.substr(begin, end - begin) + "\n";
    begin = end + 1;
    if (end < comment.size() && comment[end] == '\r' && begin < comment.size() &&
        comment[begin] == '\n') {
      ++begin;
    }
  }
  return out;
}

// A list [a, b, ...] of numbers.
std::string NumberList(const std::vector<double>& values, const std::string& what) {
  std::string text = "[";
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) text += ", ";
    text += TomlNumber(values[k], what.c_str());
  }
  return text + "]";
}

// A team's gain: the common factor k, or, with per-member weights, the list
// of gains k w_i. The reader stores a list as k = 1 and weights equal to the
// gains, so the gains k w_i (GameParameters::AgentGain) read back bit for
// bit.
std::string GainText(double k,
                     const std::vector<double>& weights,
                     int count,
                     const std::string& team) {
  if (weights.empty()) return TomlNumber(k, (team + ".gain").c_str());
  if (static_cast<int>(weights.size()) != count) {
    throw std::invalid_argument("ScenarioToToml: " + std::to_string(weights.size()) + " " + team +
                                " gain weights for " + std::to_string(count) + " " + team);
  }
  std::vector<double> gains;
  for (double w : weights) gains.push_back(k * w);
  return NumberList(gains, team + ".gain");
}

}  // namespace

std::string ScenarioToToml(const GameParameters& params,
                           const GameState& state,
                           const SimulationOptions& simulation,
                           const std::string& comment) {
  if (state.M() == 0 || state.N() == 0) {
    throw std::invalid_argument(
        "ScenarioToToml: a scenario needs at least one agent and one adversary, got M = " +
        std::to_string(state.M()) + ", N = " + std::to_string(state.N()));
  }
  if (params.covariance.empty() && static_cast<int>(params.sigma.size()) != state.N()) {
    throw std::invalid_argument("ScenarioToToml: " + std::to_string(params.sigma.size()) +
                                " sigma values for " + std::to_string(state.N()) +
                                " adversaries; give one per adversary");
  }
  if (params.domain.size() < 3) {
    throw std::invalid_argument("ScenarioToToml: the domain has fewer than 3 vertices");
  }
  bool common_sigma = !params.sigma.empty();
  for (double sigma : params.sigma) common_sigma = common_sigma && sigma == params.sigma.front();
  std::string sigma_text;
  if (common_sigma) {
    sigma_text = TomlNumber(params.sigma.front(), "sigma");
  } else {
    sigma_text = "[";
    for (std::size_t j = 0; j < params.sigma.size(); ++j) {
      if (j > 0) sigma_text += ", ";
      sigma_text += TomlNumber(params.sigma[j], "sigma");
    }
    sigma_text += "]";
  }

  std::string out;
  if (!comment.empty()) out += CommentLines(comment) + "\n";
  out += "[domain]\n";
  out += "vertices = " + PointList(params.domain.vertices(), "a domain vertex") + "\n\n";
  out += "[agents]\n";
  out += "positions = " + PointList(state.p, "an agent position") + "\n";
  out += "gain = " + GainText(params.k_p, params.agent_gain_weight, state.M(), "agents") + "\n";
  if (std::isfinite(params.agent_max_speed)) {
    out += "max_speed = " + TomlNumber(params.agent_max_speed, "agents.max_speed") + "\n";
  }
  if (simulation.tau_p != 0.0) {
    out += "delay = " + TomlNumber(simulation.tau_p, "agents.delay") + "\n";
  }
  out += "\n[adversaries]\n";
  out += "positions = " + PointList(state.s, "an adversary position") + "\n";
  out += "gain = " + GainText(params.k_s, params.adversary_gain_weight, state.N(), "adversaries") +
         "\n";
  if (std::isfinite(params.adversary_max_speed)) {
    out += "max_speed = " + TomlNumber(params.adversary_max_speed, "adversaries.max_speed") + "\n";
  }
  if (simulation.tau_s != 0.0) {
    out += "delay = " + TomlNumber(simulation.tau_s, "adversaries.delay") + "\n";
  }
  if (params.covariance.empty()) {
    out += "sigma = " + sigma_text + "\n\n";
  } else {
    // The full covariances replace sigma (which then holds only a display
    // scale, GameParameters::covariance).
    std::string matrices = "[";
    for (std::size_t j = 0; j < params.covariance.size(); ++j) {
      const Eigen::Matrix2d& m = params.covariance[j];
      matrices += std::string(j > 0 ? ", " : "") + "[[" +
                  TomlNumber(m(0, 0), "adversaries.covariance") + ", " +
                  TomlNumber(m(0, 1), "adversaries.covariance") + "], [" +
                  TomlNumber(m(1, 0), "adversaries.covariance") + ", " +
                  TomlNumber(m(1, 1), "adversaries.covariance") + "]]";
    }
    out += "covariance = " + matrices + "]\n\n";
  }
  const ImportanceDensity& importance = params.importance;
  if (!importance.empty()) {
    out += "[importance]\n";
    if (importance.uniform != 0.0) {
      out += "uniform = " + TomlNumber(importance.uniform, "importance.uniform") + "\n";
    }
    if (!importance.centers.empty()) {
      out += "positions = " + PointList(importance.centers, "an importance centre") + "\n";
      out += "weights = " + NumberList(importance.weights, "importance.weights") + "\n";
      out += "sigma = " + NumberList(importance.sigma, "importance.sigma") + "\n";
    }
    out += "\n";
  }
  out += "[simulation]\n";
  out += "t_end = " + TomlNumber(simulation.t_end, "t_end") + "\n";
  out += "output_dt = " + TomlNumber(simulation.output_dt, "output_dt") + "\n";
  out += "rtol = " + TomlNumber(simulation.rtol, "rtol") + "\n";
  out += "atol = " + TomlNumber(simulation.atol, "atol") + "\n";
  out += "converge_tol = " + TomlNumber(simulation.convergence_tol, "converge_tol") + "\n";
  // 0 (no path: SimulationOptions' default) is left out, so a scenario
  // read back draws the default path, which only adds path.csv to a run.
  if (simulation.path_tolerance > 0.0) {
    out += "path_tolerance = " + TomlNumber(simulation.path_tolerance, "path_tolerance") + "\n";
  }
  return out;
}

std::string ScenarioToToml(const Scenario& scenario, const std::string& comment) {
  return ScenarioToToml(scenario.params, scenario.initial, scenario.simulation, comment);
}

}  // namespace covgame
