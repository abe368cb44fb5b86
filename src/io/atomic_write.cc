// Atomic multi-file writes (covgame/io/atomic_write.h).
//
// A set of files replaces the previous set as a unit by a small journal:
//   1. every new file is written to DIR/.NAME.PID.covgame-tmp and fsync'd;
//   2. every existing DIR/NAME is hard-linked to DIR/.NAME.PID.covgame-old;
//   3. the journal DIR/.covgame-write.PID (the names, one a line) is written
//      and fsync'd, with the directory;
//   4. the temporaries are renamed over the targets, the directory fsync'd;
//   5. the journal is removed (the commit point), then the backups.
// A failure in 4 rolls back from the backups. A process killed in 4 leaves
// its journal behind; RecoverInterruptedWrites (run before every write and
// by the readers) then restores the previous set from the backups, so
// readers see either the old set or the new one, never a mix.
#include "covgame/io/atomic_write.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "atomic_write_hooks.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTemporarySuffix = ".covgame-tmp";
constexpr const char* kBackupSuffix = ".covgame-old";
constexpr const char* kJournalPrefix = ".covgame-write.";

internal::RenameFunction& RenameHook() {
  static internal::RenameFunction hook;
  return hook;
}

int Rename(const fs::path& from, const fs::path& to) {
  if (RenameHook()) return RenameHook()(from.c_str(), to.c_str());
  return ::rename(from.c_str(), to.c_str());
}

std::string Tagged(const std::string& name, long pid, const char* suffix) {
  return "." + name + "." + std::to_string(pid) + suffix;
}

bool WriteAll(int fd, const std::string& contents) {
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// Writes `contents` to `path` and fsyncs it; returns false and sets `reason`
// on failure.
bool WriteDurably(const fs::path& path, const std::string& contents, std::string& reason) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    reason = std::strerror(errno);
    return false;
  }
  const bool ok = WriteAll(fd, contents) && ::fsync(fd) == 0;
  const int saved = errno;
  const bool closed = ::close(fd) == 0;
  if (!ok || !closed) {
    reason = std::strerror(ok ? errno : saved);
    return false;
  }
  return true;
}

void FsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: some file systems refuse fsync on directories
  ::close(fd);
}

bool ProcessAlive(long pid) { return pid == ::getpid() || ::kill(pid, 0) == 0 || errno == EPERM; }

// The pid in ".NAME.PID.SUFFIX" (or "PREFIXPID"), or -1.
long TagPid(const std::string& file, const std::string& suffix) {
  if (file.size() <= suffix.size() ||
      file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return -1;
  }
  const std::string stem = file.substr(0, file.size() - suffix.size());
  const std::size_t dot = stem.rfind('.');
  if (dot == std::string::npos || dot + 1 == stem.size()) return -1;
  long pid = 0;
  for (std::size_t k = dot + 1; k < stem.size(); ++k) {
    if (stem[k] < '0' || stem[k] > '9') return -1;
    pid = pid * 10 + (stem[k] - '0');
  }
  return pid;
}

// SIGINT, SIGTERM and SIGHUP held back while a set is written: each is
// recorded and re-raised, under the previous disposition, once the write is
// complete, so an interrupt never leaves a half-replaced set (and never
// kills the run whose outputs are being written).
volatile std::sig_atomic_t deferred_signal = 0;
extern "C" void RecordSignal(int signal) { deferred_signal = signal; }

class DeferredSignals {
 public:
  DeferredSignals() {
    struct sigaction record {};
    record.sa_handler = RecordSignal;
    sigemptyset(&record.sa_mask);
    for (std::size_t k = 0; k < kCount; ++k) ::sigaction(kSignals[k], &record, &previous_[k]);
  }
  ~DeferredSignals() {
    for (std::size_t k = 0; k < kCount; ++k) ::sigaction(kSignals[k], &previous_[k], nullptr);
    const int signal = deferred_signal;
    deferred_signal = 0;
    if (signal != 0) ::raise(signal);
  }
  DeferredSignals(const DeferredSignals&) = delete;
  DeferredSignals& operator=(const DeferredSignals&) = delete;

 private:
  static constexpr std::size_t kCount = 3;
  static constexpr int kSignals[kCount] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction previous_[kCount] {};
};

}  // namespace

namespace internal {
void SetRenameFunctionForTesting(RenameFunction rename) { RenameHook() = std::move(rename); }
}  // namespace internal

void RecoverInterruptedWrites(const std::string& directory) {
  const fs::path dir(directory.empty() ? "." : directory);
  std::error_code error;
  if (!fs::is_directory(dir, error)) return;
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(dir, error)) entries.push_back(entry.path());
  for (const fs::path& path : entries) {
    const std::string file = path.filename().string();
    // A journal of a dead writer: roll its set back.
    if (file.rfind(kJournalPrefix, 0) == 0) {
      const std::string pid_text = file.substr(std::strlen(kJournalPrefix));
      char* end = nullptr;
      const long pid = std::strtol(pid_text.c_str(), &end, 10);
      if (pid_text.empty() || *end != '\0' || ProcessAlive(pid)) continue;
      std::ifstream in(path);
      for (std::string name; std::getline(in, name);) {
        if (name.empty() || name.find('/') != std::string::npos) continue;
        const fs::path backup = dir / Tagged(name, pid, kBackupSuffix);
        if (fs::exists(fs::symlink_status(backup, error))) {
          ::rename(backup.c_str(), (dir / name).c_str());
        } else {
          fs::remove(dir / name, error);  // new in the interrupted set
        }
        fs::remove(dir / Tagged(name, pid, kTemporarySuffix), error);
      }
      FsyncDirectory(dir);
      fs::remove(path, error);
    }
  }
  // Temporaries and backups of dead writers without a journal: before step 3
  // (nothing was replaced) or after step 5 began (the new set is complete).
  for (const fs::path& path : entries) {
    const std::string file = path.filename().string();
    for (const char* suffix : {kTemporarySuffix, kBackupSuffix}) {
      const long pid = TagPid(file, suffix);
      if (pid > 0 && !ProcessAlive(pid)) fs::remove(path, error);
    }
  }
}

void CheckOutputDirectory(const std::string& directory) {
  std::error_code error;
  fs::path path = fs::absolute(directory.empty() ? "." : directory, error);
  if (error) throw OutputError(directory + ": cannot resolve path: " + error.message());
  // The nearest existing ancestor (the directory itself if it exists).
  while (!path.empty() && !fs::exists(fs::symlink_status(path, error))) {
    if (path == path.parent_path()) break;
    path = path.parent_path();
  }
  if (!fs::is_directory(path, error)) {
    throw OutputError(directory + ": cannot create directory: " + path.string() +
                      " is not a directory; choose another --out");
  }
  if (::access(path.c_str(), W_OK | X_OK) != 0) {
    throw OutputError(directory + ": cannot write: " + path.string() + ": " + std::strerror(errno) +
                      "; choose another --out");
  }
}

void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files) {
  const fs::path dir(directory.empty() ? "." : directory);
  for (const auto& [name, contents] : files) {
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." ||
        name.find('\n') != std::string::npos) {
      throw std::invalid_argument("WriteFilesAtomically: '" + name + "' is not a plain file name");
    }
  }
  const DeferredSignals deferred;
  const long pid = ::getpid();

  // Create the directory, remembering the first ancestor we created so a
  // failure can remove what this call made.
  std::error_code error;
  fs::path first_created;
  {
    fs::path missing = fs::absolute(dir, error);
    if (error) throw OutputError(directory + ": cannot resolve path: " + error.message());
    while (!missing.empty() && !fs::exists(missing, error)) {
      first_created = missing;
      missing = missing.parent_path();
    }
  }
  fs::create_directories(dir, error);
  if (error) {
    throw OutputError(directory + ": cannot create directory: " + error.message());
  }
  if (!fs::is_directory(dir, error)) {
    throw OutputError(directory + ": is not a directory");
  }
  RecoverInterruptedWrites(dir.string());

  const fs::path journal = dir / (kJournalPrefix + std::to_string(pid));
  std::vector<fs::path> temporaries;
  std::vector<std::pair<fs::path, fs::path>> backups;  // (target, backup)
  std::vector<fs::path> renamed;
  auto fail = [&](const std::string& message) {
    std::error_code ignored;
    for (const fs::path& path : temporaries) fs::remove(path, ignored);
    // Put the previous set back: targets replaced by this call get their
    // backup, targets new in this call are removed.
    for (const fs::path& target : renamed) {
      bool restored = false;
      for (const auto& [old_target, backup] : backups) {
        if (old_target == target) restored = ::rename(backup.c_str(), target.c_str()) == 0;
      }
      if (!restored) fs::remove(target, ignored);
    }
    for (const auto& [target, backup] : backups) fs::remove(backup, ignored);
    fs::remove(journal, ignored);
    FsyncDirectory(dir);
    if (!first_created.empty()) {
      // Removes only empty directories, innermost first.
      for (fs::path path = fs::absolute(dir, ignored); !path.empty(); path = path.parent_path()) {
        if (!fs::remove(path, ignored)) break;  // not empty, or error: stop
        if (path == first_created) break;
      }
    }
    throw OutputError(message);
  };

  for (const auto& [name, contents] : files) {
    const fs::path temporary = dir / Tagged(name, pid, kTemporarySuffix);
    temporaries.push_back(temporary);
    std::string reason;
    if (!WriteDurably(temporary, contents, reason)) {
      fail((dir / name).string() + ": cannot write: " + reason);
    }
  }
  std::string journal_text;
  for (const auto& [name, contents] : files) {
    const fs::path target = dir / name;
    journal_text += name + "\n";
    if (!fs::is_regular_file(fs::symlink_status(target, error))) continue;
    const fs::path backup = dir / Tagged(name, pid, kBackupSuffix);
    fs::remove(backup, error);
    if (::link(target.c_str(), backup.c_str()) != 0) {
      fail(target.string() + ": cannot keep the previous version: " + std::strerror(errno));
    }
    backups.emplace_back(target, backup);
  }
  std::string reason;
  if (!WriteDurably(journal, journal_text, reason)) {
    fail(journal.string() + ": cannot write: " + reason);
  }
  FsyncDirectory(dir);
  for (std::size_t k = 0; k < files.size(); ++k) {
    const fs::path target = dir / files[k].first;
    if (Rename(temporaries[k], target) != 0) {
      fail(target.string() + ": cannot write: " + std::strerror(errno));
    }
    renamed.push_back(target);
  }
  FsyncDirectory(dir);
  fs::remove(journal, error);  // the commit point
  FsyncDirectory(dir);
  for (const auto& [target, backup] : backups) fs::remove(backup, error);
}

}  // namespace covgame
