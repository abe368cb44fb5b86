// The JSON objects of a run directory's summary.json, shared by the writers
// of io/ (run_directory.cc, analysis_directory.cc) and not installed: the
// public headers expose the JSON only as text, so nlohmann_json stays a
// private dependency of the library.
//
// Numbers go through nlohmann_json's shortest round-trip formatting. JSON
// has no inf or NaN: a non-finite number is written as null (JsonNumber).
#pragma once

#include <nlohmann/json.hpp>

#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"

namespace covgame::internal {

// `value`, or null when it is not finite.
nlohmann::json JsonNumber(double value);

// The object of EvalJson (covgame/io/run_directory.h). Throws
// std::invalid_argument when the sizes of `evaluation` do not match `state`.
nlohmann::json EvalToJson(const GameState& state, const GameEvaluation& evaluation);

// EvalToJson, with each adversary's "covariance" when params has full
// covariances (EvalJson(params, state, evaluation), run_directory.h).
nlohmann::json EvalToJson(const GameParameters& params,
                          const GameState& state,
                          const GameEvaluation& evaluation);

// [[a, b], [b, c]] of a covariance Sigma_j.
nlohmann::json CovarianceToJson(const Eigen::Matrix2d& covariance);

// summary.json's "scenario": the scenario parameters (run_directory.h,
// SummaryJson).
nlohmann::json ScenarioToJson(const Scenario& scenario);

// summary.json's "cycle": the fields of DetectedCycle (cycle_detection.h).
nlohmann::json CycleToJson(const DetectedCycle& orbit);

// The whole of summary.json (run_directory.h, SummaryJson).
nlohmann::json SummaryToJson(const Scenario& scenario,
                             const SimulationResult& result,
                             const GameEvaluation* final_evaluation);

}  // namespace covgame::internal
