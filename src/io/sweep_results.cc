// Sweep results (io/sweep_results.h): results.csv with resume and its
// sorted rewrite, the sweep copy, and the reader of `covgame phase`.
#include "covgame/io/sweep_results.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "covgame/io/run_directory.h"
#include "internal/csv.h"
#include "internal/number_format.h"
#include "sweep_text.h"

namespace covgame {
namespace fs = std::filesystem;
namespace {

std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

// Splits one CSV line (no trailing newline) into fields; double-quoted fields

// A field of results.csv: on one line, CSV-quoted when it needs it.
std::string CsvQuote(const std::string& text) { return internal::CsvField(OneLine(text)); }

std::string SystemError(int error) { return std::strerror(error); }

// Writes all of `data` to fd (retrying short writes and EINTR).
bool WriteAll(int fd, const std::string& data) {
  std::size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    written += static_cast<std::size_t>(n);
  }
  return true;
}

void FsyncDirectory(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// DIR/sweep.toml: the sweep file with `base` made absolute, so that the copy
// loads from DIR (`covgame phase` reads it for keys that are not columns).
// Written to a temporary and renamed.
void WriteSweepCopy(const std::string& directory, const SweepSpec& spec) {
  if (spec.text.empty()) return;
  toml::table root;
  try {
    root = toml::parse(spec.text, spec.source);
  } catch (const toml::parse_error&) {
    return;  // cannot happen for a spec that ParseSweep accepted
  }
  if (!spec.base_path.empty()) {
    root.insert_or_assign("base", fs::absolute(spec.base_path).lexically_normal().string());
  }
  std::ostringstream text;
  text << "# Copy of " << spec.source << " written by covgame sweep (base made absolute).\n"
       << root << "\n";
  const fs::path target = fs::path(directory) / kSweepCopyName;
  const std::string temporary =
      (fs::path(directory) / ("." + std::string(kSweepCopyName) + ".tmp")).string();
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 || !WriteAll(fd, text.str()) || ::fsync(fd) != 0) {
    const int saved = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw OutputError(temporary + ": cannot write: " + SystemError(saved));
  }
  ::close(fd);
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    throw OutputError(target.string() + ": cannot replace: " + SystemError(saved));
  }
}

}  // namespace

std::string SweepCsvHeader(const SweepSpec& spec) {
  std::string header = "index";
  for (const std::string& key : spec.keys) header += "," + key;
  header +=
      ",status,t_final,period,amplitude_max,H_min,H_max,final_H,field_evaluations,nash_class,"
      "hopf_gamma,reason\n";
  return header;
}

std::string SweepCsvRow(const SweepSpec& spec, const SweepRunResult& result) {
  auto optional = [](const std::optional<double>& v) {
    return v ? internal::FormatShortest(*v) : std::string();
  };
  std::string row = std::to_string(result.index);
  for (const std::string& value : spec.values.at(static_cast<std::size_t>(result.index))) {
    row += "," + value;
  }
  row += "," + result.status;
  row += "," + internal::FormatShortest(result.t_final);
  row += "," + optional(result.period);
  row += "," + optional(result.amplitude_max);
  row += "," + optional(result.H_min);
  row += "," + optional(result.H_max);
  row += "," + optional(result.final_H);
  row += "," + std::to_string(result.field_evaluations);
  row += "," + CsvQuote(result.nash_class);
  row += "," + optional(result.hopf_gamma);
  row += "," + CsvQuote(result.reason);
  return row + "\n";
}

// ----------------------------------------------------------- results.csv --

struct SweepResultsFile::State {
  std::string path;
  std::string header;
  int fd = -1;
  std::vector<bool> done;
  std::vector<std::string> rows;  // by index, for the sorted rewrite
  int done_count = 0;
};

SweepResultsFile::SweepResultsFile(const std::string& directory, const SweepSpec& spec, bool resume)
    : state_(std::make_unique<State>()) {
  State& st = *state_;
  st.header = SweepCsvHeader(spec);
  st.done.assign(static_cast<std::size_t>(spec.size()), false);
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw OutputError(directory + ": cannot create directory: " + error.message());
  st.path = (fs::path(directory) / kSweepResultsName).string();
  st.rows.assign(static_cast<std::size_t>(spec.size()), std::string());

  std::string existing;
  if (fs::exists(st.path, error)) existing = internal::ReadSweepText(st.path, "results");
  if (!existing.empty() && !resume) {
    throw OutputError(st.path + ": exists; pass --resume to continue that sweep, or remove it");
  }
  // Complete lines only: a run killed mid-write leaves a last line without
  // its '\n', which is dropped (its run is redone).
  const std::size_t complete =
      existing.rfind('\n') == std::string::npos ? 0 : existing.rfind('\n') + 1;
  std::size_t keep = complete;
  if (complete > 0) {
    const std::size_t header_end = existing.find('\n') + 1;
    if (existing.compare(0, header_end, st.header) != 0) {
      throw ScenarioError(st.path +
                          ": its header differs from this sweep's columns; it belongs "
                          "to another sweep: use another --out or remove it");
    }
    std::vector<std::string> fields;
    std::size_t line_start = header_end;
    int line_number = 2;
    const std::size_t columns =
        static_cast<std::size_t>(std::count(st.header.begin(), st.header.end(), ',')) + 1;
    while (line_start < complete) {
      const std::size_t line_end = existing.find('\n', line_start);
      const std::string line = existing.substr(line_start, line_end - line_start);
      int index = -1;
      const bool ok =
          internal::ParseCsvRecord(line, fields) && fields.size() == columns &&
          std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), index).ec ==
              std::errc() &&
          index >= 0 && index < spec.size();
      if (!ok) {
        throw ScenarioError(st.path + ": line " + std::to_string(line_number) +
                            " is not a result row of this sweep; remove that line and resume");
      }
      for (std::size_t k = 0; k < spec.keys.size(); ++k) {
        if (fields[1 + k] != spec.values[static_cast<std::size_t>(index)][k]) {
          throw ScenarioError(st.path + ": line " + std::to_string(line_number) + ": run " +
                              std::to_string(index) + " has " + spec.keys[k] + " = " +
                              fields[1 + k] + " but the sweep file now gives " +
                              spec.values[static_cast<std::size_t>(index)][k] +
                              "; the sweep file changed: use another --out");
        }
      }
      if (!st.done[static_cast<std::size_t>(index)]) {
        st.done[static_cast<std::size_t>(index)] = true;
        st.rows[static_cast<std::size_t>(index)] = line + "\n";
        ++st.done_count;
      }
      line_start = line_end + 1;
      ++line_number;
    }
  }

  st.fd = ::open(st.path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (st.fd < 0) throw OutputError(st.path + ": cannot open: " + SystemError(errno));
  if (::ftruncate(st.fd, static_cast<off_t>(keep)) != 0 || ::lseek(st.fd, 0, SEEK_END) < 0 ||
      (keep == 0 && !WriteAll(st.fd, st.header)) || ::fsync(st.fd) != 0) {
    const int saved = errno;
    ::close(st.fd);
    st.fd = -1;
    throw OutputError(st.path + ": cannot write: " + SystemError(saved));
  }
  WriteSweepCopy(directory, spec);
  FsyncDirectory(directory);
}

SweepResultsFile::~SweepResultsFile() {
  State& st = *state_;
  if (st.fd >= 0) ::close(st.fd);
}

void SweepResultsFile::Append(int index, const std::string& row) {
  State& st = *state_;
  if (st.done.at(static_cast<std::size_t>(index))) return;
  if (st.fd < 0 || !WriteAll(st.fd, row) || ::fsync(st.fd) != 0) {
    throw OutputError(st.path + ": cannot write: " + SystemError(errno));
  }
  st.done[static_cast<std::size_t>(index)] = true;
  st.rows[static_cast<std::size_t>(index)] = row;
  ++st.done_count;
}

bool SweepResultsFile::FinishSorted() {
  State& st = *state_;
  if (st.done_count != static_cast<int>(st.done.size())) return false;
  std::string contents = st.header;
  for (const std::string& row : st.rows) contents += row;
  const fs::path target(st.path);
  const std::string temporary =
      (target.parent_path() / ("." + target.filename().string() + ".tmp")).string();
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 || !WriteAll(fd, contents) || ::fsync(fd) != 0) {
    const int saved = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw OutputError(temporary + ": cannot write: " + SystemError(saved));
  }
  ::close(fd);
  if (::rename(temporary.c_str(), st.path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    throw OutputError(st.path + ": cannot replace: " + SystemError(saved));
  }
  FsyncDirectory(target.parent_path().string());
  if (st.fd >= 0) ::close(st.fd);
  st.fd = -1;
  return true;
}

const std::vector<bool>& SweepResultsFile::done() const { return state_->done; }

int SweepResultsFile::done_count() const { return state_->done_count; }

std::string SweepResultsFile::path() const { return state_->path; }

std::vector<int> SweepResultsFile::Pending() const {
  const State& st = *state_;
  std::vector<int> pending;
  for (std::size_t i = 0; i < st.done.size(); ++i) {
    if (!st.done[i]) pending.push_back(static_cast<int>(i));
  }
  return pending;
}

// ---------------------------------------------------------------- reader --

struct SweepResultsReader::State {
  fs::path path;
  std::ifstream in;
  std::vector<std::string> header;
  std::map<std::string, std::size_t> column;
  int line_number = 1;
};

SweepResultsReader::SweepResultsReader(const fs::path& sweep_dir)
    : state_(std::make_unique<State>()) {
  State& st = *state_;
  st.path = sweep_dir / kSweepResultsName;
  st.in.open(st.path, std::ios::binary);
  if (!st.in) {
    throw SweepResultsError(st.path.string() +
                            ": cannot read; give the --out directory of a "
                            "finished `covgame sweep`");
  }
  std::string line;
  if (!std::getline(st.in, line) || !internal::ParseCsvRecord(line, st.header) ||
      st.header.front() != "index") {
    throw SweepResultsError(st.path.string() + ": line 1 is not a sweep results header");
  }
  for (std::size_t k = 0; k < st.header.size(); ++k) st.column[st.header[k]] = k;
}

SweepResultsReader::~SweepResultsReader() = default;

const fs::path& SweepResultsReader::path() const { return state_->path; }

const std::vector<std::string>& SweepResultsReader::header() const { return state_->header; }

std::optional<std::size_t> SweepResultsReader::Column(const std::string& name) const {
  const auto it = state_->column.find(name);
  if (it == state_->column.end()) return std::nullopt;
  return it->second;
}

bool SweepResultsReader::Next(std::vector<std::string>& fields) {
  State& st = *state_;
  std::string line;
  while (std::getline(st.in, line)) {
    ++st.line_number;
    if (line.empty()) continue;
    const bool parsed = internal::ParseCsvRecord(line, fields);
    if (!parsed || fields.size() != st.header.size()) {
      throw SweepResultsError(st.path.string() + ": line " + std::to_string(st.line_number) +
                              " has " +
                              (parsed ? std::to_string(fields.size()) : std::string("malformed")) +
                              " fields, the header " + std::to_string(st.header.size()) +
                              " (truncated? finish it with --resume)");
    }
    return true;
  }
  return false;
}

int SweepResultsReader::line_number() const { return state_->line_number; }

}  // namespace covgame
