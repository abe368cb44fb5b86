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
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"

namespace covgame {
namespace {

// A point counts as inside the closed domain when it is at most this far
// outside an edge, relative to the domain diameter. It only absorbs the
// rounding of coordinates typed in decimal (e.g. a point on an edge given
// with 17 digits); anything farther out is a user error.
constexpr double kPointInDomainRelativeSlack = 1e-12;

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
       {{"positions", true, "agent positions [[x, y], ...]"},
        {"gain", true, "agents' gain k_p > 0"}}},
      {"adversaries",
       {{"positions", true, "adversary positions [[x, y], ...]"},
        {"gain", true, "adversaries' gain k_s > 0"},
        {"sigma", true, "Gaussian spread sigma > 0, or one per adversary"}}},
      {"simulation",
       {{"t_end", false, "final time > 0"},
        {"output_dt", false, "sample interval in (0, t_end]"},
        {"rtol", false, "relative tolerance > 0"},
        {"atol", false, "absolute tolerance > 0"},
        {"converge_tol", false, "field max-norm stopping threshold >= 0"}}},
  };
  return schema;
}

// Scalar keys that --set may override.
const std::set<std::string>& OverridableKeys() {
  static const std::set<std::string> keys = {
      "agents.gain",
      "adversaries.gain",
      "adversaries.sigma",
      "simulation.t_end",
      "simulation.output_dt",
      "simulation.rtol",
      "simulation.atol",
      "simulation.converge_tol",
  };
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
    std::string shown_key = key;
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
    const double value = *node.value<double>();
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
      const double min_gap = kCoincidentSiteTolerance * domain.diameter();
      for (std::size_t a = 0; a < team.size(); ++a) {
        for (std::size_t b = a + 1; b < team.size(); ++b) {
          if ((team[a] - team[b]).norm() <= min_gap) {
            Fail(key + "[" + std::to_string(b) + "]",
                 "coincides with " + key + "[" + std::to_string(a) + "]",
                 "give every agent a distinct position");
          }
        }
      }
    }
    return team;
  }

  std::vector<double> Sigma(const toml::node& node, std::size_t num_adversaries) const {
    const std::string key = "adversaries.sigma";
    const std::string fix = "give the Gaussian spread sigma > 0 (length units)";
    if (const toml::array* list = node.as_array()) {
      if (list->size() != num_adversaries) {
        Fail(key,
             "has " + std::to_string(list->size()) + " values for " +
                 std::to_string(num_adversaries) + " adversaries",
             "give one sigma per adversary, or a single number for all");
      }
      std::vector<double> sigma;
      for (std::size_t k = 0; k < list->size(); ++k) {
        sigma.push_back(Positive(*list->get(k), key + "[" + std::to_string(k) + "]", fix));
      }
      return sigma;
    }
    return std::vector<double>(num_adversaries, Positive(node, key, fix));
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
    if (options.output_dt > options.t_end) {
      Fail("simulation.output_dt",
           "is " + FormatNumber(options.output_dt) +
               ", larger than t_end = " + FormatNumber(options.t_end),
           "choose output_dt <= t_end");
    }
    return options;
  }

  ConvexPolygon Domain(const toml::table& root) const {
    const std::string key = "domain.vertices";
    Points vertices = PointList(*Find(root, "domain", "vertices", true), key, "the vertices");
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
    const std::string gain_fix = "give a positive gain";
    const double k_p = Positive(*Find(root, "agents", "gain", true), "agents.gain", gain_fix);
    const double k_s =
        Positive(*Find(root, "adversaries", "gain", true), "adversaries.gain", gain_fix);
    std::vector<double> sigma = Sigma(*Find(root, "adversaries", "sigma", true), initial.s.size());
    SimulationOptions simulation = Simulation(root);
    return Scenario{source_,
                    GameParameters{std::move(domain), k_p, k_s, std::move(sigma)},
                    std::move(initial),
                    simulation};
  }

 private:
  std::string source_;
  std::set<std::string> overridden_;
};

// Parses a --set value: a TOML number (integer, float, inf, nan); the
// validator then checks its range.
bool ParseOverrideValue(const std::string& text, double& value) {
  // Full TOML parsing of "x = <text>" accepts exactly TOML's number syntax.
  toml::parse_result parsed;
#if TOML_EXCEPTIONS
  try {
    parsed = toml::parse("x = " + text);
  } catch (const toml::parse_error&) {
    return false;
  }
#else
  parsed = toml::parse("x = " + text);
  if (!parsed) return false;
#endif
  const toml::table& table = parsed;
  const toml::node* node = table.get("x");
  if (node == nullptr || (!node->is_integer() && !node->is_floating_point())) return false;
  value = *node->value<double>();
  return true;
}

void ApplyOverrides(toml::table& root,
                    const ScenarioOverrides& overrides,
                    const std::string& source) {
  const auto& keys = OverridableKeys();
  for (const auto& [key, text] : overrides) {
    const std::string flag = "--set " + key;
    if (keys.count(key) == 0) {
      std::vector<std::string> allowed(keys.begin(), keys.end());
      throw ScenarioError(source + ": " + flag + ": unknown or non-scalar key; --set accepts " +
                          Join(allowed));
    }
    double value = 0.0;
    if (!ParseOverrideValue(text, value)) {
      throw ScenarioError(source + ": " + flag + ": cannot parse value '" + OneLine(text) +
                          "' as a number; write KEY=NUMBER, e.g. " + key + "=1.5");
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
    // A scalar replaces whatever was there, including a per-adversary sigma list.
    section->as_table()->insert_or_assign(name, value);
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
