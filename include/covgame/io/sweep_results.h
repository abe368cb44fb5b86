// A sweep's results: DIR/results.csv, one row per finished run, and
// DIR/sweep.toml, the copy of the sweep file it came from. The writer (with
// resume) and the reader live here. File format: docs/sweeps.md.
//
// Row order. While a sweep runs, rows are appended in completion order, each
// one written with a single write() and fsync()ed. When every run of the sweep
// has a row, results.csv is rewritten sorted by run index (write to a
// temporary, fsync, rename), so a completed sweep's file is byte-identical
// whatever the thread or rank count. An interrupted sweep leaves its rows in
// completion order; resume reads them, drops a truncated last line, and
// lists the missing indices.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "covgame/io/sweep_file.h"

namespace covgame {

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

  const std::vector<bool>& done() const;
  // The indices not done yet, in increasing order.
  std::vector<int> Pending() const;
  int done_count() const;
  // Appends one row with one write() and fsync()s. Not thread-safe: callers
  // serialise. Throws OutputError. A row whose index is already done is
  // ignored.
  void Append(int index, const std::string& row);
  // When every index is done: rewrites the file sorted by index, atomically.
  // Returns whether it did.
  bool FinishSorted();
  std::string path() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A results.csv that cannot be read; the message names the file and the fix.
class SweepResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads SWEEP_DIR/results.csv (complete or not) for `covgame phase`: the
// header, then one row at a time; empty lines are skipped.
class SweepResultsReader {
 public:
  // Opens the file and reads its header, which must start with "index".
  // Throws SweepResultsError naming the file (missing, or not a results
  // header).
  explicit SweepResultsReader(const std::filesystem::path& sweep_dir);
  ~SweepResultsReader();
  SweepResultsReader(const SweepResultsReader&) = delete;
  SweepResultsReader& operator=(const SweepResultsReader&) = delete;

  const std::filesystem::path& path() const;
  const std::vector<std::string>& header() const;
  // Column of `name` in the header, if any.
  std::optional<std::size_t> Column(const std::string& name) const;
  // The next row's fields (as many as the header's). False at the end.
  // Throws SweepResultsError for a row of another length (a truncated line).
  bool Next(std::vector<std::string>& fields);
  // Line number (1-based) of the row Next returned last.
  int line_number() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace covgame
