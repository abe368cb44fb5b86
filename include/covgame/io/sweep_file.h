// Sweep files: a grid or a list of scenario-key values over one base
// scenario (or over the reduced 1-D game), parsed and validated, and the
// scenario of each run built from them. File format: docs/sweeps.md.
//
// Run i is a pure function of the sweep file and i: its key values and its
// random initial positions (seeded from `seed` and i, not from any shared
// generator).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "covgame/dynamics/autonomous_system.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/scenario.h"

namespace covgame {

enum class SweepTask {
  kSimulate,  // integrate each run (Simulate, cycle detection as configured)
  kAnalyze,   // simulate, then Newton, Nash class and gamma scan (equilibrium.h):
              // fills nash_class and hopf_gamma (see RunSweepRun)
  kReduced,   // the reduced 1-D game on an interval (reduced_game.h): no base
              // scenario, keys kReducedSweepKeys; each run integrated with
              // cycle detection, nash_class and hopf_gamma from the closed
              // forms at the midpoint fixed point (see BuildReducedRun)
};

// "simulate", "analyze", "reduced".
const char* ToString(SweepTask task);

// A parsed, validated sweep file.
struct SweepSpec {
  std::string source;     // sweep file name as given
  std::string base_path;  // base scenario, resolved against the sweep file's directory
                          // (empty for task = reduced, which has no base)
  SweepTask task = SweepTask::kSimulate;
  bool detect_cycles = true;
  // keep_runs = true: every run also writes its run directory (trajectory.csv,
  // path.csv, summary.json) as DIR/runs/<index> (SweepRunDirectory), so
  // that any row can be plotted, animated or replayed. Planar tasks only.
  bool keep_runs = false;
  std::uint64_t seed = 0;   // for random initial positions
  ScenarioOverrides fixed;  // [set]: applied to every run
  // Swept keys, in column order, and the value of each key for each run:
  // values[i][k] is key k's value in run i, already formatted as a TOML
  // number. For agents.count / adversaries.count the value is an integer.
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
  std::string base_text;  // contents of the base scenario file
  std::string text;       // contents of the sweep file (for DIR/sweep.toml)

  int size() const { return static_cast<int>(values.size()); }
};

// Parses a sweep file. Throws ScenarioError (one line naming the file, the
// key and the fix) for any invalid input, including a base scenario that
// does not load with the fixed overrides.
SweepSpec LoadSweep(const std::string& path);
SweepSpec ParseSweep(const std::string& toml_text,
                     const std::string& source,
                     const std::string& directory);

// Whether the sweep file at `path` says task = "reduced", read without
// validating the rest (DIR/sweep.toml for `covgame phase`); false when there
// is no such file (e.g. a results.csv written by hand). Throws ScenarioError
// ("PATH: not a sweep file (...); rerun the sweep") when it is not TOML.
bool IsReducedSweepFile(const std::filesystem::path& path);

// The scenario of run `index` (0-based): the base, the fixed and swept
// overrides, and random positions for a team whose count is swept. Throws
// ScenarioError when the run's values are invalid, or when the task is
// reduced (which has no scenario; see BuildReducedRun).
Scenario BuildRunScenario(const SweepSpec& spec, int index);

// ----------------------------------------------------- task = "reduced" --
//
// The reduced 1-D game (reduced_game.h): one agent p and one adversary s on
// the interval [domain.a, domain.b]. A reduced sweep has no `base`; every
// run starts from these defaults, then [set], then the swept keys:
//
//   domain.a, domain.b        interval (default -1, 1)
//   epsilon                   (b - a) / (2 sigma)      } exactly one of the
//   adversaries.sigma         sigma                    } two must be given
//   gamma                     k_p / k_s                } at most one of the
//   agents.gain               k_p                      } two (default gamma 1)
//   adversaries.gain          k_s (default 1)
//   agents.position           p(0) (default a + 0.4 (b - a))
//   adversaries.position      s(0) (default a + 0.6 (b - a))
//   simulation.t_end, simulation.output_dt, simulation.rtol, simulation.atol,
//   simulation.converge_tol   (defaults of ReducedGameSimulationOptions())
//   agents.delay              tau_p >= 0 } the delayed 1-D game (simulation.h);
//   adversaries.delay         tau_s >= 0 } default 0 (no delay)
//
// The keys, in this order.
extern const std::vector<std::string> kReducedSweepKeys;

struct ReducedRun {
  ReducedGameParameters params;  // a, b, sigma, k_p, k_s
  double p0 = 0.0;
  double s0 = 0.0;
  SimulationOptions simulation = ReducedGameSimulationOptions();
  double epsilon() const { return (params.b - params.a) / (2.0 * params.sigma); }
  double gamma() const { return params.k_p / params.k_s; }
};

// The parameters of run `index` of a reduced sweep. Throws ScenarioError
// (naming the key) when a value is invalid, and std::logic_error when the
// task is not reduced.
ReducedRun BuildReducedRun(const SweepSpec& spec, int index);

}  // namespace covgame
