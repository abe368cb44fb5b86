// The JSON objects of summary.json (run_directory_json.h).
#include "run_directory_json.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "covgame/io/run_directory.h"

namespace covgame::internal {
namespace {

using nlohmann::json;

json Point(const Vec2& q) { return json::array({JsonNumber(q.x()), JsonNumber(q.y())}); }

json PointList(const Points& points) {
  json list = json::array();
  for (const Vec2& q : points) list.push_back(Point(q));
  return list;
}

json VectorList(const Eigen::VectorXd& v) {
  json list = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) list.push_back(JsonNumber(v[k]));
  return list;
}

void RequireSize(std::size_t actual, std::size_t expected, const char* what) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("EvalToJson: ") + what + " has " +
                                std::to_string(actual) + " entries, expected " +
                                std::to_string(expected));
  }
}

}  // namespace

json JsonNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

json EvalToJson(const GameState& state, const GameEvaluation& evaluation) {
  const std::size_t M = state.p.size();
  const std::size_t N = state.s.size();
  RequireSize(evaluation.mass_p.size(), M, "mass_p");
  RequireSize(evaluation.centroid_p.size(), M, "centroid_p");
  RequireSize(evaluation.velocity_p.size(), M, "velocity_p");
  RequireSize(evaluation.weighted_mass_s.size(), N, "weighted_mass_s");
  RequireSize(evaluation.centroid_s.size(), N, "centroid_s");
  RequireSize(evaluation.velocity_s.size(), N, "velocity_s");

  json agents = json::array();
  for (std::size_t i = 0; i < M; ++i) {
    agents.push_back({{"position", Point(state.p[i])},
                      {"mass", JsonNumber(evaluation.mass_p[i])},
                      {"centroid", Point(evaluation.centroid_p[i])},
                      {"velocity", Point(evaluation.velocity_p[i])}});
  }
  json adversaries = json::array();
  for (std::size_t j = 0; j < N; ++j) {
    adversaries.push_back({{"position", Point(state.s[j])},
                           {"centroid", Point(evaluation.centroid_s[j])},
                           {"weighted_mass", JsonNumber(evaluation.weighted_mass_s[j])},
                           {"velocity", Point(evaluation.velocity_s[j])}});
  }
  return {{"H", JsonNumber(evaluation.H)},
          {"lyapunov_ratio", JsonNumber(evaluation.lyapunov_ratio)},
          {"agents", std::move(agents)},
          {"adversaries", std::move(adversaries)}};
}

json EvalToJson(const GameParameters& params,
                const GameState& state,
                const GameEvaluation& evaluation) {
  json out = EvalToJson(state, evaluation);
  if (params.covariance.empty()) return out;
  RequireSize(params.covariance.size(), state.s.size(), "covariance");
  json& adversaries = out["adversaries"];
  for (std::size_t j = 0; j < params.covariance.size(); ++j) {
    adversaries[j]["covariance"] = CovarianceToJson(params.covariance[j]);
  }
  return out;
}

json CovarianceToJson(const Eigen::Matrix2d& m) {
  return json::array({json::array({JsonNumber(m(0, 0)), JsonNumber(m(0, 1))}),
                      json::array({JsonNumber(m(1, 0)), JsonNumber(m(1, 1))})});
}

json ScenarioToJson(const Scenario& scenario) {
  const GameParameters& params = scenario.params;
  const SimulationOptions& sim = scenario.simulation;
  json sigma = json::array();
  for (double value : params.sigma) sigma.push_back(JsonNumber(value));
  json agents = {{"positions", PointList(scenario.initial.p)}, {"gain", JsonNumber(params.k_p)}};
  json adversaries = {{"positions", PointList(scenario.initial.s)},
                      {"gain", JsonNumber(params.k_s)},
                      {"sigma", std::move(sigma)}};
  // Per-member gains: the list of gains k_p w^p_i (k_s w^s_j), which the
  // scenario parser reads back as the same game (weights of the factor 1).
  if (!params.agent_gain_weight.empty()) {
    json gains = json::array();
    for (int i = 0; i < scenario.initial.M(); ++i) gains.push_back(params.AgentGain(i));
    agents["gain"] = std::move(gains);
  }
  if (!params.adversary_gain_weight.empty()) {
    json gains = json::array();
    for (int j = 0; j < scenario.initial.N(); ++j) gains.push_back(params.AdversaryGain(j));
    adversaries["gain"] = std::move(gains);
  }
  if (std::isfinite(params.agent_max_speed)) agents["max_speed"] = params.agent_max_speed;
  if (std::isfinite(params.adversary_max_speed)) {
    adversaries["max_speed"] = params.adversary_max_speed;
  }
  // With full covariances, sigma is their display scale (det Sigma_j)^{1/4}
  // and the covariances [[a, b], [b, c]] are what the game used.
  if (!params.covariance.empty()) {
    json covariance = json::array();
    for (const Eigen::Matrix2d& m : params.covariance) covariance.push_back(CovarianceToJson(m));
    adversaries["covariance"] = std::move(covariance);
  }
  json out = {{"source", scenario.source},
              {"domain", {{"vertices", PointList(params.domain.vertices())}}},
              {"agents", std::move(agents)},
              {"adversaries", std::move(adversaries)},
              {"simulation",
               {{"t_end", JsonNumber(sim.t_end)},
                {"output_dt", JsonNumber(sim.output_dt)},
                {"rtol", JsonNumber(sim.rtol)},
                {"atol", JsonNumber(sim.atol)},
                {"converge_tol", JsonNumber(sim.convergence_tol)},
                {"path_tolerance", JsonNumber(sim.path_tolerance)}}}};
  const ImportanceDensity& importance = params.importance;
  if (!importance.empty()) {
    json weights = json::array();
    for (double w : importance.weights) weights.push_back(w);
    json sigmas = json::array();
    for (double value : importance.sigma) sigmas.push_back(value);
    out["importance"] = {{"uniform", importance.uniform},
                         {"positions", PointList(importance.centers)},
                         {"weights", std::move(weights)},
                         {"sigma", std::move(sigmas)}};
  }
  // The delays only when set, so that undelayed runs write what they always
  // did.
  if (sim.tau_p != 0.0) out["agents"]["delay"] = JsonNumber(sim.tau_p);
  if (sim.tau_s != 0.0) out["adversaries"]["delay"] = JsonNumber(sim.tau_s);
  // A run from a given initial history says so: its start positions alone
  // do not replay it.
  if (sim.history) {
    out["simulation"]["history"] = {
        {"file", sim.history_file.empty() ? json(nullptr) : json(sim.history_file)},
        {"t0", JsonNumber(sim.history_t0)}};
  }
  return out;
}

json CycleToJson(const DetectedCycle& orbit) {
  return {{"period", JsonNumber(orbit.period)},
          {"multiplicity", orbit.multiplicity},
          {"amplitude", VectorList(orbit.amplitude)},
          {"H_min", JsonNumber(orbit.H_min)},
          {"H_max", JsonNumber(orbit.H_max)},
          {"section_coordinate", orbit.coordinate},
          {"section_level", JsonNumber(orbit.level)},
          {"t_section", JsonNumber(orbit.t_section)},
          {"section_point", VectorList(orbit.section_point)},
          {"return_residual", JsonNumber(orbit.return_residual)},
          {"period_residual", JsonNumber(orbit.period_residual)},
          {"crossings", orbit.crossings}};
}

json SummaryToJson(const Scenario& scenario,
                   const SimulationResult& result,
                   const GameEvaluation* final_evaluation) {
  return {
      {"status", ToString(result.status)},
      {"period", result.cycle ? JsonNumber(result.cycle->period) : json(nullptr)},
      {"cycle", result.cycle ? CycleToJson(*result.cycle) : json(nullptr)},
      {"reason", result.reason},
      {"t_final", JsonNumber(result.t_final)},
      {"field_evaluations", result.field_evaluations},
      {"steps_accepted", result.steps_accepted},
      {"samples", result.samples.size()},
      {"lyapunov_ratio_max_tail",
       result.samples.empty() ? json(nullptr) : JsonNumber(LyapunovRatioMaxTail(result.samples))},
      {"final",
       final_evaluation != nullptr
           ? EvalToJson(scenario.params, result.final_state, *final_evaluation)
           : json(nullptr)},
      {"scenario", ScenarioToJson(scenario)}};
}

}  // namespace covgame::internal
