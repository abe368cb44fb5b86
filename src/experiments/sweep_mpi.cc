// Distributed sweeps over MPI (sweep.h, RunSweepMpi): rank 0 is the master,
// handing out run indices one at a time to whichever worker asks (dynamic
// load balancing: runs differ in cost by orders of magnitude, e.g. a
// converged run vs one that cycles to t_end) and writing every returned row
// to results.csv. Ranks >= 1 are workers. Every rank parses the sweep file
// itself (the file system is shared), so only indices and rows travel.
//
// Built only with COVGAME_HAVE_MPI (CMake option COVGAME_MPI); otherwise the
// functions below say MPI is unavailable.
#include <cstdlib>
#include <stdexcept>

#include "covgame/experiments/sweep.h"

#ifdef COVGAME_HAVE_MPI
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "covgame/io/run_directory.h"
#include "internal/progress_line.h"
#include "internal/sweep_progress.h"
#endif

namespace covgame {

bool LaunchedUnderMpi() {
  // OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx and PMI launchers
  // (srun, hydra) set PMIX_RANK / PMI_RANK.
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_RANK") != nullptr;
}

#ifndef COVGAME_HAVE_MPI

bool SweepMpiAvailable() { return false; }

SweepSummary RunSweepMpi(const SweepSpec&, const std::string&, const SweepOptions&, bool*) {
  throw std::runtime_error("this covgame was built without MPI (CMake option COVGAME_MPI)");
}

#else

namespace {

// Message tags. Worker -> master: kReady (empty: "give me a run"),
// kResult (a CSV row: "here is one, give me another"), kQuit (the worker was
// cancelled and stops). Master -> worker: kWork (one int, a run index),
// kStop (no more runs).
enum Tag : int { kReady = 1, kResult = 2, kQuit = 3, kWork = 4, kStop = 5 };

// The master polls with MPI_Iprobe and sleeps this long between empty polls,
// so it does not spin a core that a worker could use (OpenMPI's blocking
// receive busy-waits).
constexpr auto kMasterPollInterval = std::chrono::milliseconds(1);

struct MpiSession {
  MpiSession() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) MPI_Init(nullptr, nullptr);
  }
  ~MpiSession() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
};

int RowIndex(const std::string& row) { return std::atoi(row.c_str()); }

SweepSummary Master(const SweepSpec& spec,
                    const std::string& directory,
                    const SweepOptions& options,
                    int world_size) {
  const auto start = std::chrono::steady_clock::now();
  SweepResultsFile file(directory, spec, options.resume);
  SweepSummary summary;
  summary.total = spec.size();
  summary.skipped = file.done_count();
  const std::vector<int> pending = file.Pending();
  std::size_t next = 0;
  int active_workers = world_size - 1;
  bool cancelled = false;
  internal::ProgressLine progress(options.progress);
  const auto show_progress = [&] {
    const int done = summary.skipped + summary.completed;
    progress.Update(summary.total > 0 ? static_cast<double>(done) / summary.total : 1.0,
                    internal::SweepProgressText(
                        done, summary.total, summary.completed, progress.ElapsedSeconds()));
  };
  std::vector<char> buffer;
  while (active_workers > 0) {
    cancelled = cancelled || (options.cancel && options.cancel());
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      show_progress();
      std::this_thread::sleep_for(kMasterPollInterval);
      continue;
    }
    int length = 0;
    MPI_Get_count(&status, MPI_CHAR, &length);
    buffer.resize(static_cast<std::size_t>(length) + 1);
    MPI_Recv(buffer.data(),
             length,
             MPI_CHAR,
             status.MPI_SOURCE,
             status.MPI_TAG,
             MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kQuit) {
      --active_workers;
      continue;
    }
    if (status.MPI_TAG == kResult) {
      const std::string row(buffer.data(), static_cast<std::size_t>(length));
      file.Append(RowIndex(row), row);
      ++summary.completed;
      show_progress();
    }
    if (!cancelled && next < pending.size()) {
      const int index = pending[next++];
      MPI_Send(&index, 1, MPI_INT, status.MPI_SOURCE, kWork, MPI_COMM_WORLD);
    } else {
      MPI_Send(nullptr, 0, MPI_INT, status.MPI_SOURCE, kStop, MPI_COMM_WORLD);
      --active_workers;
    }
  }
  progress.Clear();
  summary.sorted = file.FinishSorted();
  summary.interrupted = !summary.sorted;
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

void Worker(const SweepSpec& spec, const std::string& directory, const SweepOptions& options) {
  MPI_Send(nullptr, 0, MPI_CHAR, 0, kReady, MPI_COMM_WORLD);
  while (true) {
    int index = -1;
    MPI_Status status;
    MPI_Recv(&index, 1, MPI_INT, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    if (status.MPI_TAG == kStop) return;
    const std::optional<SweepRunResult> result =
        RunSweepRun(spec, index, options.cancel, SweepRunDirectory(directory, spec, index));
    if (!result) {
      MPI_Send(nullptr, 0, MPI_CHAR, 0, kQuit, MPI_COMM_WORLD);
      return;
    }
    const std::string row = SweepCsvRow(spec, *result);
    MPI_Send(row.data(), static_cast<int>(row.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
  }
}

}  // namespace

bool SweepMpiAvailable() { return true; }

SweepSummary RunSweepMpi(const SweepSpec& spec,
                         const std::string& directory,
                         const SweepOptions& options,
                         bool* is_writer) {
  MpiSession session;
  int rank = 0;
  int world_size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_size);
  if (is_writer != nullptr) *is_writer = rank == 0;
  if (world_size == 1) return RunSweep(spec, directory, options);
  if (rank != 0) {
    Worker(spec, directory, options);
    return SweepSummary{};
  }
  try {
    return Master(spec, directory, options, world_size);
  } catch (const std::exception& error) {
    // The workers are blocked waiting for the master: take the job down.
    std::fprintf(stderr, "covgame: error: %s\n", error.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  return SweepSummary{};
}

#endif

}  // namespace covgame
