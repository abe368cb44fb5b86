// Parameter sweeps (sweep.h): sweep-file parsing, per-run scenarios with
// seeded random teams, the append-only results.csv with resume, and the
// std::thread worker pool.
#include "covgame/experiments/sweep.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "covgame/analysis/pipeline.h"
#include "covgame/dynamics/cycle_detection.h"
#include "covgame/dynamics/ode_integrator.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"
#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/io/run_directory.h"

namespace covgame {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAgentsCount = "agents.count";
constexpr const char* kAdversariesCount = "adversaries.count";
// Largest sweep accepted: a grid this large is almost certainly a typo
// (and its value table would not fit comfortably in memory).
constexpr long kMaxRuns = 10'000'000;
// Largest team drawn at random.
constexpr long kMaxTeamSize = 10'000;
// Random draws per position before giving up (rejection sampling in the
// domain's bounding box; a convex polygon fills at least a few percent of
// it unless it is a sliver).
constexpr int kMaxDrawsPerPoint = 100'000;

std::string FormatNumber(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) return "nan";
  return std::string(buffer, end);
}

std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

[[noreturn]] void Fail(const std::string& source,
                       const std::string& key,
                       const std::string& what,
                       const std::string& fix) {
  throw ScenarioError(source + ": " + key + ": " + OneLine(what) + "; " + OneLine(fix));
}

// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): a tiny generator whose output is fixed by its
// seed on every platform, unlike std::uniform_real_distribution.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

// Seed of run `index`, team `team` (0 agents, 1 adversaries): distinct
// streams for distinct (seed, index, team), independent of any other run.
std::uint64_t RunSeed(std::uint64_t seed, int index, int team) {
  SplitMix64 mix(seed);
  std::uint64_t h = mix.Next();
  SplitMix64 mix_index(h ^
                       (static_cast<std::uint64_t>(index) * 2 + static_cast<std::uint64_t>(team)));
  return mix_index.Next();
}

Points RandomTeam(const ConvexPolygon& domain,
                  int count,
                  std::uint64_t seed,
                  bool distinct,
                  const std::string& key) {
  Vec2 lo = domain.vertices()[0];
  Vec2 hi = lo;
  for (const Vec2& v : domain.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Keep random sites clear of coincidence: the scenario validator's gap.
  const double min_gap = kCoincidentSiteTolerance * domain.diameter();
  SplitMix64 rng(seed);
  Points team;
  for (int k = 0; k < count; ++k) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDrawsPerPoint && !placed; ++draw) {
      const Vec2 q(lo.x() + (hi.x() - lo.x()) * rng.Uniform(),
                   lo.y() + (hi.y() - lo.y()) * rng.Uniform());
      if (!domain.Contains(q)) continue;
      bool clear = true;
      for (const Vec2& other : team) clear = clear && (!distinct || (q - other).norm() > min_gap);
      if (!clear) continue;
      team.push_back(q);
      placed = true;
    }
    if (!placed) {
      throw ScenarioError(key + ": could not place " + std::to_string(count) +
                          " random points in the domain; use a fatter domain or fewer points");
    }
  }
  return team;
}

// Sweep values: a number, or a list of numbers, or {from, to, count}.
std::vector<std::string> ValueList(const toml::node& node,
                                   const std::string& source,
                                   const std::string& key,
                                   bool allow_scalar) {
  auto number = [&](const toml::node& item, const std::string& where) {
    if (item.is_integer()) return std::to_string(*item.value<std::int64_t>());
    if (item.is_floating_point()) {
      const double v = *item.value<double>();
      if (!std::isfinite(v)) Fail(source, where, "must be finite", "write a finite number");
      return FormatNumber(v);
    }
    Fail(source, where, "expected a number", "write a number such as 1.5");
  };
  std::vector<std::string> out;
  if (const toml::array* list = node.as_array()) {
    for (std::size_t k = 0; k < list->size(); ++k) {
      out.push_back(number(*list->get(k), key + "[" + std::to_string(k) + "]"));
    }
    if (out.empty()) Fail(source, key, "empty list", "give at least one value");
    return out;
  }
  if (const toml::table* range = node.as_table()) {
    const toml::node* from = range->get("from");
    const toml::node* to = range->get("to");
    const toml::node* count = range->get("count");
    if (from == nullptr || to == nullptr || count == nullptr || range->size() != 3 ||
        !count->is_integer()) {
      Fail(source,
           key,
           "a range must be {from = A, to = B, count = N}",
           "write e.g. { from = 0.5, to = 3.0, count = 11 }");
    }
    const double a = std::stod(number(*from, key + ".from"));
    const double b = std::stod(number(*to, key + ".to"));
    const std::int64_t n = *count->value<std::int64_t>();
    if (n < 1 || n > kMaxRuns) Fail(source, key + ".count", "must be >= 1", "give a count >= 1");
    for (std::int64_t k = 0; k < n; ++k) {
      // Inclusive linspace; the end points are exact.
      const double v =
          n == 1 ? a
                 : (k == n - 1 ? b
                               : a + (b - a) * static_cast<double>(k) / static_cast<double>(n - 1));
      out.push_back(FormatNumber(v));
    }
    return out;
  }
  if (allow_scalar) {
    out.push_back(number(node, key));
    return out;
  }
  Fail(source,
       key,
       "expected a list of values or a range",
       "write [v1, v2, ...] or { from = A, to = B, count = N }");
}

// Flattens nested tables into dotted keys: [grid] agents.gain = [..] and
// [grid] "agents.gain" = [..] both give "agents.gain". A range table
// {from, to, count} is a leaf.
void Flatten(const toml::table& table,
             const std::string& prefix,
             std::map<std::string, const toml::node*>& out) {
  for (auto&& [key, node] : table) {
    const std::string name =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    const toml::table* sub = node.as_table();
    if (sub != nullptr && sub->get("from") == nullptr) {
      Flatten(*sub, name, out);
    } else {
      out[name] = &node;
    }
  }
}

bool IsCountKey(const std::string& key) { return key == kAgentsCount || key == kAdversariesCount; }

std::string ReadText(const std::string& path, const std::string& what) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    throw ScenarioError(path + ": cannot read " + what + ": not a file; check the path");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ScenarioError(path + ": cannot read " + what + "; check the file");
  return text.str();
}

// Splits one CSV line (no trailing newline) into fields; double-quoted fields
// may contain commas and doubled quotes. Returns false on a malformed quote.
bool SplitCsv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"') {
        if (k + 1 < line.size() && line[k + 1] == '"') {
          field += '"';
          ++k;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"') {
      if (!field.empty()) return false;
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  if (quoted) return false;
  fields.push_back(field);
  return true;
}

std::string CsvQuote(const std::string& text) {
  const std::string line = OneLine(text);
  if (line.find_first_of(",\"") == std::string::npos) return line;
  std::string out = "\"";
  for (char c : line) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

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

// ---------------------------------------------------------------- parsing --

SweepSpec ParseSweep(const std::string& toml_text,
                     const std::string& source,
                     const std::string& directory) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& error) {
    throw ScenarioError(source + ": line " + std::to_string(error.source().begin.line) + ": " +
                        OneLine(std::string(error.description())) + "; fix the TOML syntax there");
  }
  static const std::set<std::string> kTopKeys = {
      "base", "task", "detect_cycles", "seed", "set", "grid", "runs"};
  for (auto&& [key, node] : root) {
    if (kTopKeys.count(std::string(key.str())) == 0) {
      Fail(source,
           std::string(key.str()),
           "unknown key",
           "a sweep file has base, task, detect_cycles, seed, [set], [grid] or [[runs]]");
    }
  }

  SweepSpec spec;
  spec.source = source;
  spec.text = toml_text;
  if (const toml::node* task = root.get("task")) {
    const std::string name = task->value<std::string>().value_or("");
    if (name == "simulate") {
      spec.task = SweepTask::kSimulate;
    } else if (name == "analyze") {
      spec.task = SweepTask::kAnalyze;
    } else if (name == "reduced") {
      spec.task = SweepTask::kReduced;
    } else {
      Fail(source,
           "task",
           "must be \"simulate\", \"analyze\" or \"reduced\"",
           "write task = \"simulate\"");
    }
  }
  const bool reduced = spec.task == SweepTask::kReduced;
  const toml::node* base = root.get("base");
  if (reduced) {
    if (base != nullptr) {
      Fail(source,
           "base",
           "task = \"reduced\" runs the 1-D game and has no base scenario",
           "remove base; set domain.a, domain.b, epsilon (or adversaries.sigma), gamma in "
           "[set] or [grid]");
    }
  } else {
    if (base == nullptr || !base->is_string()) {
      Fail(source,
           "base",
           "missing or not a string",
           "add base = \"scenario.toml\" (path relative to the sweep file)");
    }
    fs::path base_path(*base->value<std::string>());
    if (base_path.is_relative()) base_path = fs::path(directory) / base_path;
    spec.base_path = base_path.lexically_normal().string();
    spec.base_text = ReadText(spec.base_path, "base scenario");
  }
  if (const toml::node* detect = root.get("detect_cycles")) {
    if (!detect->is_boolean())
      Fail(source, "detect_cycles", "not a boolean", "write true or false");
    spec.detect_cycles = *detect->value<bool>();
  }
  if (const toml::node* seed = root.get("seed")) {
    if (!seed->is_integer() || *seed->value<std::int64_t>() < 0) {
      Fail(source, "seed", "must be an integer >= 0", "write e.g. seed = 1");
    }
    spec.seed = static_cast<std::uint64_t>(*seed->value<std::int64_t>());
  }
  if (const toml::node* fixed = root.get("set")) {
    if (!fixed->is_table()) Fail(source, "set", "not a table", "write a [set] section");
    std::map<std::string, const toml::node*> flat;
    Flatten(*fixed->as_table(), "", flat);
    for (const auto& [key, node] : flat) {
      if (IsCountKey(key))
        Fail(source, "set." + key, "team counts are swept keys", "move it to [grid]");
      spec.fixed.emplace_back(key, ValueList(*node, source, "set." + key, true).at(0));
    }
  }

  const toml::node* grid = root.get("grid");
  const toml::node* runs = root.get("runs");
  if ((grid == nullptr) == (runs == nullptr)) {
    Fail(source,
         grid ? "runs" : "grid",
         grid ? "both [grid] and [[runs]] given" : "no runs",
         "give either a [grid] table or a list of [[runs]] tables");
  }
  if (grid != nullptr) {
    if (!grid->is_table()) Fail(source, "grid", "not a table", "write a [grid] section");
    std::map<std::string, const toml::node*> flat;
    Flatten(*grid->as_table(), "", flat);
    if (flat.empty()) Fail(source, "grid", "empty", "give at least one key = [values]");
    std::vector<std::vector<std::string>> axes;
    long total = 1;
    for (const auto& [key, node] : flat) {
      spec.keys.push_back(key);
      axes.push_back(ValueList(*node, source, "grid." + key, false));
      total *= static_cast<long>(axes.back().size());
      if (total > kMaxRuns) Fail(source, "grid", "more than 10^7 runs", "use a coarser grid");
    }
    // Cartesian product, keys in sorted order, the last key varying fastest.
    for (long i = 0; i < total; ++i) {
      std::vector<std::string> row(axes.size());
      long rest = i;
      for (std::size_t k = axes.size(); k-- > 0;) {
        const long n = static_cast<long>(axes[k].size());
        row[k] = axes[k][static_cast<std::size_t>(rest % n)];
        rest /= n;
      }
      spec.values.push_back(std::move(row));
    }
  } else {
    const toml::array* list = runs->as_array();
    if (list == nullptr || list->empty() || !list->is_array_of_tables()) {
      Fail(source, "runs", "expected a list of tables", "write one [[runs]] section per run");
    }
    for (std::size_t r = 0; r < list->size(); ++r) {
      std::map<std::string, const toml::node*> flat;
      Flatten(*list->get(r)->as_table(), "", flat);
      std::vector<std::string> keys;
      std::vector<std::string> row;
      for (const auto& [key, node] : flat) {
        keys.push_back(key);
        row.push_back(
            ValueList(*node, source, "runs[" + std::to_string(r) + "]." + key, true).at(0));
      }
      if (r == 0) spec.keys = keys;
      if (keys != spec.keys) {
        Fail(source,
             "runs[" + std::to_string(r) + "]",
             "sets different keys from runs[0]",
             "give every run the same keys");
      }
      spec.values.push_back(std::move(row));
    }
  }
  for (const std::string& key : spec.keys) {
    if (IsCountKey(key)) {
      for (std::size_t r = 0; r < spec.values.size(); ++r) {
        const std::size_t k = static_cast<std::size_t>(
            std::find(spec.keys.begin(), spec.keys.end(), key) - spec.keys.begin());
        const std::string& v = spec.values[r][k];
        long count = 0;
        const auto [end, error] = std::from_chars(v.data(), v.data() + v.size(), count);
        if (error != std::errc() || end != v.data() + v.size() || count < 1 ||
            count > kMaxTeamSize) {
          Fail(source, key, "value " + v + " is not a team size", "give integers from 1 to 10000");
        }
      }
    }
  }
  if (reduced) {
    // Unknown keys are reported once, by name, before the per-run checks.
    const auto check_key = [&](const std::string& key, const std::string& where) {
      if (std::find(kReducedSweepKeys.begin(), kReducedSweepKeys.end(), key) ==
          kReducedSweepKeys.end()) {
        std::string known;
        for (const std::string& k : kReducedSweepKeys) known += (known.empty() ? "" : ", ") + k;
        Fail(source, where + key, "not a key of task = \"reduced\"", "use one of " + known);
      }
    };
    for (const auto& [key, value] : spec.fixed) check_key(key, "set.");
    for (const std::string& key : spec.keys) check_key(key, grid != nullptr ? "grid." : "runs.");
  }
  // Every run must give a valid scenario: report a bad value now, naming the
  // run, rather than as a failed row later.
  for (int i = 0; i < spec.size(); ++i) {
    try {
      if (reduced) {
        BuildReducedRun(spec, i);
      } else {
        BuildRunScenario(spec, i);
      }
    } catch (const ScenarioError& error) {
      throw ScenarioError(source + ": run " + std::to_string(i) + ": " + error.what());
    }
  }
  return spec;
}

SweepSpec LoadSweep(const std::string& path) {
  const std::string text = ReadText(path, "sweep file");
  std::string directory = fs::path(path).parent_path().string();
  if (directory.empty()) directory = ".";
  return ParseSweep(text, path, directory);
}

Scenario BuildRunScenario(const SweepSpec& spec, int index) {
  if (index < 0 || index >= spec.size()) {
    throw std::out_of_range("BuildRunScenario: run " + std::to_string(index) + " of " +
                            std::to_string(spec.size()));
  }
  if (spec.task == SweepTask::kReduced) {
    throw ScenarioError(spec.source +
                        ": task = \"reduced\" runs the 1-D game, which has no "
                        "planar scenario");
  }
  ScenarioOverrides overrides = spec.fixed;
  int agents = 0;
  int adversaries = 0;
  for (std::size_t k = 0; k < spec.keys.size(); ++k) {
    const std::string& key = spec.keys[k];
    const std::string& value = spec.values[static_cast<std::size_t>(index)][k];
    if (key == kAgentsCount) {
      agents = std::stoi(value);
    } else if (key == kAdversariesCount) {
      adversaries = std::stoi(value);
    } else {
      overrides.emplace_back(key, value);
    }
  }
  Scenario scenario = ParseScenario(spec.base_text, spec.base_path, overrides);
  const ConvexPolygon& domain = scenario.params.domain;
  if (agents > 0) {
    scenario.initial.p =
        RandomTeam(domain, agents, RunSeed(spec.seed, index, 0), true, kAgentsCount);
  }
  if (adversaries > 0) {
    std::vector<double>& sigma = scenario.params.sigma;
    const bool uniform =
        std::all_of(sigma.begin(), sigma.end(), [&](double s) { return s == sigma.front(); });
    if (!uniform) {
      throw ScenarioError(std::string(kAdversariesCount) +
                          ": the base scenario gives one sigma per adversary; give a single "
                          "adversaries.sigma (in the base or in [set]) to sweep the count");
    }
    sigma.assign(static_cast<std::size_t>(adversaries), sigma.front());
    scenario.initial.s =
        RandomTeam(domain, adversaries, RunSeed(spec.seed, index, 1), false, kAdversariesCount);
  }
  return scenario;
}

// ---------------------------------------------------------------- reduced --

const std::vector<std::string> kReducedSweepKeys = {"domain.a",
                                                    "domain.b",
                                                    "epsilon",
                                                    "adversaries.sigma",
                                                    "gamma",
                                                    "agents.gain",
                                                    "adversaries.gain",
                                                    "agents.position",
                                                    "adversaries.position",
                                                    "simulation.t_end",
                                                    "simulation.output_dt",
                                                    "simulation.rtol",
                                                    "simulation.atol",
                                                    "simulation.converge_tol"};

const char* ToString(SweepTask task) {
  switch (task) {
    case SweepTask::kSimulate:
      return "simulate";
    case SweepTask::kAnalyze:
      return "analyze";
    case SweepTask::kReduced:
      return "reduced";
  }
  return "simulate";
}

ReducedRun BuildReducedRun(const SweepSpec& spec, int index) {
  if (spec.task != SweepTask::kReduced) {
    throw std::logic_error("BuildReducedRun: the sweep's task is not reduced");
  }
  if (index < 0 || index >= spec.size()) {
    throw std::out_of_range("BuildReducedRun: run " + std::to_string(index) + " of " +
                            std::to_string(spec.size()));
  }
  // Fixed values first, then the swept ones (a swept key overrides [set]).
  std::map<std::string, double> value;
  const auto put = [&](const std::string& key, const std::string& text) {
    double v = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
      throw ScenarioError(key + ": '" + text + "' is not a finite number; write a number");
    }
    value[key] = v;
  };
  for (const auto& [key, text] : spec.fixed) put(key, text);
  for (std::size_t k = 0; k < spec.keys.size(); ++k) {
    put(spec.keys[k], spec.values[static_cast<std::size_t>(index)][k]);
  }
  const auto get = [&](const char* key, double fallback) {
    const auto it = value.find(key);
    return it == value.end() ? fallback : it->second;
  };
  const auto positive = [&](const char* key, double v) {
    if (!(v > 0.0)) throw ScenarioError(std::string(key) + ": must be > 0; give a positive number");
    return v;
  };

  ReducedRun run;
  run.params.a = get("domain.a", -1.0);
  run.params.b = get("domain.b", 1.0);
  if (!(run.params.a < run.params.b)) {
    throw ScenarioError(
        "domain.a, domain.b: need a < b; give an interval with domain.a < domain.b");
  }
  const double length = run.params.b - run.params.a;
  const bool has_epsilon = value.count("epsilon") != 0;
  const bool has_sigma = value.count("adversaries.sigma") != 0;
  if (has_epsilon == has_sigma) {
    throw ScenarioError(std::string("epsilon, adversaries.sigma: ") +
                        (has_epsilon ? "both given" : "neither given") +
                        "; give exactly one of them (epsilon = (b - a) / (2 sigma))");
  }
  run.params.sigma = has_sigma ? positive("adversaries.sigma", value["adversaries.sigma"])
                               : length / (2.0 * positive("epsilon", value["epsilon"]));
  run.params.k_s = positive("adversaries.gain", get("adversaries.gain", 1.0));
  if (value.count("gamma") != 0 && value.count("agents.gain") != 0) {
    throw ScenarioError("gamma, agents.gain: both given; give one of them (gamma = k_p / k_s)");
  }
  run.params.k_p = value.count("agents.gain") != 0
                       ? positive("agents.gain", value["agents.gain"])
                       : positive("gamma", get("gamma", 1.0)) * run.params.k_s;
  if (!std::isfinite(run.params.sigma) || !std::isfinite(run.params.k_p)) {
    throw ScenarioError(
        "epsilon / gamma: the derived sigma or k_p is not finite; use moderate values");
  }
  run.p0 = get("agents.position", run.params.a + 0.4 * length);
  run.s0 = get("adversaries.position", run.params.a + 0.6 * length);
  SimulationOptions& sim = run.simulation;
  sim.t_end = positive("simulation.t_end", get("simulation.t_end", sim.t_end));
  sim.output_dt = positive("simulation.output_dt", get("simulation.output_dt", sim.output_dt));
  sim.rtol = positive("simulation.rtol", get("simulation.rtol", sim.rtol));
  sim.atol = positive("simulation.atol", get("simulation.atol", sim.atol));
  sim.convergence_tol = get("simulation.converge_tol", sim.convergence_tol);
  if (!(sim.convergence_tol >= 0.0)) {
    throw ScenarioError("simulation.converge_tol: must be >= 0 (0 disables the test)");
  }
  return run;
}

// ------------------------------------------------------------------- runs --

namespace {

// Fraction of the trajectory's samples, at its end, averaged into the Newton
// start of a run that did not converge: the last quarter holds several
// periods of a cycle on the paper's cases, so the average sits near the
// cycle's centre, i.e. near the (unstable) equilibrium it surrounds.
constexpr double kTailFraction = 0.25;

std::optional<GameState> TailMean(const SimulationResult& run, int M, int N) {
  const std::size_t count = run.samples.size();
  if (count == 0) return std::nullopt;
  const std::size_t tail = std::max<std::size_t>(
      1, static_cast<std::size_t>(kTailFraction * static_cast<double>(count)));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(run.final_state.Flatten().size());
  for (std::size_t k = count - tail; k < count; ++k) sum += run.samples[k].x;
  return GameState::Unflatten(sum / static_cast<double>(tail), M, N);
}

// Task "analyze": the equilibrium the run points at, its Nash class and the
// first Hopf crossing of the gamma scan (equilibrium.h). The Newton start is
// the final state of a converged run; otherwise the tail mean of the
// trajectory, then the final state. The gamma scan uses AnalysisOptions'
// default range. An equilibrium that Newton does not find leaves nash_class
// and hopf_gamma empty and says why in `reason`.
void AnalyzeRun(const Scenario& scenario, const SimulationResult& run, SweepRunResult& result) {
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  std::vector<GameState> starts;
  if (run.status != SimulationStatus::kConverged) {
    if (std::optional<GameState> mean = TailMean(run, M, N)) starts.push_back(*mean);
  }
  starts.push_back(run.final_state);
  AnalysisResult analysis;
  try {
    for (const GameState& start : starts) {
      analysis = AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, start);
      if (analysis.newton.status == NewtonStatus::kConverged) break;
    }
  } catch (const std::invalid_argument& error) {  // e.g. a start without a partition
    const std::string why = std::string("analysis: ") + error.what();
    result.reason = result.reason.empty() ? why : result.reason + "; " + why;
    return;
  }
  if (analysis.newton.status != NewtonStatus::kConverged || !analysis.nash) {
    const std::string why = std::string("analysis: Newton ") + ToString(analysis.newton.status) +
                            (analysis.newton.reason.empty() ? "" : ": " + analysis.newton.reason);
    result.reason = result.reason.empty() ? why : result.reason + "; " + why;
    return;
  }
  result.nash_class = ToString(analysis.nash->nash);
  for (const Bifurcation& crossing : analysis.scan.bifurcations) {
    if (crossing.type == "hopf") {
      result.hopf_gamma = crossing.gamma;
      break;
    }
  }
}

// A converged reduced run farther than this fraction of the interval from
// the midpoint has found another equilibrium than the one nash_class and
// hopf_gamma describe; `reason` says so. (At converge_tol 1e-9 the distance
// is ~1e-8; this only catches a different fixed point.)
constexpr double kMidpointDistanceFraction = 1e-3;

void AppendReason(SweepRunResult& result, const std::string& why) {
  result.reason = result.reason.empty() ? why : result.reason + "; " + why;
}

// Task "reduced": the 1-D game integrated by Dormand-Prince (the same
// integrator and stopping rules as Simulate) with the
// samples fed to a CycleDetector, as Simulate does with detect_cycles; then
// the closed-form midpoint analysis (AnalyzeReducedGame).
std::optional<SweepRunResult> RunReducedRun(const SweepSpec& spec,
                                            int index,
                                            const std::function<bool()>& cancel) {
  SweepRunResult result;
  result.index = index;
  ReducedRun run;
  try {
    run = BuildReducedRun(spec, index);
  } catch (const ScenarioError& error) {
    result.status = "invalid";
    result.reason = error.what();
    return result;
  }
  const ReducedGameParameters& params = run.params;
  OdeOptions ode;
  ode.t_start = 0.0;
  ode.t_end = run.simulation.t_end;
  ode.output_dt = run.simulation.output_dt;
  ode.rtol = run.simulation.rtol;
  ode.atol = run.simulation.atol;
  ode.convergence_tol = run.simulation.convergence_tol;
  const OdeField field = [&params](double /*t*/, const OdeVector& x, OdeVector& dxdt) {
    Eigen::Vector2d f;
    try {
      f = ReducedGameField(params, x[0], x[1]);
    } catch (const std::domain_error& error) {  // mass underflow: s far outside [a, b]
      throw std::invalid_argument(error.what());
    }
    dxdt[0] = f[0];
    dxdt[1] = f[1];
  };
  const auto payoff = [&params](double p, double s) {
    return EvaluateReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s, p, s).H;
  };
  CycleDetector detector;
  bool cycle_confirmed = false;
  const OdeSampleObserver on_sample = [&](double t, const OdeVector& x) {
    if (!spec.detect_cycles || cycle_confirmed) return;
    double H = 0.0;
    try {
      H = payoff(x[0], x[1]);
    } catch (const std::domain_error& error) {
      throw std::invalid_argument(error.what());
    }
    cycle_confirmed = detector.Add(t, Eigen::Vector2d(x[0], x[1]), H);
  };
  const OdeStepObserver on_step = [&](double /*t*/) {
    return cycle_confirmed || (cancel && cancel());
  };
  const OdeSummary summary =
      IntegrateDormandPrince(field, OdeVector{run.p0, run.s0}, ode, on_sample, on_step);
  SimulationStatus status = SimulationStatus::kFailed;
  switch (summary.status) {
    case OdeStatus::kConverged:
      status = SimulationStatus::kConverged;
      break;
    case OdeStatus::kTEnd:
      status = SimulationStatus::kTEnd;
      break;
    case OdeStatus::kFailed:
      status = SimulationStatus::kFailed;
      break;
    case OdeStatus::kInterrupted:
      status = SimulationStatus::kInterrupted;
      break;
  }
  if (cycle_confirmed &&
      (summary.status == OdeStatus::kInterrupted || summary.status == OdeStatus::kTEnd)) {
    status = SimulationStatus::kPeriodic;  // as in Simulate
  }
  if (status == SimulationStatus::kInterrupted) return std::nullopt;
  result.status = ToString(status);
  result.reason = summary.reason;
  result.t_final = summary.t_final;
  result.field_evaluations = summary.field_evaluations;
  if (status == SimulationStatus::kPeriodic) {
    const DetectedCycle& orbit = *detector.orbit();
    result.period = orbit.period;
    result.amplitude_max = orbit.amplitude.maxCoeff();
    result.H_min = orbit.H_min;
    result.H_max = orbit.H_max;
  }
  const double p = summary.x_final.at(0);
  const double s = summary.x_final.at(1);
  try {
    result.final_H = payoff(p, s);
  } catch (const std::exception&) {
    result.final_H.reset();  // the Gaussian mass in [a, b] underflowed (status failed)
  }
  const ReducedGameMidpoint midpoint =
      AnalyzeReducedGame(params.a, params.b, params.sigma, params.k_p, params.k_s);
  const double h_ss = midpoint.hessian(1, 1);
  result.nash_class = h_ss < 0.0 ? "local_nash" : (h_ss > 0.0 ? "not_nash" : "degenerate");
  if (midpoint.gamma_hopf > 0.0) result.hopf_gamma = midpoint.gamma_hopf;
  const double middle = 0.5 * (params.a + params.b);
  const double distance = std::max(std::abs(p - middle), std::abs(s - middle));
  if (status == SimulationStatus::kConverged &&
      distance > kMidpointDistanceFraction * (params.b - params.a)) {
    AppendReason(result,
                 "converged at (" + FormatNumber(p) + ", " + FormatNumber(s) +
                     "), not at the midpoint that nash_class and hopf_gamma describe");
  }
  return result;
}

}  // namespace

std::optional<SweepRunResult> RunSweepRun(const SweepSpec& spec,
                                          int index,
                                          const std::function<bool()>& cancel) {
  if (spec.task == SweepTask::kReduced) return RunReducedRun(spec, index, cancel);
  SweepRunResult result;
  result.index = index;
  std::optional<Scenario> built;
  try {
    built = BuildRunScenario(spec, index);
  } catch (const ScenarioError& error) {
    result.status = "invalid";
    result.reason = error.what();
    return result;
  }
  const Scenario& scenario = *built;
  SimulationOptions options = scenario.simulation;
  options.progress = false;
  options.detect_cycles = spec.detect_cycles;
  options.sample_payoff = false;  // rows need H only on a detected cycle
  const SimulationResult run = Simulate(scenario.params, scenario.initial, options, cancel);
  if (run.status == SimulationStatus::kInterrupted) return std::nullopt;
  result.status = ToString(run.status);
  result.reason = run.reason;
  result.t_final = run.t_final;
  result.field_evaluations = run.field_evaluations;
  if (run.cycle) {
    result.period = run.cycle->period;
    result.amplitude_max = run.cycle->amplitude.maxCoeff();
    result.H_min = run.cycle->H_min;
    result.H_max = run.cycle->H_max;
  }
  try {
    result.final_H = EvaluateGame(scenario.params, run.final_state).H;
  } catch (const std::invalid_argument&) {
    result.final_H.reset();  // e.g. the state left the domain (status failed)
  }
  if (spec.task == SweepTask::kAnalyze) AnalyzeRun(scenario, run, result);
  return result;
}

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
    return v ? FormatNumber(*v) : std::string();
  };
  std::string row = std::to_string(result.index);
  for (const std::string& value : spec.values.at(static_cast<std::size_t>(result.index))) {
    row += "," + value;
  }
  row += "," + result.status;
  row += "," + FormatNumber(result.t_final);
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

SweepResultsFile::SweepResultsFile(const std::string& directory, const SweepSpec& spec, bool resume)
    : header_(SweepCsvHeader(spec)), done_(static_cast<std::size_t>(spec.size()), false) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw OutputError(directory + ": cannot create directory: " + error.message());
  path_ = (fs::path(directory) / kSweepResultsName).string();
  rows_.assign(static_cast<std::size_t>(spec.size()), std::string());

  std::string existing;
  if (fs::exists(path_, error)) existing = ReadText(path_, "results");
  if (!existing.empty() && !resume) {
    throw OutputError(path_ + ": exists; pass --resume to continue that sweep, or remove it");
  }
  // Complete lines only: a run killed mid-write leaves a last line without
  // its '\n', which is dropped (its run is redone).
  const std::size_t complete =
      existing.rfind('\n') == std::string::npos ? 0 : existing.rfind('\n') + 1;
  std::size_t keep = complete;
  if (complete > 0) {
    const std::size_t header_end = existing.find('\n') + 1;
    if (existing.compare(0, header_end, header_) != 0) {
      throw ScenarioError(path_ +
                          ": its header differs from this sweep's columns; it belongs "
                          "to another sweep: use another --out or remove it");
    }
    std::vector<std::string> fields;
    std::size_t line_start = header_end;
    int line_number = 2;
    const std::size_t columns =
        static_cast<std::size_t>(std::count(header_.begin(), header_.end(), ',')) + 1;
    while (line_start < complete) {
      const std::size_t line_end = existing.find('\n', line_start);
      const std::string line = existing.substr(line_start, line_end - line_start);
      int index = -1;
      const bool ok =
          SplitCsv(line, fields) && fields.size() == columns &&
          std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), index).ec ==
              std::errc() &&
          index >= 0 && index < spec.size();
      if (!ok) {
        throw ScenarioError(path_ + ": line " + std::to_string(line_number) +
                            " is not a result row of this sweep; remove that line and resume");
      }
      for (std::size_t k = 0; k < spec.keys.size(); ++k) {
        if (fields[1 + k] != spec.values[static_cast<std::size_t>(index)][k]) {
          throw ScenarioError(path_ + ": line " + std::to_string(line_number) + ": run " +
                              std::to_string(index) + " has " + spec.keys[k] + " = " +
                              fields[1 + k] + " but the sweep file now gives " +
                              spec.values[static_cast<std::size_t>(index)][k] +
                              "; the sweep file changed: use another --out");
        }
      }
      if (!done_[static_cast<std::size_t>(index)]) {
        done_[static_cast<std::size_t>(index)] = true;
        rows_[static_cast<std::size_t>(index)] = line + "\n";
        ++done_count_;
      }
      line_start = line_end + 1;
      ++line_number;
    }
  }

  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(path_ + ": cannot open: " + SystemError(errno));
  if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0 ||
      (keep == 0 && !WriteAll(fd_, header_)) || ::fsync(fd_) != 0) {
    const int saved = errno;
    ::close(fd_);
    fd_ = -1;
    throw OutputError(path_ + ": cannot write: " + SystemError(saved));
  }
  WriteSweepCopy(directory, spec);
  FsyncDirectory(directory);
}

SweepResultsFile::~SweepResultsFile() {
  if (fd_ >= 0) ::close(fd_);
}

void SweepResultsFile::Append(int index, const std::string& row) {
  if (done_.at(static_cast<std::size_t>(index))) return;
  if (fd_ < 0 || !WriteAll(fd_, row) || ::fsync(fd_) != 0) {
    throw OutputError(path_ + ": cannot write: " + SystemError(errno));
  }
  done_[static_cast<std::size_t>(index)] = true;
  rows_[static_cast<std::size_t>(index)] = row;
  ++done_count_;
}

bool SweepResultsFile::FinishSorted() {
  if (done_count_ != static_cast<int>(done_.size())) return false;
  std::string contents = header_;
  for (const std::string& row : rows_) contents += row;
  const fs::path target(path_);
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
  if (::rename(temporary.c_str(), path_.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    throw OutputError(path_ + ": cannot replace: " + SystemError(saved));
  }
  FsyncDirectory(target.parent_path().string());
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return true;
}

// --------------------------------------------------------------- progress --

SweepProgress::SweepProgress(bool enabled, int total, int already_done)
    : enabled_(enabled && isatty(STDERR_FILENO) == 1),
      total_(total),
      already_done_(already_done),
      started_(Clock::now()) {}

SweepProgress::~SweepProgress() { Clear(); }

void SweepProgress::Update(int done_now) {
  constexpr auto kMinRedrawInterval = std::chrono::milliseconds(100);
  constexpr int kBarWidth = 30;
  if (!enabled_) return;
  const Clock::time_point now = Clock::now();
  if (shown_ && now - last_redraw_ < kMinRedrawInterval) return;
  last_redraw_ = now;
  const int done = already_done_ + done_now;
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
  const int filled = std::clamp(static_cast<int>(fraction * kBarWidth), 0, kBarWidth);
  std::string bar(kBarWidth, ' ');
  std::fill(bar.begin(), bar.begin() + filled, '=');
  if (filled < kBarWidth) bar[static_cast<std::size_t>(filled)] = '>';
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const double rate = elapsed > 0.0 ? done_now / elapsed : 0.0;
  char eta[32] = "--:--";
  if (rate > 0.0) {
    const long seconds = std::lround((total_ - done) / rate);
    std::snprintf(
        eta, sizeof(eta), "%ld:%02ld:%02ld", seconds / 3600, seconds / 60 % 60, seconds % 60);
  }
  char line[160];
  const int length = std::snprintf(line,
                                   sizeof(line),
                                   "\r[%s] %d/%d runs  %.2f runs/s  ETA %s",
                                   bar.c_str(),
                                   done,
                                   total_,
                                   rate,
                                   eta);
  std::fputs(line, stderr);
  std::fflush(stderr);
  shown_ = true;
  width_ = std::max(width_, length - 1);
}

void SweepProgress::Clear() {
  if (!shown_) return;
  std::fprintf(stderr, "\r%*s\r", width_, "");
  std::fflush(stderr);
  shown_ = false;
}

std::vector<int> SweepResultsFile::Pending() const {
  std::vector<int> pending;
  for (std::size_t i = 0; i < done_.size(); ++i) {
    if (!done_[i]) pending.push_back(static_cast<int>(i));
  }
  return pending;
}

// ------------------------------------------------------------ thread pool --

SweepSummary RunSweep(const SweepSpec& spec,
                      const std::string& directory,
                      const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SweepResultsFile file(directory, spec, options.resume);
  SweepSummary summary;
  summary.total = spec.size();
  summary.skipped = file.done_count();
  const std::vector<int> pending = file.Pending();
  int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, static_cast<int>(pending.size())));

  std::mutex mutex;
  std::condition_variable finished;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  int completed = 0;
  int workers_running = threads;
  std::exception_ptr failure;
  const auto cancelled = [&] { return stop.load() || (options.cancel && options.cancel()); };

  auto worker = [&] {
    try {
      while (!cancelled()) {
        const std::size_t slot = next.fetch_add(1);
        if (slot >= pending.size()) break;
        const std::optional<SweepRunResult> result = RunSweepRun(spec, pending[slot], cancelled);
        if (!result) break;  // cancelled mid-run: not recorded
        const std::string row = SweepCsvRow(spec, *result);
        std::lock_guard<std::mutex> lock(mutex);
        file.Append(result->index, row);
        ++completed;
        finished.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
    std::lock_guard<std::mutex> lock(mutex);
    --workers_running;
    finished.notify_all();
  };

  SweepProgress progress(options.progress, summary.total, summary.skipped);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (workers_running > 0) {
      finished.wait_for(lock, std::chrono::milliseconds(200));
      progress.Update(completed);
    }
  }
  for (std::thread& thread : pool) thread.join();
  progress.Clear();
  if (failure) std::rethrow_exception(failure);

  summary.completed = completed;
  summary.sorted = file.FinishSorted();
  summary.interrupted = !summary.sorted;
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace covgame
