// The state objects that covgame writes describe the game they come from:
// with full covariances Sigma_j, summary.json's "final" and analysis.json's
// "equilibrium" list each adversary's covariance next to its position (the
// EvalJson layout), and --from-state (LoadStartState with the scenario's
// parameters) accepts such a file only in the game it describes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "covgame/game/game.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ReadFile;
using testing::ScratchDir;

// A 3-vs-2 game, cut short (t = 0, 0.5, 1), whose [adversaries] table ends
// with `adversaries`.
std::string Scenario2(const std::string& adversaries) {
  return "[domain]\nvertices = [[0, 0], [150, 0], [150, 150], [0, 150]]\n"
         "[agents]\npositions = [[30, 20], [100, 40], [70, 120]]\ngain = 1\n"
         "[adversaries]\npositions = [[60, 60], [110, 100]]\ngain = 1\n" +
         adversaries + "\n[simulation]\nt_end = 1\noutput_dt = 0.5\n";
}

// Two different covariances, with digits that a lossy writer would lose.
const char* const kCovariances =
    "covariance = [[[400.1, 100.3], [100.3, 200.7]], [[900, 0.1], [0.1, 100.0000001]]]";

Scenario Anisotropic() { return ParseScenario(Scenario2(kCovariances), "aniso.toml"); }

// A converged analysis at the scenario's initial state (the writer does not
// care whether it is an equilibrium).
AnalysisResult ConvergedAt(const Scenario& scenario) {
  AnalysisResult result;
  result.start_description = "given state";
  result.newton.status = NewtonStatus::kConverged;
  result.newton.state = scenario.initial;
  result.newton.residual_history = {0.0};
  result.evaluation = EvaluateGame(scenario.params, scenario.initial);
  result.nash = ClassifyNash(scenario.params, scenario.initial);
  result.gamma = 1.0;
  result.eigenvalues = Eigen::VectorXcd::Constant(2, std::complex<double>(-1.0, 0.0));
  EigenvalueLociPoint point;
  point.gamma = 1.0;
  point.eigenvalues = result.eigenvalues;
  result.scan.loci = {point, point};
  return result;
}

// Writes DIR/trajectory.csv, DIR/summary.json (a short simulation) and
// DIR/analysis/analysis.json of `scenario`.
void WriteOutputs(const Scenario& scenario, const fs::path& dir) {
  const SimulationResult run = Simulate(scenario.params, scenario.initial, scenario.simulation);
  ASSERT_NE(run.status, SimulationStatus::kFailed) << run.reason;
  const GameEvaluation final_evaluation = EvaluateGame(scenario.params, run.final_state);
  WriteSimulationOutputs(dir.string(), scenario, run, &final_evaluation);
  WriteAnalysisOutputs((dir / "analysis").string(), scenario, ConvergedAt(scenario));
}

json CovarianceJson(const Eigen::Matrix2d& m) {
  return json::array({json::array({m(0, 0), m(0, 1)}), json::array({m(1, 0), m(1, 1)})});
}

TEST(StateCovariance, EveryWrittenStateListsTheCovariancesOfItsGame) {
  const Scenario scenario = Anisotropic();
  ScratchDir scratch;
  WriteOutputs(scenario, scratch.path());
  const json summary = json::parse(ReadFile(scratch.path() / "summary.json"));
  const json analysis = json::parse(ReadFile(scratch.path() / "analysis" / kAnalysisFileName));
  const GameEvaluation at_start = EvaluateGame(scenario.params, scenario.initial);
  const json eval = json::parse(EvalJson(scenario.params, scenario.initial, at_start));
  for (const json* state : {&summary["final"], &analysis["equilibrium"], &eval}) {
    const json& adversaries = (*state)["adversaries"];
    ASSERT_EQ(adversaries.size(), 2u) << state->dump();
    for (std::size_t j = 0; j < 2; ++j) {
      // Bit for bit: the shortest round-trip decimals of the scenario's Sigma_j.
      EXPECT_EQ(adversaries[j]["covariance"], CovarianceJson(scenario.params.covariance[j])) << j;
      EXPECT_TRUE(adversaries[j].contains("position"));
    }
  }
  // The same object as `covgame eval` otherwise: equal with the covariances removed.
  json equilibrium = analysis["equilibrium"];
  for (json& adversary : equilibrium["adversaries"]) adversary.erase("covariance");
  EXPECT_EQ(equilibrium, json::parse(EvalJson(scenario.initial, at_start)));
  // AnalysisJson with the parameters is what the directory holds; without
  // them, the equilibrium without covariances.
  const AnalysisResult result = ConvergedAt(scenario);
  EXPECT_EQ(json::parse(AnalysisJson(scenario.params, result))["equilibrium"],
            analysis["equilibrium"]);
  EXPECT_FALSE(
      json::parse(AnalysisJson(result))["equilibrium"]["adversaries"][0].contains("covariance"));

  // Isotropic games write what they always did: no covariance key.
  const Scenario isotropic = ParseScenario(Scenario2("sigma = 20"), "iso.toml");
  ScratchDir plain;
  WriteOutputs(isotropic, plain.path());
  const json iso_summary = json::parse(ReadFile(plain.path() / "summary.json"));
  const json iso_analysis = json::parse(ReadFile(plain.path() / "analysis" / kAnalysisFileName));
  for (const json* state : {&iso_summary["final"], &iso_analysis["equilibrium"]}) {
    for (const json& adversary : (*state)["adversaries"]) {
      EXPECT_FALSE(adversary.contains("covariance")) << state->dump();
    }
  }
}

// The message of the RunDirError that LoadStartState(path, params) throws,
// or "accepted".
std::string ErrorOf(const fs::path& path, const GameParameters& params) {
  try {
    LoadStartState(path.string(), params);
  } catch (const RunDirError& error) {
    return error.what();
  }
  return "accepted";
}

TEST(StateCovariance, FromStateAcceptsItsOwnGameAndNamesTheAdversaryOtherwise) {
  const Scenario scenario = Anisotropic();
  ScratchDir scratch;
  WriteOutputs(scenario, scratch.path());
  const fs::path summary = scratch.path() / "summary.json";
  const fs::path analysis = scratch.path() / "analysis" / kAnalysisFileName;

  // Its own game: the same state as without the check.
  for (const fs::path& file : {summary, analysis}) {
    EXPECT_EQ(LoadStartState(file.string(), scenario.params).Flatten(),
              LoadStartState(file.string()).Flatten())
        << file;
  }
  const RunData run = LoadRunDir(scratch.path());
  EXPECT_EQ(LoadStartState(summary.string(), scenario.params).Flatten(),
            run.states.back().Flatten());

  // The second adversary's Sigma changed (b = 0.1 -> 0.2): refused, naming
  // the file, the key and the adversary.
  GameParameters other = scenario.params;
  other.covariance[1](0, 1) = other.covariance[1](1, 0) = 0.2;
  for (const auto& [file, key] : {std::pair{summary, std::string("final.adversaries[1]")},
                                  std::pair{analysis, std::string("equilibrium.adversaries[1]")}}) {
    const std::string error = ErrorOf(file, other);
    EXPECT_EQ(error.rfind(file.string() + ": " + key +
                              ".covariance [[900, 0.1], [0.1, 100.0000001]]"
                              " is not the scenario's covariance of "
                              "adversary 2, [[900, 0.2], [0.2, 100.0000001]]",
                          0),
              0u)
        << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  // An isotropic scenario (Sigma_j = sigma_j^2 I) is another game too.
  const Scenario isotropic = ParseScenario(Scenario2("sigma = 20"), "iso.toml");
  EXPECT_NE(ErrorOf(summary, isotropic.params).find("final.adversaries[0].covariance"),
            std::string::npos);

  // A covariance retyped within the slack 1e-12 of its largest entry is the
  // same game; one 1e-9 off is not.
  const fs::path plain = scratch.path() / "state.json";
  auto write_state = [&](double a) {
    std::ofstream(plain) << R"({"p": [[30, 20], [100, 40], [70, 120]], "s": [{"position": [60, 60],
        "covariance": [[)"
                         << json(a).dump()
                         << R"(, 100.3], [100.3, 200.7]]}, {"position": [110, 100]}]})";
  };
  write_state(400.1 * (1.0 + 2e-13));
  EXPECT_EQ(ErrorOf(plain, scenario.params), "accepted");
  write_state(400.1 * (1.0 + 1e-9));
  EXPECT_NE(ErrorOf(plain, scenario.params).find(": s[0].covariance"), std::string::npos);
  // An isotropic state that lists sigma^2 I matches the isotropic scenario.
  std::ofstream(plain) << R"({"p": [[30, 20], [100, 40], [70, 120]],
      "s": [{"position": [60, 60], "covariance": [[400, 0], [0, 400]]}, [110, 100]]})";
  EXPECT_EQ(ErrorOf(plain, isotropic.params), "accepted");
  EXPECT_NE(ErrorOf(plain, scenario.params).find("s[0].covariance [[400, 0], [0, 400]]"),
            std::string::npos);

  // Files without covariances carry no claim: accepted in any game.
  ScratchDir old;
  WriteOutputs(isotropic, old.path());
  EXPECT_EQ(ErrorOf(old.path() / "summary.json", scenario.params), "accepted");
  EXPECT_EQ(ErrorOf(old.path() / "trajectory.csv", scenario.params), "accepted");

  // A malformed covariance is an error naming the key.
  std::ofstream(plain) << R"({"p": [[30, 20], [100, 40], [70, 120]],
      "s": [[60, 60], {"position": [110, 100], "covariance": [[1, 0], [0]]}]})";
  EXPECT_NE(ErrorOf(plain, scenario.params)
                .find(": s[1].covariance must be a matrix [[a, b], [b, c]] of numbers"),
            std::string::npos);
}

}  // namespace
}  // namespace covgame
