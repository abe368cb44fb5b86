// The covariance key of scenario files, its --set override, its record in
// summary.json and the covariance shape axes of sweeps.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "covgame/game/game.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/io/sweep_file.h"
#include "io/run_directory_json.h"
#include "support/paper_cases.h"

namespace covgame {
namespace {

// A 3-vs-2 scenario whose [adversaries] table ends with `adversaries`.
std::string Scenario2(const std::string& adversaries) {
  return "[domain]\nvertices = [[0, 0], [150, 0], [150, 150], [0, 150]]\n"
         "[agents]\npositions = [[30, 20], [100, 40], [70, 120]]\ngain = 1\n"
         "[adversaries]\npositions = [[60, 60], [110, 100]]\ngain = 1\n" +
         adversaries + "\n";
}

std::string ErrorOf(const std::string& text, const ScenarioOverrides& overrides = {}) {
  try {
    ParseScenario(text, "s.toml", overrides);
  } catch (const ScenarioError& error) {
    return error.what();
  }
  return "accepted";
}

TEST(AnisotropicScenario, ReadsPerAdversaryAndSharedCovariances) {
  const Scenario per = ParseScenario(
      Scenario2("covariance = [[[400, 100], [100, 200]], [[900, 0], [0, 100]]]"), "s.toml");
  ASSERT_EQ(per.params.covariance.size(), 2u);
  EXPECT_EQ(per.params.covariance[0](0, 1), 100.0);
  EXPECT_EQ(per.params.covariance[1](0, 0), 900.0);
  // sigma holds the display scale (det Sigma)^{1/4}: (900 * 100)^{1/4} = sqrt(300).
  EXPECT_NEAR(per.params.sigma[1], std::sqrt(300.0), 1e-12);
  const Scenario shared =
      ParseScenario(Scenario2("covariance = [[400, 100], [100, 200]]"), "s.toml");
  ASSERT_EQ(shared.params.covariance.size(), 2u);
  EXPECT_EQ(shared.params.covariance[1](1, 1), 200.0);
  EXPECT_TRUE(ParseScenario(Scenario2("sigma = 20"), "s.toml").params.covariance.empty());
}

TEST(AnisotropicScenario, BadCovariancesGetOneLineErrorsNamingTheAdversary) {
  const std::string both = ErrorOf(Scenario2("sigma = 20\ncovariance = [[400, 0], [0, 400]]"));
  EXPECT_NE(both.find("adversaries.covariance: given together with adversaries.sigma"),
            std::string::npos)
      << both;
  const std::string not_spd =
      ErrorOf(Scenario2("covariance = [[[400, 0], [0, 400]], [[100, 200], [200, 100]]]"));
  EXPECT_NE(not_spd.find("adversaries.covariance[1]: is not positive definite"), std::string::npos)
      << not_spd;
  const std::string singular =
      ErrorOf(Scenario2("covariance = [[[400, 0], [0, 400]], [[100, 100], [100, 100]]]"));
  EXPECT_NE(singular.find("adversaries.covariance[1]: is not positive definite"), std::string::npos)
      << singular;
  const std::string thin = ErrorOf(Scenario2("covariance = [[1e4, 0], [0, 1e-5]]"));
  EXPECT_NE(thin.find("ill-conditioned"), std::string::npos) << thin;
  const std::string asym = ErrorOf(Scenario2("covariance = [[400, 1], [2, 400]]"));
  EXPECT_NE(asym.find("not symmetric"), std::string::npos) << asym;
  const std::string count = ErrorOf(Scenario2("covariance = [[[400, 0], [0, 400]]]"));
  EXPECT_NE(count.find("has 1 matrices for 2 adversaries"), std::string::npos) << count;
  const std::string shape = ErrorOf(Scenario2("covariance = [1, 2]"));
  EXPECT_NE(shape.find("adversaries.covariance"), std::string::npos) << shape;
  const std::string none = ErrorOf(Scenario2(""));
  EXPECT_NE(none.find("adversaries.sigma: missing"), std::string::npos) << none;
  for (const std::string& message : {both, not_spd, singular, thin, asym, count, shape, none}) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(AnisotropicScenario, SetOverridesCovarianceAndSigma) {
  const Scenario set = ParseScenario(
      Scenario2("sigma = 20"), "s.toml", {{"adversaries.covariance", "[[400, 50], [50, 300]]"}});
  ASSERT_EQ(set.params.covariance.size(), 2u);
  EXPECT_EQ(set.params.covariance[0](0, 1), 50.0);
  const Scenario back = ParseScenario(
      Scenario2("covariance = [[400, 50], [50, 300]]"), "s.toml", {{"adversaries.sigma", "30"}});
  EXPECT_TRUE(back.params.covariance.empty());
  EXPECT_EQ(back.params.sigma[0], 30.0);
  const std::string bad =
      ErrorOf(Scenario2("sigma = 20"), {{"adversaries.covariance", "[[100, 200], [200, 100]]"}});
  EXPECT_NE(bad.find("(from --set adversaries.covariance)"), std::string::npos) << bad;
}

TEST(AnisotropicScenario, SummaryRecordsTheCovariance) {
  const Scenario scenario = ParseScenario(
      Scenario2("covariance = [[[400, 100], [100, 200]], [[900, 0], [0, 100]]]"), "s.toml");
  const nlohmann::json json = internal::ScenarioToJson(scenario);
  ASSERT_TRUE(json["adversaries"].contains("covariance"));
  EXPECT_EQ(json["adversaries"]["covariance"][0][0][1].get<double>(), 100.0);
  EXPECT_EQ(json["adversaries"]["covariance"][1][1][1].get<double>(), 100.0);
  const Scenario iso = ParseScenario(Scenario2("sigma = 20"), "s.toml");
  EXPECT_FALSE(internal::ScenarioToJson(iso)["adversaries"].contains("covariance"));
}

TEST(AnisotropicSweep, ShapeAxesSetAngleAndAspectAtEqualArea) {
  const SweepSpec spec = ParseSweep(
      "base = \"paper_3v3_gamma3.toml\"\n[grid]\n"
      "adversaries.covariance_angle = [0, 30, 90]\nadversaries.covariance_aspect = [1, 4]\n",
      "t.toml",
      testing::kExamplesDir);
  ASSERT_EQ(spec.size(), 6);
  for (int i = 0; i < spec.size(); ++i) {
    const Scenario run = BuildRunScenario(spec, i);
    const double angle = std::stod(spec.values[i][0]) * M_PI / 180.0;
    const double aspect = std::stod(spec.values[i][1]);
    ASSERT_EQ(run.params.covariance.size(), 3u);
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(run.params.covariance[0]);
    // The base sigma is 20: eigenvalues 400 aspect and 400 / aspect.
    EXPECT_NEAR(cov.lambda_max, 400.0 * aspect, 1e-10 * 400.0 * aspect);
    EXPECT_NEAR(cov.lambda_min, 400.0 / aspect, 1e-10 * 400.0 * aspect);
    if (aspect > 1.0) {
      // The major axis direction (cos, sin)(angle) is an eigenvector of lambda_max.
      const Vec2 u(std::cos(angle), std::sin(angle));
      EXPECT_NEAR((run.params.covariance[0] * u - cov.lambda_max * u).norm(), 0.0, 1e-10 * 1600);
    }
    EXPECT_NEAR(run.params.sigma[0], 20.0, 1e-12);
  }
  try {
    ParseSweep("base = \"paper_3v3_gamma3.toml\"\n[grid]\nadversaries.covariance_aspect = [0.5]\n",
               "t.toml",
               testing::kExamplesDir);
    ADD_FAILURE() << "aspect 0.5 accepted";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("adversaries.covariance_aspect"), std::string::npos)
        << error.what();
  }
}

TEST(AnisotropicScenario, EvalJsonCarriesTheCovariancesEvaluated) {
  // `covgame eval` describes the model: each adversary's Sigma_j, as given
  // (after --set), and otherwise the same object as without covariances.
  const Scenario scenario = ParseScenario(
      Scenario2("covariance = [[[400, 100], [100, 200]], [[900, 0], [0, 100]]]"),
      "s.toml",
      {{"adversaries.covariance", "[[[400, 100], [100, 200]], [[900, 0], [0, 400]]]"}});
  const GameEvaluation evaluation = EvaluateGame(scenario.params, scenario.initial);
  nlohmann::json with =
      nlohmann::json::parse(EvalJson(scenario.params, scenario.initial, evaluation));
  const nlohmann::json without = nlohmann::json::parse(EvalJson(scenario.initial, evaluation));
  ASSERT_EQ(with["adversaries"].size(), 2u);
  EXPECT_EQ(with["adversaries"][0]["covariance"],
            nlohmann::json::parse("[[400, 100], [100, 200]]"));
  EXPECT_EQ(with["adversaries"][1]["covariance"], nlohmann::json::parse("[[900, 0], [0, 400]]"));
  for (nlohmann::json& adversary : with["adversaries"]) adversary.erase("covariance");
  EXPECT_EQ(with, without);
  // Isotropic: the same text as EvalJson(state, evaluation).
  const Scenario isotropic = ParseScenario(Scenario2("sigma = 20"), "s.toml");
  const GameEvaluation plain = EvaluateGame(isotropic.params, isotropic.initial);
  EXPECT_EQ(EvalJson(isotropic.params, isotropic.initial, plain),
            EvalJson(isotropic.initial, plain));
  // A covariance list that does not match the adversaries is refused.
  GameParameters wrong = scenario.params;
  wrong.covariance.pop_back();
  EXPECT_THROW(EvalJson(wrong, scenario.initial, evaluation), std::invalid_argument);
}

}  // namespace
}  // namespace covgame
