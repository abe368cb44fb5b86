// Parameter sweeps: many runs of one base scenario over a grid or a list of
// scenario-key values, written to DIR/results.csv one row per finished run.
// File format and commands: docs/sweeps.md.
//
// Determinism. Run i is a pure function of the sweep file and i: its key
// values, its random initial positions (seeded from `seed` and i, not from
// any shared generator) and a single-threaded simulation. So a row does not
// depend on the thread count, the MPI rank count, or the order runs finish.
//
// Row order. While a sweep runs, rows are appended in completion order, each
// one written with a single write() and fsync()ed. When every run of the sweep
// has a row, results.csv is rewritten sorted by run index (write to a
// temporary, fsync, rename), so a completed sweep's file is byte-identical
// whatever the thread or rank count. An interrupted sweep leaves its rows in
// completion order; `--resume` reads them, drops a truncated last line, and
// runs only the missing indices.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/dynamics/simulation.h"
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

// One finished run.
struct SweepRunResult {
  int index = 0;
  std::string status;  // SimulationStatus string, or "invalid" (bad values)
  std::string reason;
  double t_final = 0.0;
  std::optional<double> period;
  std::optional<double> amplitude_max;  // largest coordinate amplitude of the cycle
  std::optional<double> H_min, H_max;   // over the cycle
  std::optional<double> final_H;
  long field_evaluations = 0;
  // Analysis columns (task = analyze; empty for simulate): the Nash class
  // (ToString(NashClass)) of the equilibrium found by Newton from the run's
  // final state (converged) or its tail mean (otherwise), and the first
  // gamma of AnalysisOptions' default scan where a complex pair crosses the
  // imaginary axis (empty when there is none). No equilibrium: both empty,
  // `reason` says why.
  // Task reduced: the class of the midpoint fixed point p = s = (a + b)/2 in
  // closed form (local_nash iff H_ss = mu4 - mu2 < 0, i.e. epsilon <
  // epsilon_c; not_nash if H_ss > 0), and hopf_gamma = gamma_H(epsilon) =
  // mu4/mu2 - 1 when it is positive (epsilon > epsilon_c), for every run.
  std::string nash_class;
  std::optional<double> hopf_gamma;
};

// Runs run `index` of the sweep. Never throws for an outcome of the run (an
// invalid value gives status "invalid"). `cancel` is polled by the
// integrator; a cancelled run returns nullopt and must not be recorded.
std::optional<SweepRunResult> RunSweepRun(const SweepSpec& spec,
                                          int index,
                                          const std::function<bool()>& cancel = nullptr);

// results.csv header: "index,<keys...>,status,t_final,period,amplitude_max,
// H_min,H_max,final_H,field_evaluations,nash_class,hopf_gamma,reason".
std::string SweepCsvHeader(const SweepSpec& spec);
// One row (ending in '\n'); numbers in shortest round-trip form; the reason
// CSV-quoted.
std::string SweepCsvRow(const SweepSpec& spec, const SweepRunResult& result);

// File names inside a sweep directory: the results table and the copy of
// the sweep file (with `base` made absolute) that `covgame phase` reads.
inline constexpr const char* kSweepResultsName = "results.csv";
inline constexpr const char* kSweepCopyName = "sweep.toml";

// The append-only result file DIR/results.csv. The constructor also writes
// DIR/sweep.toml, the sweep file with its `base` made absolute (so it loads
// from DIR; `covgame phase` reads fixed key values from it).
class SweepResultsFile {
 public:
  // Creates DIR and the file with its header. With resume, an existing file
  // is read: its header must match, a truncated last line is cut off, and
  // the indices of its complete rows are returned by done(). Without resume,
  // an existing non-empty results.csv is an error. Throws OutputError (I/O)
  // or ScenarioError (header mismatch, corrupt rows).
  SweepResultsFile(const std::string& directory, const SweepSpec& spec, bool resume);
  ~SweepResultsFile();
  SweepResultsFile(const SweepResultsFile&) = delete;
  SweepResultsFile& operator=(const SweepResultsFile&) = delete;

  const std::vector<bool>& done() const { return done_; }
  // The indices not done yet, in increasing order.
  std::vector<int> Pending() const;
  int done_count() const { return done_count_; }
  // Appends one row with one write() and fsync()s. Not thread-safe: callers
  // serialise. Throws OutputError. A row whose index is already done is
  // ignored.
  void Append(int index, const std::string& row);
  // When every index is done: rewrites the file sorted by index, atomically.
  // Returns whether it did.
  bool FinishSorted();
  std::string path() const { return path_; }

 private:
  std::string path_;
  std::string header_;
  int fd_ = -1;
  std::vector<bool> done_;
  std::vector<std::string> rows_;  // by index, for the sorted rewrite
  int done_count_ = 0;
};

struct SweepOptions {
  int threads = 0;  // 0: std::thread::hardware_concurrency()
  bool resume = false;
  bool progress = false;  // progress bar with ETA on stderr (if a terminal)
  // Polled between runs and inside them; when true no new run starts and the
  // running ones are abandoned (not recorded).
  std::function<bool()> cancel;
};

struct SweepSummary {
  int total = 0;
  int skipped = 0;    // already in results.csv (resume)
  int completed = 0;  // run by this call
  bool interrupted = false;
  bool sorted = false;  // results.csv rewritten sorted by index
  double wall_seconds = 0.0;
};

// Runs every missing run of `spec` on a std::thread pool, writing
// DIR/results.csv as described above. Throws OutputError / ScenarioError.
SweepSummary RunSweep(const SweepSpec& spec,
                      const std::string& directory,
                      const SweepOptions& options);

// MPI (sweep_mpi.cc): whether this build has MPI, and whether the process was
// started by an MPI launcher (OpenMPI / PMIx / PMI environment variables).
bool SweepMpiAvailable();
bool LaunchedUnderMpi();
// Rank 0 hands out run indices on request (dynamic load balancing) and
// writes results.csv; ranks >= 1 run them and send back rows. Must be called
// by every rank; initialises and finalises MPI. The returned summary is
// meaningful on rank 0 (`is_writer`). Throws std::runtime_error when MPI is
// not built in.
SweepSummary RunSweepMpi(const SweepSpec& spec,
                         const std::string& directory,
                         const SweepOptions& options,
                         bool* is_writer);

// Progress line "\r[=====>   ] 42/100 runs  3.1 runs/s  ETA 0:18" on stderr,
// redrawn at most 10 times per second; silent unless enabled and stderr is a
// terminal.
class SweepProgress {
 public:
  SweepProgress(bool enabled, int total, int already_done);
  ~SweepProgress();
  SweepProgress(const SweepProgress&) = delete;
  SweepProgress& operator=(const SweepProgress&) = delete;
  // `done_now`: runs finished by this invocation so far.
  void Update(int done_now);
  void Clear();

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  int total_;
  int already_done_;
  Clock::time_point started_;
  Clock::time_point last_redraw_{};
  bool shown_ = false;
  int width_ = 0;
};

}  // namespace covgame
