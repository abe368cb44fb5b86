// Files the renderers write before their outputs appear: a hidden sibling
// of a target (same directory, hence same file system, so rename() into
// place is atomic), a scratch directory removed on scope exit, and plain
// text files.
#pragma once

#include <filesystem>
#include <string>

namespace covgame::internal {

// DIR/.NAME.tmpPID for target DIR/NAME: hidden, and distinct per process.
std::filesystem::path TemporarySibling(const std::filesystem::path& target);

// A fresh directory TMPDIR/PREFIXXXXXXX (mkdtemp), removed with its contents
// when the object goes out of scope. Throws std::runtime_error when it
// cannot be created.
class TemporaryDirectory {
 public:
  explicit TemporaryDirectory(const std::string& prefix);
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `text` to `path`, replacing it. Throws std::runtime_error
// "PATH: cannot write" on failure.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

// The bytes of `path`. Throws std::runtime_error "PATH: cannot read" on
// failure.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace covgame::internal
