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

// Writes every (file name, contents) pair into `directory` ("" means the
// current directory), creating it (and its parents) if missing. Each file is
// first written to DIR/.NAME.tmp; only when all temporaries are complete are
// they renamed into place. On any failure the temporaries are removed, files
// already renamed by this call are removed, a directory created by this call
// is removed if empty, and OutputError is thrown. Throws
// std::invalid_argument when a file name is not a plain name (empty, ".",
// "..", or holding '/').
void WriteFilesAtomically(const std::string& directory,
                          const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace covgame
