// `covgame bifurcate`: bifurcation diagram against gamma = k_p / k_s for a
// 2-D scenario or the reduced 1-D game (library: covgame/analysis/bifurcation.h,
// ComputeBifurcationDiagram and ContinueSeededBranch; covgame/analysis/pipeline.h
// for the 2-D equilibrium).
// Writes DIR/equilibrium_branch.csv, DIR/hopf_points.csv,
// DIR/cycle_branch.csv, DIR/seed_branch.csv (covgame/io/bifurcation_directory.h;
// docs/bifurcation.md documents the columns) and their gnuplot figures
// (covgame/render/bifurcation_figures.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "covgame/analysis/bifurcation.h"
#include "covgame/analysis/periodic_orbit.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/bifurcation_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/render/bifurcation_figures.h"
#include "covgame/render/gnuplot.h"

namespace covgame::cli {
namespace {

struct BifurcateArguments {
  std::string scenario_path;
  bool reduced = false;
  std::vector<double> interval;
  double sigma = 0.0;
  double k_s = 1.0;
  std::string gamma_range;
  std::string out_dir = "bifurcation";
  std::string format = "png,svg";
  int gamma_points = 200;
  int cycle_steps = 60;
  double cycle_span = 0.5;
  double cycle_max_period = 3.0;
  double seed_gamma = 0.0;  // 0: no branch from a simulated cycle
  int seed_points = 30;
  double cycle_rtol = 1e-9;  // 2-D scenarios only
  bool no_plots = false;
  std::vector<std::string> set;
};

// The diagram on stdout: the Hopf points and each cycle branch, point by point.
void PrintDiagram(const BifurcationDiagram& diagram,
                  double gamma_lo,
                  double gamma_hi,
                  const std::optional<double>& closed_form_hopf) {
  std::cout << "hopf points: " << diagram.hopf_points.size() << " in [" << gamma_lo << ", "
            << gamma_hi << "]\n";
  for (const HopfPoint& h : diagram.hopf_points) {
    std::printf("  gamma_H = %.10f  omega = %.6g  T = %.6g  l1 = %.6g (%s)\n",
                h.gamma,
                h.analysis.omega,
                2 * M_PI / h.analysis.omega,
                h.analysis.l1,
                CriticalityName(h.analysis));
  }
  if (closed_form_hopf)
    std::printf("  closed form gamma_hopf = mu4/mu2 - 1 = %.10f\n", *closed_form_hopf);
  for (const CycleBranch& branch : diagram.cycle_branches) {
    std::cout << "cycle branch from Hopf " << branch.hopf_index
              << " (pseudo-arclength): " << branch.points.size() << " orbits, "
              << branch.folds.size() << " fold(s); stop " << branch.stop_reason << "\n";
    for (const CyclePoint& p : branch.points) {
      std::printf(
          "  gamma = %.8f  T = %.8g  amplitude = %.6g (predicted %.6g)  max|mu| = %.6g  "
          "|mu_1 - 1| = %.1e  %s%s%s\n",
          p.gamma,
          p.orbit.period,
          p.orbit.amplitude.maxCoeff(),
          p.predicted_amplitude.maxCoeff(),
          p.orbit.max_nontrivial_modulus,
          p.orbit.trivial_multiplier_error,
          p.orbit.orbitally_stable ? "stable" : "unstable",
          p.fold ? "  FOLD" : "",
          p.stability_change != StabilityChange::kNone
              ? (std::string("  stability change (multiplier through ") +
                 ToString(p.stability_change) + ")")
                    .c_str()
              : "");
    }
  }
}

// The seed simulation's outcome and the branch continued from its cycle.
void PrintSeed(const BifurcationStudy& study, double seed_gamma) {
  if (!study.seed_status) return;
  if (!study.seeded) {
    std::printf("seed:        no cycle detected by simulation at gamma = %g (%s)\n",
                seed_gamma,
                ToString(*study.seed_status));
    return;
  }
  std::printf(
      "seed:        simulated cycle at gamma = %g: T = %.6g\n", seed_gamma, *study.seed_period);
  std::printf("seed branch: towards lower gamma %zu orbits, stop %s: %s\n",
              study.seeded->towards_lower.orbits,
              ToString(study.seeded->towards_lower.status),
              study.seeded->towards_lower.reason.c_str());
  std::printf("             towards higher gamma %zu orbits, stop %s: %s\n",
              study.seeded->towards_higher.orbits,
              ToString(study.seeded->towards_higher.status),
              study.seeded->towards_higher.reason.c_str());
}

void Run(const BifurcateArguments& args) {
  const std::vector<std::string> formats = FigureFormats(args.format);
  const auto [gamma_lo, gamma_hi] = ParseRange("--gamma", args.gamma_range, "0.3:3");
  if (!(args.cycle_max_period > 1.0)) throw UserError("--cycle-max-period must be > 1");
  if (args.seed_points < 1) throw UserError("--seed-points must be >= 1");
  if (args.gamma_points < 2) throw UserError("--points must be >= 2");
  if (args.cycle_steps < 1) throw UserError("--cycle-steps must be >= 1");
  if (!(args.cycle_span > 0.0 && args.cycle_span < 1.0)) {
    throw UserError("--cycle-span must be in (0, 1)");
  }
  if (args.seed_gamma > 0.0 && !(gamma_lo < args.seed_gamma && args.seed_gamma < gamma_hi)) {
    throw UserError("--seed-gamma must lie inside the --gamma range");
  }
  BifurcationStudyOptions options;
  options.gamma_lo = gamma_lo;
  options.gamma_hi = gamma_hi;
  options.gamma_points = args.gamma_points;
  options.cycle_steps = args.cycle_steps;
  options.cycle_span = args.cycle_span;
  options.cycle_max_period = args.cycle_max_period;
  options.seed_gamma = args.seed_gamma;
  options.seed_points = args.seed_points;
  options.cycle_rtol = args.cycle_rtol;
  // Progress on stderr: a 2-D cycle branch takes minutes.
  const auto started = std::chrono::steady_clock::now();
  options.on_point = [started](const ContinuationPoint& p) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::fprintf(stderr,
                 "  [%6.1f s] cycle: gamma = %.6f  T = %.6g  amplitude = %.4g  %s%s\n",
                 elapsed,
                 p.gamma,
                 p.orbit.period,
                 p.orbit.amplitude.maxCoeff(),
                 p.orbit.orbitally_stable ? "stable" : "unstable",
                 p.fold ? "  FOLD" : "");
  };
  BifurcationStudy study;
  std::optional<double> closed_form_hopf;
  if (args.reduced) {
    if (!args.scenario_path.empty()) throw UserError("--reduced takes no SCENARIO file");
    if (args.seed_gamma > 0.0) throw UserError("--seed-gamma needs a 2-D scenario");
    if (args.interval.size() != 2 || !(args.interval[0] < args.interval[1])) {
      throw UserError("--reduced needs --interval A B with A < B");
    }
    if (!(args.sigma > 0.0) || !(args.k_s > 0.0)) {
      throw UserError("--reduced needs --sigma S > 0 (and --ks > 0)");
    }
    const double a = args.interval[0], b = args.interval[1];
    study = StudyReducedGameBifurcation(a, b, args.sigma, args.k_s, options);
    const ReducedGameMidpoint& midpoint = *study.midpoint;
    std::cout << "game:        reduced 1-D on [" << a << ", " << b << "], sigma = " << args.sigma
              << ", epsilon = " << midpoint.epsilon << " (epsilon_c = " << midpoint.epsilon_c
              << ")\n";
    if (midpoint.gamma_hopf > 0.0) closed_form_hopf = midpoint.gamma_hopf;
  } else {
    if (args.scenario_path.empty()) throw UserError("give a SCENARIO file, or --reduced");
    if (!(args.cycle_rtol > 0.0 && args.cycle_rtol < 1e-4)) {
      throw UserError("--cycle-rtol must be in (0, 1e-4)");
    }
    const Scenario scenario = LoadScenario(args.scenario_path, ParseSetArguments(args.set));
    study = StudyGameBifurcation(scenario.params, scenario.initial, scenario.simulation, options);
    const AnalysisResult& analysis = *study.analysis;
    if (!study.equilibrium_found) {
      throw UserError(args.scenario_path + ": no equilibrium found (" + analysis.start_description +
                      "; Newton " + ToString(analysis.newton.status) + ": " +
                      analysis.newton.reason + ")");
    }
    std::cout << "game:        " << args.scenario_path << " (M = " << scenario.initial.M()
              << ", N = " << scenario.initial.N() << "), equilibrium by Newton, residual "
              << analysis.newton.residual << "\n";
  }
  const BifurcationDiagram& diagram = study.diagram;
  const OrbitPayoff& payoff = study.payoff;
  PrintSeed(study, args.seed_gamma);
  const std::vector<ContinuationPoint> seed_points =
      study.seeded ? study.seeded->points : std::vector<ContinuationPoint>{};
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  PrintDiagram(diagram, gamma_lo, gamma_hi, closed_form_hopf);
  std::printf("time:        %.1f s (equilibrium branch, Hopf points, cycle continuation)\n",
              seconds);
  const std::vector<std::pair<std::string, std::string>> csvs = {
      {kEquilibriumBranchFileName, EquilibriumBranchCsv(diagram)},
      {kHopfPointsFileName, HopfPointsCsv(diagram)},
      {kCycleBranchFileName, CycleBranchCsv(diagram, payoff)},
      {kSeedBranchFileName, SeedBranchCsv(seed_points, payoff)}};
  WriteFilesAtomically(args.out_dir, csvs);
  std::cout << "outputs:     " << args.out_dir
            << "/{equilibrium_branch,hopf_points,cycle_branch,seed_branch}.csv\n";
  if (!args.no_plots) {
    try {
      RenderGnuplotFigures(
          BifurcationFigures(diagram, csvs, !seed_points.empty()), args.out_dir, formats);
      std::cout << "figures:     " << args.out_dir
                << "/{equilibrium_branch,cycle_amplitude,cycle_period}.{" << args.format << "}\n";
    } catch (const ExternalToolError& error) {
      throw UserError(std::string("figures not written: ") + error.what() +
                      " (the CSVs are written; use --no-plots to skip figures)");
    }
  }
}

}  // namespace

void AddBifurcateCommand(CLI::App& app) {
  auto args = std::make_shared<BifurcateArguments>();
  CLI::App* command = app.add_subcommand(
      "bifurcate",
      "Bifurcation diagram against gamma: equilibrium stability, Hopf points with "
      "l1, cycle branch with period, amplitude and Floquet multipliers");
  command->add_option("SCENARIO", args->scenario_path, "Scenario file (2-D game)");
  command->add_flag("--reduced", args->reduced, "The reduced 1-D game instead of a scenario");
  command->add_option("--interval", args->interval, "Interval [A, B] of the 1-D game")->expected(2);
  command->add_option("--sigma", args->sigma, "Gaussian width of the 1-D game");
  command->add_option("--ks", args->k_s, "Adversary gain k_s of the 1-D game (default 1)");
  command->add_option("--gamma", args->gamma_range, "gamma range LO:HI")->required();
  command->add_option("--out", args->out_dir, "Output directory (default: bifurcation)");
  AddFormatOption(*command, args->format);
  command->add_option("--points", args->gamma_points, "Equilibrium-branch samples (default 200)");
  command->add_option("--cycle-steps",
                      args->cycle_steps,
                      "Max cycle-branch points (pseudo-arclength steps, folds included; "
                      "default 60)");
  command->add_option("--cycle-span",
                      args->cycle_span,
                      "The cycle branch stops where |gamma - gamma_H| / gamma_H exceeds this "
                      "(default 0.5)");
  command->add_option("--cycle-max-period",
                      args->cycle_max_period,
                      "Stop a cycle branch where T exceeds this multiple of its starting "
                      "period (2 pi / omega at the Hopf point; default 3)");
  command->add_option("--seed-gamma",
                      args->seed_gamma,
                      "Also continue, both ways in gamma, the cycle that a simulation of the "
                      "scenario at this gamma settles on (2-D only; seed_branch.csv)");
  command->add_option("--seed-points",
                      args->seed_points,
                      "Max points of the seeded branch in each direction (default 30)");
  command->add_option("--cycle-rtol",
                      args->cycle_rtol,
                      "Flow tolerance (rtol = atol) of the cycle shooting for a 2-D scenario "
                      "(default 1e-9; the 1-D game always uses 1e-11)");
  command->add_flag("--no-plots", args->no_plots, "Write the CSVs only");
  AddSetOption(*command, args->set);
  command->footer(
      "Examples:\n  covgame bifurcate --reduced --interval -1 1 --sigma 0.5 --gamma 0.3:2 --out "
      "bif1d\n"
      "  covgame bifurcate examples/paper_3v3_gamma3.toml --gamma 0.8:3 --out bif3v3");
  command->callback([args]() { Run(*args); });
}

}  // namespace covgame::cli
