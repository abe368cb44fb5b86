// Running an external program (gnuplot, ffmpeg) and finding it on PATH.
// POSIX fork/exec with the program's stdout and stderr on one pipe.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace covgame::internal {

struct ProcessResult {
  // The program's exit status; 128 + the signal number when a signal ended
  // it; 126 when the child could not enter `cwd`, 127 when it could not
  // execute argv[0].
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};

// Runs argv[0] (a full path) with arguments argv[1..] in `cwd`, stdin from
// /dev/null, and waits for it. `on_line` (optional) sees each output line,
// without its '\n', as it arrives. Throws std::system_error when the pipe or
// the fork cannot be created.
ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const std::filesystem::path& cwd,
                         const std::function<void(const std::string&)>& on_line = nullptr);

// Full path of the executable `program` found on PATH (or `program` itself
// when it holds a '/' and is executable), or empty when there is none.
std::filesystem::path FindProgram(const std::string& program);

// The last `max_lines` non-empty lines of a program's output joined by
// " | ", for a one-line error message.
std::string OutputTail(const std::string& output, int max_lines = 4);

}  // namespace covgame::internal
