// Sweep files (io/sweep_file.h): parsing, validation, and the runs built
// from them with seeded random teams.
#include "covgame/io/sweep_file.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "internal/number_format.h"
#include "random_team.h"
#include "sweep_text.h"

namespace covgame {
namespace fs = std::filesystem;
namespace {

using internal::RandomTeam;
using internal::RunSeed;

constexpr const char* kAgentsCount = "agents.count";
constexpr const char* kAdversariesCount = "adversaries.count";
// Shape axes of the adversaries' covariances (README, "Anisotropic
// covariances"): every adversary gets
//   Sigma_j = R(angle) diag(sigma_j^2 aspect, sigma_j^2 / aspect) R(angle)^T,
// with sigma_j = (det Sigma_j)^{1/4} of the base scenario (its sigma when it
// is isotropic), so the 1-sigma ellipse keeps its area; angle in degrees,
// counter-clockwise from the x axis to the major axis; aspect >= 1 the ratio
// of the major to the minor standard deviation. A key that is not swept
// keeps the base covariance's value (angle 0 and aspect 1 when isotropic).
constexpr const char* kCovarianceAngle = "adversaries.covariance_angle";
constexpr const char* kCovarianceAspect = "adversaries.covariance_aspect";
// The largest aspect: condition number aspect^2 <= kMaxCovarianceCondition.
constexpr double kMaxCovarianceAspect = 1e4;
// Largest sweep accepted: a grid this large is almost certainly a typo
// (and its value table would not fit comfortably in memory).
constexpr long kMaxRuns = 10'000'000;
// Largest team drawn at random.
constexpr long kMaxTeamSize = 10'000;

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

// An end point of a range {from, to, count} as a double: a float as TOML
// read it (a subnormal included), an integer only where a double holds it
// exactly (|n| <= 2^53; toml++ keeps integers as int64).
double RangeEnd(const toml::node& node, const std::string& source, const std::string& where) {
  constexpr std::int64_t kMaxExactInteger = std::int64_t{1} << 53;
  if (const toml::value<std::int64_t>* integer = node.as_integer()) {
    const std::int64_t n = integer->get();
    if (n > kMaxExactInteger || n < -kMaxExactInteger) {
      Fail(source,
           where,
           "integer " + std::to_string(n) + " is beyond +-2^53 and has no exact double",
           "write a float such as 9.0e15, or a smaller integer");
    }
    return static_cast<double>(n);
  }
  if (const toml::value<double>* real = node.as_floating_point()) {
    if (!std::isfinite(real->get())) Fail(source, where, "must be finite", "write a finite number");
    return real->get();
  }
  Fail(source, where, "expected a number", "write a number such as 1.5");
}

// Sweep values: a number, or a list of numbers, or {from, to, count}.
std::vector<std::string> ValueList(const toml::node& node,
                                   const std::string& source,
                                   const std::string& key,
                                   bool allow_scalar) {
  auto number = [&](const toml::node& item, const std::string& where) {
    if (item.is_integer()) return std::to_string(item.as_integer()->get());
    if (item.is_floating_point()) {
      const double v = item.as_floating_point()->get();
      if (!std::isfinite(v)) Fail(source, where, "must be finite", "write a finite number");
      return internal::FormatShortest(v);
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
    const double a = RangeEnd(*from, source, key + ".from");
    const double b = RangeEnd(*to, source, key + ".to");
    const std::int64_t n = count->as_integer()->get();
    if (n < 1 || n > kMaxRuns) {
      Fail(source,
           key + ".count",
           "must be between 1 and 10^7, got " + std::to_string(n),
           "give a count in [1, 10000000]");
    }
    for (std::int64_t k = 0; k < n; ++k) {
      // Inclusive linspace; the end points are exact.
      const double v =
          n == 1 ? a
                 : (k == n - 1 ? b
                               : a + (b - a) * static_cast<double>(k) / static_cast<double>(n - 1));
      out.push_back(internal::FormatShortest(v));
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

// A swept or fixed value (a TOML number as text) of a covariance shape key.
double ShapeValue(const std::string& key, const std::string& text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    throw ScenarioError(key + ": value " + text + " is not a finite number; give a number");
  }
  if (key == kCovarianceAspect && !(value >= 1.0 && value <= kMaxCovarianceAspect)) {
    throw ScenarioError(key + ": value " + text +
                        " is outside [1, 1e4] (the ratio of the major to the minor standard "
                        "deviation; its square is the condition number, at most 1e8)");
  }
  return value;
}

// Replaces every adversary's covariance by the shape (angle in degrees,
// aspect) at its equal-area scale; a shape value that is NaN keeps the base
// covariance's own. The resulting matrices are checked as the scenario's are.
void ApplyCovarianceShape(Scenario& scenario, double angle_degrees, double aspect) {
  GameParameters& params = scenario.params;
  const std::size_t N = scenario.initial.s.size();
  std::vector<Eigen::Matrix2d> covariance;
  for (std::size_t j = 0; j < N; ++j) {
    Eigen::Matrix2d base =
        params.covariance.empty()
            ? Eigen::Matrix2d(params.sigma[j] * params.sigma[j] * Eigen::Matrix2d::Identity())
            : params.covariance[j];
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(base);
    const double scale2 = std::sqrt(cov.lambda_min * cov.lambda_max);  // sigma_j^2
    // The base's own angle of the major axis and aspect.
    const double base_angle = 0.5 * std::atan2(2.0 * base(0, 1), base(0, 0) - base(1, 1));
    const double base_aspect = std::sqrt(cov.lambda_max / cov.lambda_min);
    const double theta = std::isnan(angle_degrees) ? base_angle : angle_degrees * M_PI / 180.0;
    const double ratio = std::isnan(aspect) ? base_aspect : aspect;
    const double major = scale2 * ratio;
    const double minor = scale2 / ratio;
    const double c = std::cos(theta), s = std::sin(theta);
    Eigen::Matrix2d m;
    m(0, 0) = major * c * c + minor * s * s;
    m(1, 1) = major * s * s + minor * c * c;
    m(0, 1) = (major - minor) * c * s;
    m(1, 0) = m(0, 1);
    covariance.push_back(m);
  }
  params.covariance = std::move(covariance);
  const double diameter = params.domain.diameter();
  for (std::size_t j = 0; j < N; ++j) {
    const GaussianCovariance cov = GaussianCovariance::FromMatrix(params.covariance[j]);
    const double lo = kMinSigmaToDiameter * diameter, hi = kMaxSigmaToDiameter * diameter;
    if (std::sqrt(cov.lambda_min) < lo || std::sqrt(cov.lambda_max) > hi) {
      throw ScenarioError(std::string(kCovarianceAspect) + ": adversary " + std::to_string(j + 1) +
                          " gets standard deviations " +
                          internal::FormatSignificant(std::sqrt(cov.lambda_min), 6) + " and " +
                          internal::FormatSignificant(std::sqrt(cov.lambda_max), 6) +
                          ", outside 1e-4 to 1e4 times the domain diameter; lower the aspect");
    }
    params.sigma[j] = std::sqrt(std::sqrt(cov.lambda_min * cov.lambda_max));
  }
}

// Splits one CSV line (no trailing newline) into fields; double-quoted fields
// The runs of [grid] (the Cartesian product of its value lists) or of
// [[runs]]: spec.keys and spec.values.
void ExpandRuns(const toml::table& root, const std::string& source, SweepSpec& spec) {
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
}

// Team sizes of the count keys; for task = "reduced", every key one of
// kReducedSweepKeys (reported once, by name, before the per-run checks).
void CheckSweptKeys(const toml::table& root,
                    const std::string& source,
                    bool reduced,
                    const SweepSpec& spec) {
  const bool grid = root.get("grid") != nullptr;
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
    const auto check_key = [&](const std::string& key, const std::string& where) {
      if (std::find(kReducedSweepKeys.begin(), kReducedSweepKeys.end(), key) ==
          kReducedSweepKeys.end()) {
        std::string known;
        for (const std::string& k : kReducedSweepKeys) known += (known.empty() ? "" : ", ") + k;
        Fail(source, where + key, "not a key of task = \"reduced\"", "use one of " + known);
      }
    };
    for (const auto& [key, value] : spec.fixed) check_key(key, "set.");
    for (const std::string& key : spec.keys) check_key(key, grid ? "grid." : "runs.");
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
      "base", "task", "detect_cycles", "keep_runs", "seed", "set", "grid", "runs"};
  for (auto&& [key, node] : root) {
    if (kTopKeys.count(std::string(key.str())) == 0) {
      Fail(source,
           std::string(key.str()),
           "unknown key",
           "a sweep file has base, task, detect_cycles, keep_runs, seed, [set], [grid] or "
           "[[runs]]");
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
    spec.base_text = internal::ReadSweepText(spec.base_path, "base scenario");
  }
  if (const toml::node* detect = root.get("detect_cycles")) {
    if (!detect->is_boolean())
      Fail(source, "detect_cycles", "not a boolean", "write true or false");
    spec.detect_cycles = *detect->value<bool>();
  }
  if (const toml::node* keep = root.get("keep_runs")) {
    if (!keep->is_boolean()) Fail(source, "keep_runs", "not a boolean", "write true or false");
    spec.keep_runs = *keep->value<bool>();
    if (spec.keep_runs && reduced) {
      Fail(source,
           "keep_runs",
           "a run directory holds a planar game; task = \"reduced\" runs the 1-D game",
           "remove keep_runs (simulate one 1-D run with covgame reduced --simulate-from)");
    }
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

  ExpandRuns(root, source, spec);
  CheckSweptKeys(root, source, reduced, spec);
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
  const std::string text = internal::ReadSweepText(path, "sweep file");
  std::string directory = fs::path(path).parent_path().string();
  if (directory.empty()) directory = ".";
  return ParseSweep(text, path, directory);
}

bool IsReducedSweepFile(const fs::path& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return false;
  try {
    const toml::table root = toml::parse_file(path.string());
    return root["task"].value_or(std::string()) == ToString(SweepTask::kReduced);
  } catch (const toml::parse_error& parse) {
    throw ScenarioError(path.string() + ": not a sweep file (" + std::string(parse.description()) +
                        "); rerun the sweep");
  }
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
  ScenarioOverrides overrides;
  int agents = 0;
  int adversaries = 0;
  double angle = std::nan("");   // NaN: not set
  double aspect = std::nan("");  // NaN: not set
  for (const auto& [key, value] : spec.fixed) {
    if (key == kCovarianceAngle) {
      angle = ShapeValue(key, value);
    } else if (key == kCovarianceAspect) {
      aspect = ShapeValue(key, value);
    } else {
      overrides.emplace_back(key, value);
    }
  }
  for (std::size_t k = 0; k < spec.keys.size(); ++k) {
    const std::string& key = spec.keys[k];
    const std::string& value = spec.values[static_cast<std::size_t>(index)][k];
    if (key == kCovarianceAngle) {
      angle = ShapeValue(key, value);
    } else if (key == kCovarianceAspect) {
      aspect = ShapeValue(key, value);
    } else if (key == kAgentsCount) {
      agents = std::stoi(value);
    } else if (key == kAdversariesCount) {
      adversaries = std::stoi(value);
    } else {
      overrides.emplace_back(key, value);
    }
  }
  Scenario scenario = ParseScenario(spec.base_text, spec.base_path, overrides);
  const ConvexPolygon& domain = scenario.params.domain;
  if (agents > 0 && !scenario.params.agent_gain_weight.empty()) {
    throw ScenarioError(std::string(kAgentsCount) +
                        ": the base scenario gives one gain per agent; give a single "
                        "agents.gain (in the base or in [set]) to sweep the count");
  }
  if (adversaries > 0 && !scenario.params.adversary_gain_weight.empty()) {
    throw ScenarioError(std::string(kAdversariesCount) +
                        ": the base scenario gives one gain per adversary; give a single "
                        "adversaries.gain (in the base or in [set]) to sweep the count");
  }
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
    std::vector<Eigen::Matrix2d>& covariance = scenario.params.covariance;
    if (!covariance.empty()) {
      if (!std::all_of(covariance.begin(), covariance.end(), [&](const Eigen::Matrix2d& m) {
            return m == covariance.front();
          })) {
        throw ScenarioError(std::string(kAdversariesCount) +
                            ": the base scenario gives one covariance per adversary; give a "
                            "single adversaries.covariance matrix to sweep the count");
      }
      covariance.assign(static_cast<std::size_t>(adversaries), Eigen::Matrix2d(covariance.front()));
    }
    scenario.initial.s =
        RandomTeam(domain, adversaries, RunSeed(spec.seed, index, 1), false, kAdversariesCount);
  }
  if (!std::isnan(angle) || !std::isnan(aspect)) ApplyCovarianceShape(scenario, angle, aspect);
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
                                                    "simulation.converge_tol",
                                                    "agents.delay",
                                                    "adversaries.delay"};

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
  // The delays of the delayed 1-D game (simulation.h), as in a scenario.
  const auto delay = [&](const char* key) {
    const double tau = get(key, 0.0);
    if (!(tau >= 0.0)) throw ScenarioError(std::string(key) + ": must be >= 0 (time units)");
    return tau;
  };
  sim.tau_p = delay("agents.delay");
  sim.tau_s = delay("adversaries.delay");
  return run;
}

}  // namespace covgame
