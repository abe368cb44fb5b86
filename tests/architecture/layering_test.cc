// The include graph follows the data path (docs/architecture.md): the groups
//   common -> geometry -> integrals -> game -> dynamics -> analysis -> io -> render
//   -> experiments -> cli
// are ordered upstream to downstream, and a file may include covgame headers
// of its own group or of groups upstream of it, never downstream. Public
// headers include only the standard library, Eigen and other public covgame
// headers (the library's other dependencies are private), and never an
// internal helper. Helpers in src/internal sit below every group: they
// include nothing of covgame beyond common and geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kGroups = {"common",
                                          "geometry",
                                          "integrals",
                                          "game",
                                          "dynamics",
                                          "analysis",
                                          "io",
                                          "render",
                                          "experiments",
                                          "cli"};

std::optional<int> GroupRank(const std::string& group) {
  const auto it = std::find(kGroups.begin(), kGroups.end(), group);
  if (it == kGroups.end()) return std::nullopt;
  return static_cast<int>(it - kGroups.begin());
}

// Where a file sits: its group, and whether it is a public header or an
// internal helper.
struct FileRole {
  std::string group;  // a kGroups name, or "internal"
  bool public_header = false;
};

// One #include line of a file.
struct Include {
  std::string target;  // what is between the quotes or angle brackets
  bool angle = false;  // <...>
};

std::vector<Include> ReadIncludes(const fs::path& file) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<Include> includes;
  std::ifstream in(file);
  std::string line;
  std::smatch match;
  while (std::getline(in, line)) {
    if (std::regex_search(line, match, kInclude)) {
      includes.push_back({match[2].str(), match[1].str() == "<"});
    }
  }
  return includes;
}

// Empty when `include` is allowed in a file of `role`; otherwise why not.
std::string Violation(const FileRole& role, const Include& include) {
  const std::string& target = include.target;
  const bool covgame = target.rfind("covgame/", 0) == 0;
  const bool internal = target.rfind("internal/", 0) == 0;
  if (role.public_header) {
    if (internal) return "a public header includes an internal helper";
    if (include.angle) {
      const bool standard =
          target.find('/') == std::string::npos && target.find('.') == std::string::npos;
      const bool eigen = target.rfind("Eigen/", 0) == 0;
      if (!standard && !eigen) return "a public header includes a private dependency";
      return "";
    }
  }
  if (!covgame) return "";
  const std::string rest = target.substr(std::string("covgame/").size());
  const std::size_t slash = rest.find('/');
  if (slash == std::string::npos) return "a covgame header outside the group folders";
  const std::optional<int> target_rank = GroupRank(rest.substr(0, slash));
  if (!target_rank) return "an unknown group";
  if (role.group == "internal") {
    return *target_rank <= 1 ? "" : "an internal helper includes a covgame group above geometry";
  }
  const std::optional<int> own_rank = GroupRank(role.group);
  if (!own_rank) return "a file outside the groups";
  if (*target_rank > *own_rank) return "an include of a downstream group";
  return "";
}

TEST(LayeringTest, TheRuleRejectsWhatItShould) {
  EXPECT_EQ(Violation({"geometry", true}, {"covgame/render/figures.h", false}),
            "an include of a downstream group");
  EXPECT_EQ(Violation({"game", false}, {"covgame/game/game.h", false}), "");
  EXPECT_EQ(Violation({"render", false}, {"covgame/geometry/types.h", false}), "");
  EXPECT_EQ(Violation({"io", true}, {"nlohmann/json.hpp", true}),
            "a public header includes a private dependency");
  EXPECT_EQ(Violation({"io", true}, {"Eigen/Core", true}), "");
  EXPECT_EQ(Violation({"io", true}, {"vector", true}), "");
  EXPECT_EQ(Violation({"io", true}, {"internal/csv.h", false}),
            "a public header includes an internal helper");
  EXPECT_EQ(Violation({"io", false}, {"internal/csv.h", false}), "");
  EXPECT_EQ(Violation({"dynamics", false}, {"covgame/simulation.h", false}),
            "a covgame header outside the group folders");
  EXPECT_EQ(Violation({"internal", false}, {"covgame/game/game.h", false}),
            "an internal helper includes a covgame group above geometry");
  EXPECT_EQ(Violation({"cli", false}, {"covgame/experiments/sweep.h", false}), "");
  EXPECT_EQ(Violation({"render", false}, {"covgame/common/threads.h", false}), "");
  EXPECT_EQ(Violation({"internal", false}, {"covgame/common/threads.h", false}), "");
  EXPECT_EQ(Violation({"internal", false}, {"covgame/geometry/types.h", false}), "");
  EXPECT_EQ(Violation({"internal", false}, {"covgame/integrals/gaussian_moments.h", false}),
            "an internal helper includes a covgame group above geometry");
  EXPECT_EQ(Violation({"common", true}, {"covgame/geometry/types.h", false}),
            "an include of a downstream group");
}

TEST(LayeringTest, EveryIncludePointsUpstream) {
  const fs::path source = COVGAME_SOURCE_DIR;
  std::vector<std::pair<fs::path, FileRole>> files;
  for (const auto& entry : fs::recursive_directory_iterator(source / "include" / "covgame")) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), source / "include" / "covgame");
    files.push_back({entry.path(), {relative.begin()->string(), true}});
  }
  for (const auto& entry : fs::recursive_directory_iterator(source / "src")) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), source / "src");
    files.push_back({entry.path(), {relative.begin()->string(), false}});
  }
  // The scan must have found the tree (a wrong root would pass vacuously).
  ASSERT_GT(files.size(), 50u);
  int includes_checked = 0;
  for (const auto& [file, role] : files) {
    if (role.group != "internal") {
      EXPECT_TRUE(GroupRank(role.group).has_value()) << file << ": not in a group folder";
    }
    for (const Include& include : ReadIncludes(file)) {
      ++includes_checked;
      const std::string why = Violation(role, include);
      EXPECT_EQ(why, "") << fs::relative(file, source).string() << " includes " << include.target
                         << ": " << why;
    }
  }
  EXPECT_GT(includes_checked, 300);
}

}  // namespace
