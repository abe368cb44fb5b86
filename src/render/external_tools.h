// gnuplot and ffmpeg as the renderers call them (not installed): found on
// PATH, run through internal/subprocess.h, failures as ExternalToolError
// (covgame/render/gnuplot.h).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "internal/subprocess.h"

namespace covgame::internal {

// Full path of `program` on PATH. Throws ExternalToolError saying to run
// scripts/setup.sh or install `debian_package` when it is missing.
std::filesystem::path RequireProgram(const std::string& program, const std::string& debian_package);

// RunProcess, with a failure to start the program (pipe, fork) as
// ExternalToolError. The exit code is the caller's to check.
ProcessResult RunExternal(const std::vector<std::string>& argv,
                          const std::filesystem::path& cwd,
                          const std::function<void(const std::string&)>& on_line = nullptr);

// Runs `gnuplot SCRIPT` (script's file name) in `cwd`. Throws
// ExternalToolError "gnuplot failed on SCRIPT: <its last output lines>" when
// gnuplot exits non-zero.
void RunGnuplot(const std::filesystem::path& gnuplot,
                const std::filesystem::path& script,
                const std::filesystem::path& cwd,
                const std::function<void(const std::string&)>& on_line = nullptr);

}  // namespace covgame::internal
