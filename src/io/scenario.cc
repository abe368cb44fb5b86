// Scenario files: TOML text -> validated Scenario (domain, teams, gains,
// sigma, simulation options).
//
// Every problem with user input becomes a ScenarioError whose message is one
// line of the form
//   "<file>: <key>: <what is wrong>; <what to fix>"
// where <key> is the dotted TOML key (with an index for array elements), or
// "--set KEY" for a malformed command-line override.
#include "covgame/io/scenario.h"

#include <toml++/toml.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "covgame/dynamics/dde_integrator.h"
#include "covgame/dynamics/ode_integrator.h"
#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "internal/kd_tree.h"
#include "random_team.h"

namespace covgame {
namespace {

// Largest integer magnitude a double holds exactly. toml++ keeps integers
// as int64 and its value<double>() is empty for one beyond this, so integers
// are read as int64 and rejected past it rather than rounded silently.
constexpr std::int64_t kMaxExactInteger = std::int64_t{1} << 53;

// Largest scenario file read: a hand-written scenario is a few kB and a
// generated one with 10^5 agents about 5 MB; anything larger is the wrong
// file (or /dev/zero) and would only exhaust memory.
constexpr std::uintmax_t kMaxScenarioBytes = 64u << 20;

// Longest key echoed in a message: a longer one is cut, so that a mistyped
// or hostile key never turns an error into megabytes of output.
constexpr std::size_t kMaxEchoedKeyLength = 80;

// A point counts as inside the closed domain when it is at most this far
// outside an edge, relative to the domain diameter. It only absorbs the
// rounding of coordinates typed in decimal (e.g. a point on an edge given
// with 17 digits); anything farther out is a user error.
constexpr double kPointInDomainRelativeSlack = 1e-12;

// Largest team drawn at random from a scenario's count (the sweeps' limit).
constexpr std::int64_t kMaxRandomTeamSize = 10'000;

// The keys a scenario may contain, per table, and whether each is required.
struct KeySpec {
  const char* name;
  bool required;
  const char* meaning;
};

const std::map<std::string, std::vector<KeySpec>>& Schema() {
  static const std::map<std::string, std::vector<KeySpec>> schema = {
      {"domain", {{"vertices", true, "polygon vertices [[x, y], ...]"}}},
      {"agents",
       {{"positions", true, "agent positions [[x, y], ...] (or count and seed)"},
        {"count", false, "number of agents drawn at random (instead of positions)"},
        {"seed", false, "seed of the random agents' positions (with count; default 1)"},
        {"gain", true, "agents' gain k_p > 0, or one gain per agent"},
        {"max_speed", false, "agents' speed limit > 0 (optional)"},
        {"delay", false, "agents' sensing delay tau_p >= 0 (time units; default 0)"}}},
      {"adversaries",
       {{"positions", true, "adversary positions [[x, y], ...] (or count and seed)"},
        {"count", false, "number of adversaries drawn at random (instead of positions)"},
        {"seed", false, "seed of the random adversaries' positions (with count; default 1)"},
        {"gain", true, "adversaries' gain k_s > 0, or one gain per adversary"},
        {"max_speed", false, "adversaries' speed limit > 0 (optional)"},
        {"sigma", false, "Gaussian spread sigma > 0, or one per adversary"},
        {"covariance",
         false,
         "covariance [[a, b], [b, c]] (SPD), or one per adversary, instead of sigma"},
        {"delay", false, "adversaries' sensing delay tau_s >= 0 (time units; default 0)"}}},
      {"importance",
       {{"uniform", false, "uniform importance weight w0 >= 0 (per unit area)"},
        {"positions", false, "centres of fixed importance Gaussians [[x, y], ...]"},
        {"weights", false, "weight omega_l > 0 of each importance Gaussian"},
        {"sigma", false, "spread sigma_l of each importance Gaussian, or one for all"}}},
      {"simulation",
       {{"t_end", false, "final time > 0"},
        {"output_dt", false, "sample interval in (0, t_end]"},
        {"rtol", false, "relative tolerance > 0"},
        {"atol", false, "absolute tolerance > 0"},
        {"converge_tol", false, "field max-norm stopping threshold >= 0"},
        {"path_tolerance",
         false,
         "drawn path's deviation >= 0 (length units; default 1e-5 of the domain's diameter; 0: "
         "no path)"}}},
  };
  return schema;
}

// Keys that --set may override (numbers; the keys of ListKeys also take a
// TOML array).
const std::set<std::string>& OverridableKeys() {
  static const std::set<std::string> keys = {
      "agents.gain",
      "adversaries.gain",
      "adversaries.sigma",
      "agents.max_speed",
      "adversaries.max_speed",
      "importance.uniform",
      "agents.positions",
      "adversaries.positions",
      "agents.count",
      "agents.seed",
      "adversaries.count",
      "adversaries.seed",
      "agents.delay",
      "adversaries.delay",
      "simulation.t_end",
      "simulation.output_dt",
      "simulation.rtol",
      "simulation.atol",
      "simulation.converge_tol",
      "simulation.path_tolerance",
  };
  return keys;
}

// Keys whose --set value may be a TOML array: positions [[x, y], ...], and
// one gain or sigma per member.
const std::set<std::string>& ListKeys() {
  static const std::set<std::string> keys = {"agents.positions",
                                             "adversaries.positions",
                                             "agents.gain",
                                             "adversaries.gain",
                                             "adversaries.sigma"};
  return keys;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k > 0) out += ", ";
    out += items[k];
  }
  return out;
}

// Messages are one line: any newline from a library message becomes a space.
std::string OneLine(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// `key` shortened to kMaxEchoedKeyLength characters for a message.
std::string EchoKey(std::string_view key) {
  if (key.size() <= kMaxEchoedKeyLength) return OneLine(key);
  return OneLine(key.substr(0, kMaxEchoedKeyLength)) + "... (" + std::to_string(key.size()) +
         " characters)";
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

std::string TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

// Reads and validates one parsed TOML document.
class Validator {
 public:
  Validator(const std::string& source, std::set<std::string> overridden)
      : source_(source), overridden_(std::move(overridden)) {}

  [[noreturn]] void Fail(const std::string& key,
                         const std::string& what,
                         const std::string& fix) const {
    std::string shown_key = EchoKey(key);
    const std::string base = key.substr(0, key.find('['));
    if (overridden_.count(base) > 0) shown_key += " (from --set " + base + ")";
    throw ScenarioError(source_ + ": " + shown_key + ": " + OneLine(what) + "; " + OneLine(fix));
  }

  // Rejects keys that are not in the schema, and non-table top-level entries.
  void CheckKeys(const toml::table& root) const {
    const auto& schema = Schema();
    std::vector<std::string> tables;
    for (const auto& [name, keys] : schema) tables.push_back("[" + name + "]");
    for (auto&& [key, node] : root) {
      const std::string name(key.str());
      const auto it = schema.find(name);
      if (it == schema.end()) {
        Fail(name,
             "unknown " + std::string(node.is_table() ? "table" : "key"),
             "a scenario has only the tables " + Join(tables));
      }
      if (!node.is_table()) {
        Fail(name,
             "expected a table, got " + TypeName(node),
             "write it as a [" + name + "] section");
      }
      std::vector<std::string> allowed;
      for (const KeySpec& spec : it->second) allowed.push_back(spec.name);
      for (auto&& [sub_key, sub_node] : *node.as_table()) {
        const std::string sub_name(sub_key.str());
        bool known = false;
        for (const KeySpec& spec : it->second) known = known || sub_name == spec.name;
        if (!known) {
          Fail(name + "." + sub_name,
               "unknown " + std::string(sub_node.is_table() ? "table" : "key"),
               "the keys of [" + name + "] are " + Join(allowed));
        }
      }
    }
  }

  // The node at table.key, or nullptr when absent (then required keys fail).
  const toml::node* Find(const toml::table& root,
                         const std::string& table,
                         const std::string& key,
                         bool required) const {
    const toml::node* section = root.get(table);
    const toml::node* node = section != nullptr ? section->as_table()->get(key) : nullptr;
    if (node == nullptr && required) {
      std::string meaning;
      for (const KeySpec& spec : Schema().at(table)) {
        if (key == spec.name) meaning = spec.meaning;
      }
      Fail(table + "." + key,
           "missing",
           "add `" + key + " = ...` (" + meaning + ") to the [" + table + "] table");
    }
    return node;
  }

  // A finite number; integers are accepted where floats are expected.
  double Number(const toml::node& node, const std::string& key) const {
    if (!node.is_integer() && !node.is_floating_point()) {
      Fail(key, "expected a number, got " + TypeName(node), "write a number such as 1.0");
    }
    if (const toml::value<std::int64_t>* integer = node.as_integer()) {
      const std::int64_t n = integer->get();
      if (n > kMaxExactInteger || n < -kMaxExactInteger) {
        Fail(key,
             "integer " + std::to_string(n) + " is beyond +-2^53 and has no exact double",
             "write a float such as 9.0e15, or a smaller integer");
      }
      return static_cast<double>(n);
    }
    const double value = node.as_floating_point()->get();
    if (!std::isfinite(value)) {
      Fail(key, "must be finite, got " + FormatNumber(value), "write a finite number");
    }
    return value;
  }

  double Positive(const toml::node& node, const std::string& key, const std::string& fix) const {
    const double value = Number(node, key);
    if (!(value > 0.0)) Fail(key, "must be > 0, got " + FormatNumber(value), fix);
    return value;
  }

  // A gain within [kMinGain, kMaxGain] (game.h says why).
  double Gain(const toml::node& node, const std::string& key) const {
    const double value = Positive(node, key, "give a positive gain");
    if (value < kMinGain || value > kMaxGain) {
      Fail(key,
           "is " + FormatNumber(value) +
               ", outside [1e-100, 1e100], beyond which the field and dH/dt over- or underflow",
           "give a gain in that range, or rescale time");
    }
    return value;
  }

  // `table.gain`: one number, the common factor (k_p or k_s) with no
  // weights; or one gain per member, kept exactly as the weights of the
  // common factor 1 (GameParameters), so gamma scans scale them all.
  double Gains(const toml::table& root,
               const std::string& table,
               std::size_t members,
               std::vector<double>& weights) const {
    const std::string key = table + ".gain";
    const toml::node& node = *Find(root, table, "gain", true);
    weights.clear();
    const toml::array* list = node.as_array();
    if (list == nullptr) return Gain(node, key);
    if (list->size() != members) {
      Fail(key,
           "has " + std::to_string(list->size()) + " values for " + std::to_string(members) + " " +
               table,
           "give one gain per member of [" + table + "], or a single number for all");
    }
    for (std::size_t k = 0; k < list->size(); ++k) {
      weights.push_back(Gain(*list->get(k), key + "[" + std::to_string(k) + "]"));
    }
    return 1.0;
  }

  // The optional [importance] table: uniform w0 >= 0, and Gaussians given
  // by positions (inside the domain), weights (> 0, one per position) and
  // sigma (one, or one per position, in the accepted sigma range).
  ImportanceDensity Importance(const toml::table& root, const ConvexPolygon& domain) const {
    ImportanceDensity importance;
    if (root.get("importance") == nullptr) return importance;
    if (const toml::node* node = Find(root, "importance", "uniform", false)) {
      importance.uniform = Number(*node, "importance.uniform");
      if (importance.uniform < 0.0) {
        Fail("importance.uniform",
             "must be >= 0, got " + FormatNumber(importance.uniform),
             "give a uniform importance weight >= 0 (0 for none)");
      }
    }
    const toml::node* positions = Find(root, "importance", "positions", false);
    const toml::node* weights = Find(root, "importance", "weights", false);
    const toml::node* sigma = Find(root, "importance", "sigma", false);
    if (positions == nullptr) {
      if (weights != nullptr || sigma != nullptr) {
        Fail(weights != nullptr ? "importance.weights" : "importance.sigma",
             "given without importance.positions",
             "give the Gaussians' positions [[x, y], ...] too, or remove the key");
      }
      return importance;
    }
    importance.centers = PointList(*positions, "importance.positions", "the Gaussians' centres");
    const double slack = kPointInDomainRelativeSlack * domain.diameter();
    for (std::size_t k = 0; k < importance.centers.size(); ++k) {
      if (!domain.Contains(importance.centers[k], slack)) {
        Fail("importance.positions[" + std::to_string(k) + "]",
             "point is outside the domain",
             "move it inside the polygon given by domain.vertices");
      }
    }
    const std::size_t count = importance.centers.size();
    if (weights == nullptr || sigma == nullptr) {
      Fail(weights == nullptr ? "importance.weights" : "importance.sigma",
           "missing",
           "give one weight > 0 per importance position and a sigma (or one per position)");
    }
    const toml::array* list = weights->as_array();
    if (list == nullptr || list->size() != count) {
      Fail("importance.weights",
           list == nullptr ? "expected a list of numbers, got " + TypeName(*weights)
                           : "has " + std::to_string(list->size()) + " values for " +
                                 std::to_string(count) + " positions",
           "give one weight > 0 per importance position");
    }
    for (std::size_t k = 0; k < count; ++k) {
      importance.weights.push_back(Positive(
          *list->get(k), "importance.weights[" + std::to_string(k) + "]", "give a weight > 0"));
    }
    const double diameter = domain.diameter();
    if (const toml::array* sigmas = sigma->as_array()) {
      if (sigmas->size() != count) {
        Fail("importance.sigma",
             "has " + std::to_string(sigmas->size()) + " values for " + std::to_string(count) +
                 " positions",
             "give one sigma per importance position, or a single number for all");
      }
      for (std::size_t k = 0; k < count; ++k) {
        importance.sigma.push_back(
            SigmaValue(*sigmas->get(k), "importance.sigma[" + std::to_string(k) + "]", diameter));
      }
    } else {
      importance.sigma.assign(count, SigmaValue(*sigma, "importance.sigma", diameter));
    }
    return importance;
  }

  // `table.max_speed`: absent means no limit (+inf).
  double MaxSpeed(const toml::table& root, const std::string& table) const {
    const toml::node* node = Find(root, table, "max_speed", false);
    if (node == nullptr) return std::numeric_limits<double>::infinity();
    return Positive(*node,
                    table + ".max_speed",
                    "give a speed limit > 0 (length per time unit), or remove the key");
  }

  Vec2 Point(const toml::node& node, const std::string& key) const {
    const toml::array* pair = node.as_array();
    if (pair == nullptr || pair->size() != 2) {
      Fail(key,
           pair == nullptr
               ? "expected a point [x, y], got " + TypeName(node)
               : "expected a point [x, y], got " + std::to_string(pair->size()) + " numbers",
           "write each point as [x, y]");
    }
    return Vec2(Number(*pair->get(0), key + "[0]"), Number(*pair->get(1), key + "[1]"));
  }

  Points PointList(const toml::node& node,
                   const std::string& key,
                   const std::string& what_for) const {
    const toml::array* list = node.as_array();
    if (list == nullptr) {
      Fail(key,
           "expected a list of points, got " + TypeName(node),
           "write " + what_for + " as [[x1, y1], [x2, y2], ...]");
    }
    Points points;
    for (std::size_t k = 0; k < list->size(); ++k) {
      points.push_back(Point(*list->get(k), key + "[" + std::to_string(k) + "]"));
    }
    return points;
  }

  Points Team(const toml::table& root,
              const std::string& table,
              const ConvexPolygon& domain,
              bool distinct) const {
    const std::string key = table + ".positions";
    const toml::node* count = Find(root, table, "count", false);
    const toml::node* seed = Find(root, table, "seed", false);
    if (count != nullptr) {
      if (Find(root, table, "positions", false) != nullptr) {
        Fail(table + ".count",
             "given together with " + key,
             "give either the positions or count (and seed) for random positions");
      }
      return RandomPositions(*count, seed, table, domain, distinct);
    }
    if (seed != nullptr) {
      Fail(table + ".seed", "given without " + table + ".count", "add count = N, or remove seed");
    }
    Points team = PointList(*Find(root, table, "positions", true), key, table + " positions");
    if (team.empty()) {
      Fail(key, "empty team", "give at least one position [x, y]");
    }
    const double slack = kPointInDomainRelativeSlack * domain.diameter();
    for (std::size_t k = 0; k < team.size(); ++k) {
      if (!domain.Contains(team[k], slack)) {
        Fail(key + "[" + std::to_string(k) + "]",
             "point (" + FormatNumber(team[k].x()) + ", " + FormatNumber(team[k].y()) +
                 ") is outside the domain",
             "move it inside the polygon given by domain.vertices");
      }
    }
    if (distinct) {
      // Coincident agents have no Voronoi partition (clipped_voronoi.h).
      // The first pair (a, b), a < b, in lexicographic order, found by
      // radius queries on the k-d tree: O(M log M) instead of all pairs.
      const double min_gap = CoincidentSiteDistance(domain);
      const internal::KdTree tree(team);
      std::vector<std::pair<std::uint32_t, double>> near;
      // The query is strict (< radius^2); the slack makes it include the
      // gap itself, and the test below keeps exactly |p_a - p_b| <= min_gap.
      const double radius2 = 2.0 * min_gap * min_gap;
      for (std::size_t a = 0; a < team.size(); ++a) {
        tree.WithinRadius(team[a], radius2, near);
        std::size_t first = team.size();
        for (const auto& [b, distance2] : near) {
          if (b > a && b < first && (team[a] - team[b]).norm() <= min_gap) first = b;
        }
        if (first < team.size()) {
          Fail(key + "[" + std::to_string(first) + "]",
               "coincides with " + key + "[" + std::to_string(a) + "]",
               "give every agent a distinct position");
        }
      }
    }
    return team;
  }

  // An integer within [lo, hi] at `key`.
  std::int64_t Integer(const toml::node& node,
                       const std::string& key,
                       std::int64_t lo,
                       std::int64_t hi) const {
    const toml::value<std::int64_t>* integer = node.as_integer();
    if (integer == nullptr) {
      Fail(key, "expected an integer, got " + TypeName(node), "write an integer such as 3");
    }
    const std::int64_t n = integer->get();
    if (n < lo || n > hi) {
      Fail(key,
           "is " + std::to_string(n) + ", outside [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "]",
           "give an integer in that range");
    }
    return n;
  }

  // `count` positions drawn uniformly in the domain from the stream of
  // `seed` (default 1), by the generator of the sweeps' agents.count
  // (random_team.h): the draw of sweep run 0 with that seed.
  Points RandomPositions(const toml::node& count_node,
                         const toml::node* seed_node,
                         const std::string& table,
                         const ConvexPolygon& domain,
                         bool distinct) const {
    const int count =
        static_cast<int>(Integer(count_node, table + ".count", 1, kMaxRandomTeamSize));
    const std::int64_t seed =
        seed_node != nullptr
            ? Integer(*seed_node, table + ".seed", 0, std::numeric_limits<std::int64_t>::max())
            : 1;
    const int team = table == "agents" ? 0 : 1;
    try {
      return internal::RandomTeam(domain,
                                  count,
                                  internal::RunSeed(static_cast<std::uint64_t>(seed), 0, team),
                                  distinct,
                                  table + ".count");
    } catch (const ScenarioError& error) {
      throw ScenarioError(source_ + ": " + OneLine(error.what()));
    }
  }

  // A sigma within [kMinSigmaToDiameter, kMaxSigmaToDiameter] times the
  // domain diameter (game.h says why the closed forms need it).
  double SigmaValue(const toml::node& node, const std::string& key, double diameter) const {
    const double lo = kMinSigmaToDiameter * diameter;
    const double hi = kMaxSigmaToDiameter * diameter;
    const double value = Positive(node, key, "give the Gaussian spread sigma > 0 (length units)");
    if (value < lo || value > hi) {
      Fail(key,
           "is " + FormatNumber(value) + ", outside [" + FormatNumber(lo) + ", " +
               FormatNumber(hi) + "] (1e-4 to 1e4 times the domain diameter " +
               FormatNumber(diameter) + ", the range where the Gaussian closed forms are accurate)",
           "give a sigma in that range, or rescale the domain");
    }
    return value;
  }

  std::vector<double> Sigma(const toml::node& node,
                            std::size_t num_adversaries,
                            double diameter) const {
    const std::string key = "adversaries.sigma";
    if (const toml::array* list = node.as_array()) {
      if (list->size() != num_adversaries) {
        Fail(key,
             "has " + std::to_string(list->size()) + " values for " +
                 std::to_string(num_adversaries) + " adversaries",
             "give one sigma per adversary, or a single number for all");
      }
      std::vector<double> sigma;
      for (std::size_t k = 0; k < list->size(); ++k) {
        sigma.push_back(SigmaValue(*list->get(k), key + "[" + std::to_string(k) + "]", diameter));
      }
      return sigma;
    }
    return std::vector<double>(num_adversaries, SigmaValue(node, key, diameter));
  }

  // One covariance [[a, b], [b, c]]: symmetric positive definite, condition
  // number <= kMaxCovarianceCondition, standard deviations (square roots of
  // the eigenvalues) in the sigma range.
  Eigen::Matrix2d CovarianceValue(const toml::node& node,
                                  const std::string& key,
                                  double diameter) const {
    const std::string fix =
        "give a symmetric positive definite matrix [[a, b], [b, c]] with a > 0 and a c > b^2";
    const toml::array* rows = node.as_array();
    if (rows == nullptr || rows->size() != 2) {
      Fail(key, "expected a 2x2 matrix [[a, b], [b, c]], got " + TypeName(node), fix);
    }
    Eigen::Matrix2d matrix;
    for (int r = 0; r < 2; ++r) {
      const std::string row_key = key + "[" + std::to_string(r) + "]";
      const toml::array* row = rows->get(r)->as_array();
      if (row == nullptr || row->size() != 2) {
        Fail(row_key, "expected a matrix row [x, y], got " + TypeName(*rows->get(r)), fix);
      }
      for (int c = 0; c < 2; ++c) {
        matrix(r, c) = Number(*row->get(c), row_key + "[" + std::to_string(c) + "]");
      }
    }
    GaussianCovariance cov;
    try {
      cov = GaussianCovariance::FromMatrix(matrix);
    } catch (const std::invalid_argument& error) {
      Fail(key, OneLine(error.what()), fix);
    }
    const double lo = kMinSigmaToDiameter * diameter;
    const double hi = kMaxSigmaToDiameter * diameter;
    const double sd_min = std::sqrt(cov.lambda_min);
    const double sd_max = std::sqrt(cov.lambda_max);
    if (sd_min < lo || sd_max > hi) {
      Fail(key,
           "has standard deviations (square roots of its eigenvalues) " + FormatNumber(sd_min) +
               " and " + FormatNumber(sd_max) + ", outside [" + FormatNumber(lo) + ", " +
               FormatNumber(hi) + "] (1e-4 to 1e4 times the domain diameter " +
               FormatNumber(diameter) + ", the range where the Gaussian closed forms are accurate)",
           "give a covariance in that range, or rescale the domain");
    }
    return matrix;
  }

  // adversaries.covariance: one matrix for all adversaries, or a list with
  // one per adversary.
  std::vector<Eigen::Matrix2d> Covariance(const toml::node& node,
                                          std::size_t num_adversaries,
                                          double diameter) const {
    const std::string key = "adversaries.covariance";
    const toml::array* list = node.as_array();
    // A single matrix is an array of two arrays of numbers.
    const bool single = list != nullptr && list->size() == 2 && list->get(0)->is_array() &&
                        list->get(0)->as_array()->size() == 2 &&
                        !list->get(0)->as_array()->get(0)->is_array();
    if (list == nullptr || single) {
      return std::vector<Eigen::Matrix2d>(num_adversaries, CovarianceValue(node, key, diameter));
    }
    if (list->size() != num_adversaries) {
      Fail(key,
           "has " + std::to_string(list->size()) + " matrices for " +
               std::to_string(num_adversaries) + " adversaries",
           "give one covariance [[a, b], [b, c]] per adversary, or a single one for all");
    }
    std::vector<Eigen::Matrix2d> covariance;
    for (std::size_t k = 0; k < list->size(); ++k) {
      covariance.push_back(
          CovarianceValue(*list->get(k), key + "[" + std::to_string(k) + "]", diameter));
    }
    return covariance;
  }

  SimulationOptions Simulation(const toml::table& root) const {
    SimulationOptions options;
    auto read = [&](const char* name, double& field, bool allow_zero, const std::string& fix) {
      const toml::node* node = Find(root, "simulation", name, false);
      if (node == nullptr) return;
      const std::string key = std::string("simulation.") + name;
      const double value = Number(*node, key);
      if (allow_zero ? value < 0.0 : !(value > 0.0)) {
        Fail(key,
             std::string("must be ") + (allow_zero ? ">= 0" : "> 0") + ", got " +
                 FormatNumber(value),
             fix);
      }
      field = value;
    };
    read("t_end", options.t_end, false, "give the final time t_end > 0");
    read("output_dt", options.output_dt, false, "give a sample interval output_dt > 0");
    read("rtol", options.rtol, false, "give a relative tolerance > 0, e.g. 1e-8");
    read("atol", options.atol, false, "give an absolute tolerance > 0, e.g. 1e-8");
    read("converge_tol",
         options.convergence_tol,
         true,
         "give a threshold >= 0 (0 disables the convergence test)");
    options.path_tolerance = -1.0;  // not given: Build sets the default
    read("path_tolerance",
         options.path_tolerance,
         true,
         "give the drawn path's tolerance >= 0 in length units (0: no path.csv)");
    if (!std::isfinite(options.path_tolerance)) {
      Fail("simulation.path_tolerance",
           "must be finite, got " + FormatNumber(options.path_tolerance),
           "give the drawn path's tolerance >= 0 in length units (0: no path.csv)");
    }
    if (options.output_dt > options.t_end) {
      Fail("simulation.output_dt",
           "is " + FormatNumber(options.output_dt) +
               ", larger than t_end = " + FormatNumber(options.t_end),
           "choose output_dt <= t_end");
    }
    if (options.t_end / options.output_dt >= kMaxOutputSamples) {
      Fail("simulation.output_dt",
           "is " + FormatNumber(options.output_dt) + ", which gives more than " +
               FormatNumber(kMaxOutputSamples) +
               " samples over t_end = " + FormatNumber(options.t_end),
           "choose output_dt >= t_end / " + FormatNumber(kMaxOutputSamples) + " = " +
               FormatNumber(options.t_end / kMaxOutputSamples));
    }
    return options;
  }

  // agents.delay / adversaries.delay: optional, finite and >= 0.
  double Delay(const toml::table& root, const char* table) const {
    const toml::node* node = Find(root, table, "delay", false);
    if (node == nullptr) return 0.0;
    const std::string key = std::string(table) + ".delay";
    const double value = Number(*node, key);
    if (!std::isfinite(value) || value < 0.0) {
      Fail(key,
           "must be a finite delay >= 0, got " + FormatNumber(value),
           "give the delay in time units, e.g. 0.5 (0 for none)");
    }
    return value;
  }

  ConvexPolygon Domain(const toml::table& root) const {
    const std::string key = "domain.vertices";
    Points vertices = PointList(*Find(root, "domain", "vertices", true), key, "the vertices");
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      if (vertices[k].cwiseAbs().maxCoeff() > kMaxCoordinate) {
        Fail(key + "[" + std::to_string(k) + "]",
             "has a coordinate beyond 1e100 in magnitude, where the moments (length^3) overflow",
             "rescale the domain to coordinates within 1e100");
      }
    }
    try {
      return ConvexPolygon(std::move(vertices));
    } catch (const std::invalid_argument& error) {
      // ConvexPolygon's messages say what is wrong and often how to fix it
      // ("...; remove the duplicate"); drop its class-name prefix and add a
      // generic fix only when it has none.
      std::string what = OneLine(error.what());
      const std::string prefix = "ConvexPolygon: ";
      if (what.rfind(prefix, 0) == 0) what.erase(0, prefix.size());
      const std::size_t fix_at = what.find("; ");
      if (fix_at != std::string::npos) {
        Fail(key, what.substr(0, fix_at), what.substr(fix_at + 2));
      }
      Fail(key, what, "give at least 3 distinct vertices of a convex polygon, in order");
    }
  }

  Scenario Build(const toml::table& root) const {
    CheckKeys(root);
    ConvexPolygon domain = Domain(root);
    GameState initial;
    initial.p = Team(root, "agents", domain, /*distinct=*/true);
    initial.s = Team(root, "adversaries", domain, /*distinct=*/false);
    std::vector<double> agent_weight;
    std::vector<double> adversary_weight;
    const double k_p = Gains(root, "agents", initial.p.size(), agent_weight);
    const double k_s = Gains(root, "adversaries", initial.s.size(), adversary_weight);
    const toml::node* sigma_node = Find(root, "adversaries", "sigma", false);
    const toml::node* covariance_node = Find(root, "adversaries", "covariance", false);
    if (sigma_node != nullptr && covariance_node != nullptr) {
      Fail("adversaries.covariance",
           "given together with adversaries.sigma",
           "give either sigma (isotropic, Sigma = sigma^2 I) or covariance, not both");
    }
    std::vector<double> sigma;
    std::vector<Eigen::Matrix2d> covariance;
    if (covariance_node != nullptr) {
      covariance = Covariance(*covariance_node, initial.s.size(), domain.diameter());
      // The display scale of GameParameters::sigma: (det Sigma_j)^{1/4}.
      for (const Eigen::Matrix2d& matrix : covariance) {
        sigma.push_back(std::sqrt(GaussianCovariance::FromMatrix(matrix).det_chol));
      }
    } else {
      sigma = Sigma(*Find(root, "adversaries", "sigma", true), initial.s.size(), domain.diameter());
    }
    SimulationOptions simulation = Simulation(root);
    if (simulation.path_tolerance < 0.0) {
      simulation.path_tolerance = kDefaultPathToleranceRel * domain.diameter();
    }
    simulation.tau_p = Delay(root, "agents");
    simulation.tau_s = Delay(root, "adversaries");
    for (const auto& [key, tau] : {std::pair{"agents.delay", simulation.tau_p},
                                   std::pair{"adversaries.delay", simulation.tau_s}}) {
      // A delay that is tiny against the run is most likely a typo
      // (kMaxDelaySteps, dde_integrator.h).
      if (tau > 0.0 && simulation.t_end / tau > kMaxDelaySteps) {
        Fail(key,
             "is " + FormatNumber(tau) + ", below 1e-7 of t_end = " +
                 FormatNumber(simulation.t_end) + " (most likely a typo)",
             "use a delay >= t_end / 1e7 = " + FormatNumber(simulation.t_end / kMaxDelaySteps) +
                 ", or 0 for none");
      }
    }
    GameParameters params{std::move(domain), k_p, k_s, std::move(sigma)};
    params.covariance = std::move(covariance);
    params.agent_gain_weight = std::move(agent_weight);
    params.adversary_gain_weight = std::move(adversary_weight);
    params.agent_max_speed = MaxSpeed(root, "agents");
    params.adversary_max_speed = MaxSpeed(root, "adversaries");
    params.importance = Importance(root, params.domain);
    return Scenario{source_, std::move(params), std::move(initial), simulation};
  }

 private:
  std::string source_;
  std::set<std::string> overridden_;
};

// Keys whose --set value is a TOML array (a covariance matrix or a list of
// them) rather than one number.
const std::set<std::string>& ArrayOverridableKeys() {
  static const std::set<std::string> keys = {"adversaries.covariance"};
  return keys;
}

// The keys a --set of `key` displaces: sigma and covariance are alternatives,
// so setting one removes the other from the file's [adversaries].
std::string DisplacedKey(const std::string& key) {
  if (key == "adversaries.sigma") return "covariance";
  if (key == "adversaries.covariance") return "sigma";
  return "";
}

// Parses a --set value: one TOML number (integer, float, inf, nan), kept as
// the node TOML gives so that the validator checks it exactly as if it were
// in the file (range, integers beyond 2^53). The text is a value, never a
// document: a newline would let it append tables and keys.
std::optional<toml::table> ParseOverrideValue(const std::string& text, bool allow_array) {
  if (text.find_first_of("\n\r") != std::string::npos) return std::nullopt;
  toml::parse_result parsed;
#if TOML_EXCEPTIONS
  try {
    parsed = toml::parse("x = " + text);
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
#else
  parsed = toml::parse("x = " + text);
  if (!parsed) return std::nullopt;
#endif
  toml::table& parsed_table = parsed;
  toml::table table = std::move(parsed_table);
  const toml::node* node = table.get("x");
  if (table.size() != 1 || node == nullptr ||
      (!node->is_integer() && !node->is_floating_point() && !(allow_array && node->is_array()))) {
    return std::nullopt;
  }
  return table;
}

void ApplyOverrides(toml::table& root,
                    const ScenarioOverrides& overrides,
                    const std::string& source) {
  const auto& keys = OverridableKeys();
  const auto& array_keys = ArrayOverridableKeys();
  for (const auto& [key, text] : overrides) {
    const std::string flag = "--set " + EchoKey(key);
    const bool is_array = array_keys.count(key) != 0;
    if (keys.count(key) == 0 && !is_array) {
      std::vector<std::string> allowed(keys.begin(), keys.end());
      allowed.insert(allowed.end(), array_keys.begin(), array_keys.end());
      throw ScenarioError(source + ": " + flag + ": unknown or non-scalar key; --set accepts " +
                          Join(allowed));
    }
    if (is_array) {
      std::optional<toml::table> parsed = ParseOverrideValue(text, true);
      if (!parsed || !parsed->get("x")->is_array()) {
        throw ScenarioError(source + ": " + flag + ": cannot parse value '" + EchoKey(text) +
                            "' as one TOML array; write e.g. " + key +
                            "=[[400, 100], [100, 100]] (one matrix for all adversaries)");
      }
      const std::size_t dot = key.find('.');
      const std::string table_name = key.substr(0, dot);
      toml::node* section = root.get(table_name);
      if (section == nullptr) {
        root.insert_or_assign(table_name, toml::table{});
        section = root.get(table_name);
      }
      if (!section->is_table()) continue;  // reported by the validator
      section->as_table()->erase(DisplacedKey(key));
      section->as_table()->insert_or_assign(key.substr(dot + 1), *parsed->get("x")->as_array());
      continue;
    }
    const bool allow_array = ListKeys().count(key) > 0;
    std::optional<toml::table> parsed = ParseOverrideValue(text, allow_array);
    if (!parsed) {
      if (key.size() > 10 && key.compare(key.size() - 10, 10, ".positions") == 0) {
        throw ScenarioError(source + ": " + flag + ": cannot parse value '" + EchoKey(text) +
                            "' as a list of points; write " + key + "=[[x1, y1], [x2, y2]]");
      }
      throw ScenarioError(source + ": " + flag + ": cannot parse value '" + EchoKey(text) +
                          "' as one number" + (allow_array ? " or a TOML array" : "") +
                          "; write KEY=NUMBER, e.g. " + key + "=1.5");
    }
    const std::size_t dot = key.find('.');
    const std::string table_name = key.substr(0, dot);
    const std::string name = key.substr(dot + 1);
    toml::node* section = root.get(table_name);
    if (section == nullptr) {
      root.insert_or_assign(table_name, toml::table{});
      section = root.get(table_name);
    }
    if (!section->is_table()) continue;  // reported by the validator
    // A value replaces whatever was there, including a per-adversary sigma
    // list; positions replace a random draw (count, seed) and a count
    // replaces the positions.
    toml::table& team = *section->as_table();
    if (name == "positions") {
      team.erase("count");
      team.erase("seed");
    } else if (name == "count") {
      team.erase("positions");
    }
    // sigma and covariance are alternatives: setting one removes the other.
    if (!DisplacedKey(key).empty()) team.erase(DisplacedKey(key));
    toml::node& value = *parsed->get("x");
    if (value.is_array()) {
      section->as_table()->insert_or_assign(name, *value.as_array());
    } else if (value.is_integer()) {
      section->as_table()->insert_or_assign(name, *value.as_integer());
    } else {
      section->as_table()->insert_or_assign(name, *value.as_floating_point());
    }
  }
}

std::string ParseErrorMessage(const std::string& source, const toml::parse_error& error) {
  const auto& begin = error.source().begin;
  return source + ": line " + std::to_string(begin.line) + ", column " +
         std::to_string(begin.column) + ": " + OneLine(error.description()) +
         "; fix the TOML syntax there (see examples/*.toml)";
}

}  // namespace

Scenario ParseScenario(const std::string& toml_text,
                       const std::string& source,
                       const ScenarioOverrides& overrides) {
  toml::table root;
#if TOML_EXCEPTIONS
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& error) {
    throw ScenarioError(ParseErrorMessage(source, error));
  }
#else
  toml::parse_result parsed = toml::parse(toml_text, source);
  if (!parsed) throw ScenarioError(ParseErrorMessage(source, parsed.error()));
  root = std::move(parsed).table();
#endif
  ApplyOverrides(root, overrides, source);
  std::set<std::string> overridden;
  for (const auto& [key, value] : overrides) overridden.insert(key);
  return Validator(source, std::move(overridden)).Build(root);
}

Scenario LoadScenario(const std::string& path, const ScenarioOverrides& overrides) {
  std::error_code status_error;
  const auto status = std::filesystem::status(path, status_error);
  if (status_error || !std::filesystem::exists(status)) {
    throw ScenarioError(
        path + ": cannot read file: " + (status_error ? status_error.message() : "no such file") +
        "; check the path");
  }
  if (std::filesystem::is_directory(status)) {
    throw ScenarioError(path + ": cannot read file: is a directory; give a .toml scenario file");
  }
  // A FIFO or a device (/dev/zero) would block or never end.
  if (!std::filesystem::is_regular_file(status)) {
    throw ScenarioError(path +
                        ": cannot read file: not a regular file (a pipe, socket or device); "
                        "give a .toml scenario file");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, status_error);
  if (!status_error && size > kMaxScenarioBytes) {
    throw ScenarioError(path + ": file is " + std::to_string(size) + " bytes, more than the " +
                        std::to_string(kMaxScenarioBytes) +
                        " a scenario may have; give a scenario file, not a data file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(path + ": cannot read file: " + std::strerror(errno) +
                        "; check the path and its permissions");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ScenarioError(path + ": cannot read file: read error; check the file");
  }
  return ParseScenario(text.str(), path, overrides);
}

}  // namespace covgame
