// `covgame sweep SWEEP.toml --out DIR [--resume] [--threads N]`: runs every
// run of a sweep file (format: docs/sweeps.md) and writes DIR/results.csv
// (covgame/experiments/sweep.h). Under mpirun (with an MPI build) the runs are spread
// over the ranks instead of threads. SIGINT stops handing out runs; finished
// rows stay in results.csv, and `--resume` continues. Exit status 130 after
// an interrupt.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "covgame/common/threads.h"
#include "covgame/experiments/sweep.h"
#include "interrupt.h"

namespace covgame::cli {
namespace {

// SetThreadCount's upper bound (covgame/common/threads.h).
constexpr int kMaxThreads = 1024;

struct SweepArguments {
  std::string sweep_path;
  std::string out_dir;
  bool resume = false;
  int threads = 0;
  bool quiet = false;
};

void RunSweepCommand(const SweepArguments& arguments) {
  if (arguments.out_dir.empty()) throw UserError("--out: empty directory name; give --out DIR");
  if (arguments.threads < 0) throw UserError("--threads: must be >= 0 (0: all cores)");
  if (arguments.threads > kMaxThreads) {
    throw UserError("--threads: at most " + std::to_string(kMaxThreads));
  }
  const SweepSpec spec = LoadSweep(arguments.sweep_path);
  SetThreadCount(arguments.threads);

  SweepOptions options;
  options.resume = arguments.resume;
  options.progress = !arguments.quiet;
  options.cancel = InterruptRequested;

  InterruptGuard guard;
  SweepSummary summary;
  bool writer = true;
  if (LaunchedUnderMpi() && SweepMpiAvailable()) {
    summary = RunSweepMpi(spec, arguments.out_dir, options, &writer);
  } else {
    summary = RunSweep(spec, arguments.out_dir, options);
  }
  if (!writer) return;

  if (!arguments.quiet) {
    std::printf("runs:        %d total, %d already done, %d run now\n",
                summary.total,
                summary.skipped,
                summary.completed);
    std::printf("wall time:   %.3f s (%.3f runs/s)\n",
                summary.wall_seconds,
                summary.wall_seconds > 0 ? summary.completed / summary.wall_seconds : 0.0);
    std::printf("results:     %s/results.csv (%s)\n",
                arguments.out_dir.c_str(),
                summary.sorted ? "complete, sorted by index"
                               : "incomplete, completion order; rerun with --resume");
    std::fflush(stdout);
  }
  if (summary.interrupted || InterruptRequested()) SetExitCode(kInterruptedExit);
}

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto arguments = std::make_shared<SweepArguments>();
  CLI::App* command = app.add_subcommand(
      "sweep",
      "Run a grid or list of scenario variants; write DIR/results.csv, one row per run "
      "(runs in parallel; under mpirun, over the ranks). Exit status: 0 done, 130 interrupted");
  command->add_option("SWEEP", arguments->sweep_path, "Sweep file (TOML, see docs/sweeps.md)")
      ->required();
  command->add_option("--out", arguments->out_dir, "Output directory (created if missing)")
      ->required()
      ->type_name("DIR");
  command->add_flag("--resume",
                    arguments->resume,
                    "Continue a sweep: keep DIR/results.csv's rows, run only the missing ones");
  command->add_option("--threads", arguments->threads, "Worker threads (default 0: all cores)")
      ->type_name("N");
  command->add_flag("-q,--quiet", arguments->quiet, "No progress bar and no summary");
  command->footer(
      "Example:\n"
      "  covgame sweep examples/sweep_3v3_gamma_sigma.toml --out out/sweep --threads 2\n"
      "  mpirun -np 4 covgame sweep examples/sweep_3v3_gamma_sigma.toml --out out/sweep");
  command->callback([arguments] { RunSweepCommand(*arguments); });
}

}  // namespace covgame::cli
