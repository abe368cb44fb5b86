// External programs (internal/subprocess.h).
#include "internal/subprocess.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <system_error>

namespace covgame::internal {

namespace fs = std::filesystem;

ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const fs::path& cwd,
                         const std::function<void(const std::string&)>& on_line) {
  std::vector<char*> c_argv;
  for (const std::string& arg : argv) c_argv.push_back(const_cast<char*>(arg.c_str()));
  c_argv.push_back(nullptr);
  const std::string cwd_string = cwd.string();

  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) throw std::system_error(errno, std::generic_category(), "pipe failed");
  const pid_t pid = fork();
  if (pid < 0) {
    const int fork_errno = errno;
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    throw std::system_error(fork_errno, std::generic_category(), "fork failed");
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    dup2(pipe_fd[1], STDOUT_FILENO);
    dup2(pipe_fd[1], STDERR_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    if (chdir(cwd_string.c_str()) != 0) _exit(126);
    execv(c_argv[0], c_argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  ProcessResult result;
  std::string pending;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(pipe_fd[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    result.output.append(buffer, static_cast<size_t>(n));
    if (on_line) {
      pending.append(buffer, static_cast<size_t>(n));
      size_t newline;
      while ((newline = pending.find('\n')) != std::string::npos) {
        on_line(pending.substr(0, newline));
        pending.erase(0, newline + 1);
      }
    }
  }
  close(pipe_fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

fs::path FindProgram(const std::string& program) {
  if (program.find('/') != std::string::npos) {
    return access(program.c_str(), X_OK) == 0 ? fs::path(program) : fs::path();
  }
  const char* path_env = std::getenv("PATH");
  std::istringstream dirs(path_env ? path_env : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir.assign(1, '.');
    const fs::path candidate = fs::path(dir) / program;
    std::error_code error;
    if (fs::is_regular_file(candidate, error) && access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return {};
}

std::string OutputTail(const std::string& output, int max_lines) {
  std::vector<std::string> lines;
  std::istringstream stream(output);
  std::string line;
  while (std::getline(stream, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  std::string tail;
  const int first = std::max(0, static_cast<int>(lines.size()) - max_lines);
  for (int k = first; k < static_cast<int>(lines.size()); ++k) {
    if (!tail.empty()) tail += " | ";
    tail += lines[k];
  }
  return tail;
}

}  // namespace covgame::internal
