// `covgame reduced`: closed-form analysis of the reduced 1-D game at its
// midpoint fixed point (covgame/game/reduced_game.h), optionally a simulation of
// the 1-D dynamics (covgame/dynamics/simulation.h); JSON on stdout.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "covgame/dynamics/dde_integrator.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"

namespace covgame::cli {
namespace {

struct ReducedArguments {
  std::vector<double> interval;
  double sigma = 0.0;
  std::optional<double> gamma;
  std::optional<double> k_p;
  double k_s = 1.0;
  std::vector<double> simulate_from;  // P0 S0
  double t_end = 1000.0;
  double tau_p = 0.0;  // delays (reduced_game.h, "Delayed information")
  double tau_s = 0.0;
  int crossings = 3;
};

nlohmann::json MatrixJson(const Eigen::Matrix2d& m) {
  return {{m(0, 0), m(0, 1)}, {m(1, 0), m(1, 1)}};
}

void RunReduced(const ReducedArguments& arguments) {
  if (arguments.interval.size() != 2 || !(arguments.interval[0] < arguments.interval[1])) {
    throw UserError("--interval: give two numbers A B with A < B, e.g. --interval 0 100");
  }
  if (!(arguments.sigma > 0.0) || !std::isfinite(arguments.sigma)) {
    throw UserError("--sigma: must be a positive number");
  }
  if (arguments.gamma && arguments.k_p) {
    throw UserError("--gamma and --kp both set the agent's gain; give one of them");
  }
  if (!(arguments.k_s > 0.0) || !std::isfinite(arguments.k_s)) {
    throw UserError("--ks: must be a positive number");
  }
  const double gamma = arguments.gamma.value_or(1.0);
  const double k_p = arguments.k_p ? *arguments.k_p : gamma * arguments.k_s;
  if (!(k_p > 0.0) || !std::isfinite(k_p)) {
    throw UserError("--gamma / --kp: the agent's gain must be a positive number");
  }
  for (const auto& [flag, value] :
       {std::pair{"--tau-p", arguments.tau_p}, std::pair{"--tau-s", arguments.tau_s}}) {
    if (!std::isfinite(value) || value < 0.0) {
      throw UserError(std::string(flag) + ": must be a finite delay >= 0");
    }
  }
  if (arguments.crossings < 1 || arguments.crossings > 1000) {
    throw UserError("--crossings: give a count in [1, 1000]");
  }
  const double a = arguments.interval[0];
  const double b = arguments.interval[1];
  const ReducedGameMidpoint midpoint =
      AnalyzeReducedGame(a, b, arguments.sigma, k_p, arguments.k_s);

  nlohmann::json out = {
      {"interval", {a, b}},
      {"sigma", arguments.sigma},
      {"k_p", k_p},
      {"k_s", arguments.k_s},
      {"gamma", midpoint.gamma},
      {"epsilon", midpoint.epsilon},
      {"mu", {{"0", midpoint.mu0}, {"2", midpoint.mu2}, {"4", midpoint.mu4}}},
      {"epsilon_c", midpoint.epsilon_c},
      {"gamma_hopf", midpoint.gamma_hopf},
      {"hopf_omega",
       midpoint.hopf_angular_frequency ? nlohmann::json(*midpoint.hopf_angular_frequency)
                                       : nlohmann::json(nullptr)},
      {"hessian", MatrixJson(midpoint.hessian)},
      {"det_hessian", midpoint.det_hessian},
      {"jacobian", MatrixJson(midpoint.jacobian)},
      {"trace", midpoint.trace},
      {"det", midpoint.det},
      {"stable", midpoint.trace < 0.0 && midpoint.det > 0.0},
      {"local_nash", midpoint.local_nash}};

  // The Hopf crossings in the total delay tau_p + tau_s (closed form).
  const ReducedDelayCrossings crossings =
      ReducedGameDelayCrossings(a, b, arguments.sigma, k_p, arguments.k_s, arguments.crossings);
  const double total_delay = arguments.tau_p + arguments.tau_s;
  out["delay"] = {
      {"tau_p", arguments.tau_p},
      {"tau_s", arguments.tau_s},
      {"coupling_D", crossings.coupling},
      {"omega", crossings.omega ? nlohmann::json(*crossings.omega) : nlohmann::json(nullptr)},
      {"theta", crossings.omega ? nlohmann::json(crossings.theta) : nlohmann::json(nullptr)},
      {"crossing_delays", crossings.tau},
      {"critical_delay",
       std::isfinite(crossings.critical_delay) ? nlohmann::json(crossings.critical_delay)
                                               : nlohmann::json("inf")},
      {"unstable_roots", ReducedGameUnstableRoots(crossings, total_delay)},
      {"stable", ReducedGameUnstableRoots(crossings, total_delay) == 0}};

  if (!arguments.simulate_from.empty()) {
    if (arguments.simulate_from.size() != 2) {
      throw UserError("--simulate-from: give two numbers P0 S0");
    }
    if (!(arguments.t_end > 0.0)) throw UserError("--t-end: must be positive");
    for (double tau : {arguments.tau_p, arguments.tau_s}) {
      if (tau > 0.0 && arguments.t_end / tau > kMaxDelaySteps) {
        throw UserError(
            "--tau-p / --tau-s: a delay below t_end / 1e7 is most likely a typo; use a "
            "larger delay, or 0 for none");
      }
    }
    SimulationOptions options = ReducedGameSimulationOptions();
    options.t_end = arguments.t_end;
    options.sample_payoff = false;  // the summary needs no payoff
    // The cycle detector of Simulate, with the options a reduced sweep uses
    // (ReducedGameSimulationOptions), so both report `periodic` alike.
    options.detect_cycles = true;
    options.tau_p = arguments.tau_p;
    options.tau_s = arguments.tau_s;
    const SimulationResult run = Simulate({a, b, arguments.sigma, k_p, arguments.k_s},
                                          arguments.simulate_from[0],
                                          arguments.simulate_from[1],
                                          options);
    // Over the last 10% of the run: ~0 when it converged, the amplitude of
    // the limit cycle it settled on otherwise.
    constexpr double kTailTimeFraction = 0.1;
    const Eigen::VectorXd tail_amplitude = TrajectoryTailHalfRange(run, kTailTimeFraction);
    const Eigen::VectorXd& last = run.samples.back().x;
    out["simulation"] = {{"status", ToString(run.status)},
                         {"reason", run.reason},
                         {"t_final", run.t_final},
                         {"final", {last[0], last[1]}},
                         {"tail_amplitude", {tail_amplitude[0], tail_amplitude[1]}}};
    if (run.cycle) {
      // The run stopped once the cycle was confirmed: its last 10% may be
      // shorter than a period, so the amplitude is the detector's, over the
      // last full period (the same half peak-to-peak measure).
      out["simulation"]["period"] = run.cycle->period;
      out["simulation"]["tail_amplitude"] = {run.cycle->amplitude[0], run.cycle->amplitude[1]};
    }
  }
  std::cout << out.dump(2) << std::endl;
}

}  // namespace

void AddReducedCommand(CLI::App& app) {
  auto arguments = std::make_shared<ReducedArguments>();
  CLI::App* command = app.add_subcommand(
      "reduced",
      "Closed-form analysis of the 1-D game (one agent, one adversary on [A, B]) at its midpoint "
      "fixed point: mu_k, epsilon_c, gamma_hopf, Hessian, Jacobian, Nash test; prints JSON");
  command->add_option("--interval", arguments->interval, "Domain [A, B]")
      ->expected(2)
      ->required()
      ->type_name("A B");
  command->add_option("--sigma", arguments->sigma, "Adversary's Gaussian width")->required();
  command->add_option("--gamma", arguments->gamma, "Gain ratio k_p/k_s (default 1)");
  command->add_option("--kp", arguments->k_p, "Agent's gain (instead of --gamma)");
  command->add_option("--ks", arguments->k_s, "Adversary's gain (default 1)");
  command
      ->add_option("--simulate-from",
                   arguments->simulate_from,
                   "Also integrate the 1-D dynamics from (P0, S0) and report the outcome")
      ->expected(2)
      ->type_name("P0 S0");
  command->add_option("--t-end", arguments->t_end, "End time of --simulate-from (default 1000)");
  command->add_option(
      "--tau-p", arguments->tau_p, "Agent's sensing delay (default 0): p reads s(t - tau_p)");
  command->add_option(
      "--tau-s", arguments->tau_s, "Adversary's sensing delay (default 0): s reads p(t - tau_s)");
  command->add_option("--crossings",
                      arguments->crossings,
                      "Number of Hopf crossing delays tau_n to list (default 3)");
  command->footer(
      "Example:\n"
      "  covgame reduced --interval 0 100 --sigma 20 --gamma 0.5 --simulate-from 40 60\n"
      "  covgame reduced --interval 0 100 --sigma 20 --gamma 2 --tau-p 1.5 --simulate-from 49 50");
  command->callback([arguments] { RunReduced(*arguments); });
}

}  // namespace covgame::cli
