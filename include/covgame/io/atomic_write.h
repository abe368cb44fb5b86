// Atomic writes of a set of files into a directory: every covgame output
// directory (run, analysis, report) is written through WriteFilesAtomically,
// so a failed command leaves either the complete set or nothing.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace covgame {

// An output directory or file could not be written. The message is one line
// naming the path and the system's reason. Nothing partial is left behind.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Finishes what writers killed in `directory` left: a journal of a dead
// process is rolled back (its previous files restored from their backups,
// files new in its set removed), and temporaries and backups of dead
// processes are removed. WriteFilesAtomically and the run and analysis
// directory readers call it first. Errors are ignored (best effort).
void RecoverInterruptedWrites(const std::string& directory);

// Checks, without creating anything, that WriteFilesAtomically(directory,
// ...) can create or write `directory`: it is a writable directory, or its
// nearest existing ancestor is one. Commands call it before long
// computations so that a bad --out fails at once. Throws OutputError naming
// the path and the reason.
void CheckOutputDirectory(const std::string& directory);

// Writes every (file name, contents) pair into `directory` ("" means the
// current directory), creating it (and its parents) if missing, so that the
// set replaces the previous files of those names as a unit. Each file is
// first written to DIR/.NAME.PID.covgame-tmp and fsync'd; the previous files
// are kept as hard links DIR/.NAME.PID.covgame-old and a journal
// DIR/.covgame-write.PID lists the set while the temporaries are renamed
// into place; removing the journal commits. On any failure the previous set
// is restored, the temporaries are removed, a directory created by this call
// is removed if empty, and OutputError is thrown. A process killed during
// the renames leaves its journal, and RecoverInterruptedWrites restores the
// previous set. SIGINT, SIGTERM and SIGHUP arriving during the call are held
// and re-raised when it returns. Throws std::invalid_argument when a file
// name is not a plain name (empty, ".", "..", or holding '/' or a newline).
void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace covgame
