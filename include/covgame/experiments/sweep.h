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

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/io/sweep_file.h"
#include "covgame/io/sweep_results.h"

namespace covgame {

// Runs run `index` of the sweep. Never throws for an outcome of the run (an
// invalid value gives status "invalid"). `cancel` is polled by the
// integrator; a cancelled run returns nullopt and must not be recorded.
// With spec.keep_runs and a non-empty `run_directory`, the run's simulation
// is also written there as a run directory (WriteSimulationOutputs,
// run_directory.h: atomic, so an interrupted sweep leaves whole directories
// only); writing it may throw OutputError. An invalid run writes none.
std::optional<SweepRunResult> RunSweepRun(const SweepSpec& spec,
                                          int index,
                                          const std::function<bool()>& cancel = nullptr,
                                          const std::string& run_directory = {});

// Where run `index` of a keep_runs sweep writing into `sweep_directory`
// keeps its run: sweep_directory/runs/<index>, the index zero-padded to the
// width of the sweep's last index, so that the directories sort by index.
std::string SweepRunDirectory(const std::string& sweep_directory, const SweepSpec& spec, int index);

// Runs go ThreadCount() at a time (covgame/common/threads.h), each one
// single-threaded inside; results do not depend on the count.
struct SweepOptions {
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

// Runs every missing run of `spec` on the thread pool, writing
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

}  // namespace covgame
