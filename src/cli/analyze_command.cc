// `covgame analyze`: equilibrium, local Nash test and stability versus gamma
// for a scenario (library: covgame/analysis/pipeline.h, AnalyzeGame). Prints a
// readable summary and writes DIR/analysis.json and DIR/loci.csv; the format
// is documented in docs/analysis.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "commands.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"

namespace covgame::cli {
namespace {

constexpr const char* kLociFileName = "loci.csv";

struct AnalyzeArguments {
  std::string scenario_path;
  std::string out_dir = "analysis";
  std::string gamma_range = "0.1:10";
  int gamma_points = 400;
  std::string from_state;
  std::vector<std::string> set;
  bool quiet = false;
};

std::pair<double, double> ParseGammaRange(const std::string& text) {
  const std::size_t colon = text.find(':');
  const std::string hint =
      "--gamma-range " + text + ": expected LO:HI with 0 < LO < HI, e.g. 0.5:5";
  if (colon == std::string::npos) throw UserError(hint);
  try {
    std::size_t used_lo = 0, used_hi = 0;
    const std::string lo_text = text.substr(0, colon);
    const std::string hi_text = text.substr(colon + 1);
    const double lo = std::stod(lo_text, &used_lo);
    const double hi = std::stod(hi_text, &used_hi);
    if (used_lo != lo_text.size() || used_hi != hi_text.size() || !(lo > 0.0) || !(hi > lo) ||
        !std::isfinite(hi)) {
      throw UserError(hint);
    }
    return {lo, hi};
  } catch (const std::logic_error&) {  // std::stod: invalid_argument, out_of_range
    throw UserError(hint);
  }
}

Points ReadPoints(const nlohmann::json& array, const std::string& where) {
  if (!array.is_array()) throw UserError(where + ": expected an array of [x, y] pairs");
  Points points;
  for (const nlohmann::json& item : array) {
    const nlohmann::json& xy =
        item.is_object() && item.contains("position") ? item["position"] : item;
    if (!xy.is_array() || xy.size() != 2 || !xy[0].is_number() || !xy[1].is_number()) {
      throw UserError(where + ": expected [x, y] numbers (or {\"position\": [x, y]})");
    }
    points.emplace_back(xy[0].get<double>(), xy[1].get<double>());
  }
  return points;
}

// A state file: {"p": [[x,y],...], "s": [...]}, a simulate summary.json (its
// "final" object), an analysis.json (its "equilibrium") or an eval object.
GameState LoadState(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UserError("--from-state " + path + ": cannot open the file");
  nlohmann::json document;
  try {
    in >> document;
  } catch (const nlohmann::json::exception& error) {
    throw UserError("--from-state " + path + ": not valid JSON (" + error.what() + ")");
  }
  const std::string where = "--from-state " + path;
  if (document.is_object() && document.contains("p") && document.contains("s")) {
    return GameState{ReadPoints(document["p"], where + ": p"),
                     ReadPoints(document["s"], where + ": s")};
  }
  const nlohmann::json* eval = &document;
  if (document.is_object() && document.contains("final")) eval = &document["final"];
  if (document.is_object() && document.contains("equilibrium")) eval = &document["equilibrium"];
  if (eval->is_object() && eval->contains("agents") && eval->contains("adversaries")) {
    return GameState{ReadPoints((*eval)["agents"], where + ": agents"),
                     ReadPoints((*eval)["adversaries"], where + ": adversaries")};
  }
  throw UserError(where +
                  ": expected {\"p\": [...], \"s\": [...]}, a simulate summary.json with a "
                  "non-null \"final\", or an analysis.json");
}

nlohmann::json VectorJson(const Eigen::VectorXd& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(v[k]);
  return out;
}

nlohmann::json ComplexJson(const Eigen::VectorXcd& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back({v[k].real(), v[k].imag()});
  return out;
}

nlohmann::json AnalysisToJson(const AnalysisResult& result) {
  const bool converged = result.newton.status == NewtonStatus::kConverged;
  nlohmann::json out;
  out["start"] = result.start_description;
  out["newton_status"] = ToString(result.newton.status);
  out["newton_reason"] = result.newton.reason;
  out["equilibrium"] =
      converged ? EvalToJson(result.newton.state, *result.evaluation) : nlohmann::json(nullptr);
  out["residual"] = std::isfinite(result.newton.residual) ? nlohmann::json(result.newton.residual)
                                                          : nlohmann::json(nullptr);
  out["newton_iterations"] = result.newton.iterations;
  out["residual_history"] = nlohmann::json::array();
  for (double r : result.newton.residual_history) {
    out["residual_history"].push_back(std::isfinite(r) ? nlohmann::json(r)
                                                       : nlohmann::json(nullptr));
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
  out["bifurcations"] = nlohmann::json::array();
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

void PrintSummary(const AnalysisResult& result, const std::string& out_dir, double wall_seconds) {
  std::printf("start:       %s\n", result.start_description.c_str());
  std::printf("newton:      %s after %d iterations, residual %.3g\n",
              ToString(result.newton.status),
              result.newton.iterations,
              result.newton.residual);
  if (!result.newton.reason.empty()) std::printf("reason:      %s\n", result.newton.reason.c_str());
  if (result.newton.status == NewtonStatus::kConverged) {
    const GameState& x = result.newton.state;
    std::printf("equilibrium: H = %.10g\n", result.evaluation->H);
    for (int i = 0; i < x.M(); ++i)
      std::printf("  p%d = (%.6f, %.6f)\n", i + 1, x.p[i].x(), x.p[i].y());
    for (int j = 0; j < x.N(); ++j)
      std::printf("  s%d = (%.6f, %.6f)\n", j + 1, x.s[j].x(), x.s[j].y());
    const NashClassification& nash = *result.nash;
    std::printf("nash:        %s (H_pp eigenvalues in [%.4g, %.4g], H_ss in [%.4g, %.4g])\n",
                ToString(nash.nash),
                nash.pp_eigenvalues.minCoeff(),
                nash.pp_eigenvalues.maxCoeff(),
                nash.ss_eigenvalues.minCoeff(),
                nash.ss_eigenvalues.maxCoeff());
    std::printf("stability:   %s at gamma = %g (max Re lambda = %.6g)\n",
                result.stable ? "stable" : "unstable",
                result.gamma,
                result.eigenvalues.real().maxCoeff());
    if (result.scan.bifurcations.empty()) {
      std::printf("crossings:   none for gamma in [%g, %g]\n",
                  result.scan.loci.front().gamma,
                  result.scan.loci.back().gamma);
    }
    for (const Bifurcation& b : result.scan.bifurcations) {
      std::printf("crossing:    %s at gamma = %.10f, omega = %.6g (%s)\n",
                  b.type.c_str(),
                  b.gamma,
                  b.omega,
                  b.direction.c_str());
    }
    std::printf(
        "outputs:     %s/analysis.json, %s/%s", out_dir.c_str(), out_dir.c_str(), kLociFileName);
  } else {
    std::printf("outputs:     %s/analysis.json (no equilibrium found)", out_dir.c_str());
  }
  if (result.simulation.has_value() && !result.simulation->samples.empty()) {
    std::printf(", %s/trajectory.csv, %s/summary.json", out_dir.c_str(), out_dir.c_str());
  }
  std::printf("\n");
  std::printf("wall time:   %.3f s\n", wall_seconds);
  std::fflush(stdout);
}

void RunAnalyze(const AnalyzeArguments& arguments) {
  const Scenario scenario = LoadScenario(arguments.scenario_path, ParseSetArguments(arguments.set));
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  AnalysisOptions options;
  std::tie(options.gamma_lo, options.gamma_hi) = ParseGammaRange(arguments.gamma_range);
  if (arguments.gamma_points < 2) throw UserError("--gamma-points: need at least 2");
  options.gamma_points = arguments.gamma_points;
  std::optional<GameState> start;
  if (!arguments.from_state.empty()) {
    start = LoadState(arguments.from_state);
    if (start->M() != scenario.initial.M() || start->N() != scenario.initial.N()) {
      throw UserError("--from-state " + arguments.from_state + ": has " +
                      std::to_string(start->M()) + " agents and " + std::to_string(start->N()) +
                      " adversaries; the scenario has " + std::to_string(scenario.initial.M()) +
                      " and " + std::to_string(scenario.initial.N()));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const AnalysisResult result =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, start, options);
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<std::pair<std::string, std::string>> files = {
      {"analysis.json", AnalysisToJson(result).dump(2) + "\n"}};
  if (result.newton.status == NewtonStatus::kConverged) {
    files.emplace_back(kLociFileName, LociCsv(result.scan.loci));
  }
  WriteFilesAtomically(arguments.out_dir, files);
  // The pre-simulation as a run directory (trajectory.csv, summary.json), so
  // that plot, animate and view also work on an analyze output.
  if (result.simulation.has_value() && !result.simulation->samples.empty()) {
    std::optional<GameEvaluation> final_eval;
    try {
      final_eval = EvaluateGame(scenario.params, result.simulation->final_state);
    } catch (const std::invalid_argument&) {
      // A failed run's last state may have no partition: summary "final" is null.
    }
    WriteSimulationOutputs(
        arguments.out_dir, scenario, *result.simulation, final_eval ? &*final_eval : nullptr);
  }
  if (!arguments.quiet) PrintSummary(result, arguments.out_dir, wall_seconds);
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app) {
  auto arguments = std::make_shared<AnalyzeArguments>();
  CLI::App* command = app.add_subcommand(
      "analyze",
      "Find the equilibrium (simulation + Newton), test the local Nash condition and scan the "
      "Jacobian's eigenvalues over gamma = k_p/k_s for Hopf and real crossings; write "
      "DIR/analysis.json and DIR/loci.csv");
  command->add_option("SCENARIO", arguments->scenario_path, "Scenario file (TOML)")->required();
  command->add_option("--out", arguments->out_dir, "Output directory (default: analysis)")
      ->type_name("DIR");
  command
      ->add_option("--gamma-range",
                   arguments->gamma_range,
                   "Gamma interval scanned, log-spaced (default 0.1:10)")
      ->type_name("LO:HI");
  command->add_option(
      "--gamma-points", arguments->gamma_points, "Grid points of the scan (default 400)");
  command
      ->add_option("--from-state",
                   arguments->from_state,
                   "Newton start instead of a simulation: JSON with \"p\" and \"s\" arrays, "
                   "a simulate summary.json, or an analysis.json")
      ->type_name("FILE");
  AddSetOption(*command, arguments->set);
  command->add_flag("-q,--quiet", arguments->quiet, "No summary on stdout");
  command->footer(
      "Example:\n"
      "  covgame analyze examples/paper_3v3_gamma3.toml --out out/analysis_3v3 "
      "--gamma-range 0.5:5");
  command->callback([arguments] { RunAnalyze(*arguments); });
}

}  // namespace covgame::cli
