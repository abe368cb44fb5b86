// Shared pieces of the libFuzzer targets: invariant checks that abort with a
// message, inputs made of several files, and a scratch directory for the
// readers that take a path.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace covgame::fuzz {

// What the current input is, printed with a broken invariant (set by the
// targets whose input is not text).
inline std::string& Context() {
  static std::string context;
  return context;
}

// A broken invariant is a finding: print what broke and abort, so that
// libFuzzer saves the input as a crash.
[[noreturn]] inline void Fail(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken at %s:%d: %s\n", file, line, what.c_str());
  if (!Context().empty()) std::fprintf(stderr, "input: %s\n", Context().c_str());
  std::abort();
}

#define FUZZ_CHECK(condition, message)                                                       \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      ::covgame::fuzz::Fail(__FILE__, __LINE__, std::string(#condition) + ": " + (message)); \
    }                                                                                        \
  } while (false)

// A number with every digit, for messages.
inline std::string Num(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// An input that stands for several files: the parts are separated by a line
// "%%" ("\n%%\n"). Missing parts are empty; extra separators stay in the last part.
inline std::vector<std::string> SplitParts(std::string_view input, std::size_t count) {
  static constexpr std::string_view kSeparator = "\n%%\n";
  std::vector<std::string> parts;
  while (parts.size() + 1 < count) {
    const std::size_t at = input.find(kSeparator);
    if (at == std::string_view::npos) break;
    parts.emplace_back(input.substr(0, at));
    input.remove_prefix(at + kSeparator.size());
  }
  parts.emplace_back(input);
  parts.resize(count);
  return parts;
}

// A directory of this process's own, removed at exit.
class ScratchDir {
 public:
  ScratchDir() {
    // In memory when the system has /dev/shm: the readers' targets write
    // their files for every input.
    std::error_code error;
    const std::filesystem::path root = std::filesystem::is_directory("/dev/shm", error)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    std::string pattern = (root / "covgame-fuzz-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("covgame fuzz: mkdtemp");
      std::abort();
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Writes `text` to path()/name, or removes that file when `text` is empty
  // and `keep_empty` is false (an absent file is an input, too).
  void Write(const std::string& name, const std::string& text, bool keep_empty = true) const {
    const std::filesystem::path file = path_ / name;
    if (text.empty() && !keep_empty) {
      std::error_code ignored;
      std::filesystem::remove(file, ignored);
      return;
    }
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
      std::perror("covgame fuzz: write");
      std::abort();
    }
  }

 private:
  std::filesystem::path path_;
};

// The scratch directory shared by all inputs of one process.
inline const ScratchDir& Scratch() {
  static const ScratchDir dir;
  return dir;
}

}  // namespace covgame::fuzz
