// Evaluates one benchmark case K times, for instruction counts under
// callgrind (bench/callgrind.sh), where wall time does not depend on the
// machine's load. The script runs K and 2K evaluations and takes the
// difference over K as the cost of one evaluation, so that process start-up,
// the state's construction and first-call initialisation cancel.
//
// Usage: eval_driver CASE K [reuse]
//   CASE  3v3    the paper's initial state (eval_bench's BM_EvaluatePaper3v3)
//         1000   M = 1000, N = 100 in the 1000 x 1000 square, sigma = 10
//         10000  M = 10^4, N = 10^3, same square and sigma
//         3v3a, 1000a  the same with the anisotropic covariances of eval_bench
//                (BM_EvaluatePaper3v3Anisotropic, BM_EvaluateRandomAnisotropic)
//   K     number of evaluations, >= 1
//   reuse  evaluate through one GameEvaluator into one GameEvaluation (the
//          repeated evaluation of the ODE field, GameField) instead of
//          EvaluateGame, which returns a new GameEvaluation each time
// Prints one line: "case=CASE evaluations=K pairs=P H=...".
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "eval_cases.h"

namespace {

int Usage(const char* message) {
  std::fprintf(stderr,
               "eval_driver: %s (usage: eval_driver {3v3|1000|10000|3v3a|1000a} K [reuse], K >= "
               "1)\n",
               message);
  return 2;
}

struct Case {
  covgame::GameParameters params;
  covgame::GameState state;
};

// The case named on the command line; throws std::invalid_argument otherwise.
Case MakeCase(const std::string& name) {
  using covgame::bench::AnisotropicCovariances;
  using covgame::bench::PaperState;
  using covgame::bench::RandomTeams;
  using covgame::bench::SquareParams;
  if (name == "3v3") return {SquareParams(3, 20.0), PaperState()};
  if (name == "1000") return {SquareParams(100, 10.0, 3.0, 1000.0), RandomTeams(1000, 100, 1000.0)};
  if (name == "3v3a" || name == "1000a") {
    Case c = MakeCase(name.substr(0, name.size() - 1));
    c.params.covariance = AnisotropicCovariances(c.state.N(), c.params.sigma.front(), 7);
    return c;
  }
  if (name == "10000") {
    return {SquareParams(1000, 10.0, 3.0, 1000.0), RandomTeams(10000, 1000, 1000.0)};
  }
  throw std::invalid_argument("unknown case '" + name + "'");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) return Usage("expected two or three arguments");
  const bool reuse = argc == 4 && std::string(argv[3]) == "reuse";
  if (argc == 4 && !reuse) return Usage("the third argument can only be 'reuse'");
  const std::string name = argv[1];
  char* end = nullptr;
  const long K = std::strtol(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || K < 1) return Usage("K must be an integer >= 1");
  try {
    const Case c = MakeCase(name);
    std::size_t pairs = 0;
    double H = 0.0;
    covgame::GameEvaluator evaluator;
    covgame::GameEvaluation out;
    for (long k = 0; k < K; ++k) {
      if (reuse) {
        evaluator.Evaluate(c.params, c.state, out);
        pairs = out.pairs.size();
        H += out.H;
      } else {
        const covgame::GameEvaluation ev = covgame::EvaluateGame(c.params, c.state);
        pairs = ev.pairs.size();
        H += ev.H;
      }
    }
    std::printf("case=%s evaluations=%ld pairs=%zu H=%.17g\n", name.c_str(), K, pairs, H / K);
  } catch (const std::invalid_argument& e) {
    return Usage(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_driver: %s\n", e.what());
    return 1;
  }
  return 0;
}
