// Figures of a finished run: reading the run directory, the display-only
// quantities (density grid, resampled states, centroid distances), gnuplot
// scripts for the static figures and the animation frames, and the calls to
// gnuplot and ffmpeg.
#include "covgame/render/figures.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"

namespace covgame {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---------------------------------------------------------------------------
// Reading the run directory.

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw RunDirError(path.string() +
                      ": cannot open (is this a `covgame simulate --out` directory?)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) {
    while (!field.empty() && (field.back() == '\r' || field.back() == ' ')) field.pop_back();
    while (!field.empty() && field.front() == ' ') field.erase(field.begin());
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// strtod accepts "inf", "nan" and %.17g output.
double ParseNumber(const std::string& field, const fs::path& file, int line_number) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (field.empty() || end == begin || *end != '\0') {
    throw RunDirError(file.string() + ":" + std::to_string(line_number) + ": '" + field +
                      "' is not a number");
  }
  return value;
}

// Looks up the first of several dotted key paths ("scenario.k_p") that exists.
const json* FindKey(const json& root, std::initializer_list<const char*> paths) {
  for (const char* dotted : paths) {
    const json* node = &root;
    std::string path(dotted);
    size_t start = 0;
    bool found = true;
    while (start <= path.size()) {
      const size_t dot = path.find('.', start);
      const std::string key =
          path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (!node->is_object() || !node->contains(key)) {
        found = false;
        break;
      }
      node = &(*node)[key];
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    if (found) return node;
  }
  return nullptr;
}

Points ParsePointList(const json& node, const std::string& what, const fs::path& file) {
  Points points;
  if (!node.is_array())
    throw RunDirError(file.string() + ": " + what + " must be a list of [x, y]");
  for (const json& item : node) {
    if (!item.is_array() || item.size() != 2 || !item[0].is_number() || !item[1].is_number()) {
      throw RunDirError(file.string() + ": " + what + " must be a list of [x, y]");
    }
    points.emplace_back(item[0].get<double>(), item[1].get<double>());
  }
  return points;
}

// Column index of `name` in the CSV header, or -1.
int ColumnIndex(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

int CountIndexedColumns(const std::vector<std::string>& header, char team) {
  int count = 0;
  while (ColumnIndex(header, team + std::to_string(count + 1) + "x") >= 0) ++count;
  return count;
}

// ---------------------------------------------------------------------------
// Running external programs.

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};

// Runs argv[0] (a full path) in `cwd` with stdin from /dev/null; stdout and
// stderr go to a pipe. `on_line` (optional) sees each output line as it comes.
ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const fs::path& cwd,
                         const std::function<void(const std::string&)>& on_line = nullptr) {
  std::vector<char*> c_argv;
  for (const std::string& arg : argv) c_argv.push_back(const_cast<char*>(arg.c_str()));
  c_argv.push_back(nullptr);
  const std::string cwd_string = cwd.string();

  int pipe_fd[2];
  if (pipe(pipe_fd) != 0)
    throw ExternalToolError(std::string("pipe failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    throw ExternalToolError(std::string("fork failed: ") + std::strerror(errno));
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

// Last few lines of a program's output, joined for a one-line error message.
std::string OutputTail(const std::string& output, int max_lines = 4) {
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

fs::path RequireProgram(const std::string& program, const std::string& debian_package) {
  const fs::path path = FindProgram(program);
  if (path.empty()) {
    throw ExternalToolError(program +
                            " not found on PATH: run scripts/setup.sh or `apt-get install " +
                            debian_package + "`");
  }
  return path;
}

void RunGnuplot(const fs::path& gnuplot,
                const fs::path& script,
                const fs::path& cwd,
                const std::function<void(const std::string&)>& on_line = nullptr) {
  const ProcessResult result =
      RunProcess({gnuplot.string(), script.filename().string()}, cwd, on_line);
  if (result.exit_code != 0) {
    throw ExternalToolError("gnuplot failed on " + script.filename().string() + ": " +
                            OutputTail(result.output));
  }
}

// ---------------------------------------------------------------------------
// Writing data and scripts.

// Full-precision number for data files; non-finite values become gnuplot's
// missing-data marker "NaN".
std::string Num(double value) {
  if (!std::isfinite(value)) return "NaN";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

struct Box {
  double x_min, x_max, y_min, y_max;
};

Box BoundingBox(const ConvexPolygon& domain) {
  Box box{std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  for (const Vec2& v : domain.vertices()) {
    box.x_min = std::min(box.x_min, v.x());
    box.x_max = std::max(box.x_max, v.x());
    box.y_min = std::min(box.y_min, v.y());
    box.y_max = std::max(box.y_max, v.y());
  }
  return box;
}

// Closed polygon as gnuplot lines, followed by a blank line.
void AppendPolygon(std::ostringstream& out, const Points& polygon) {
  if (polygon.empty()) return;
  for (const Vec2& v : polygon) out << Num(v.x()) << ' ' << Num(v.y()) << '\n';
  out << Num(polygon.front().x()) << ' ' << Num(polygon.front().y()) << "\n\n";
}

// Cells of the partition by p, or none when the state has no partition
// (coincident agents, an agent outside the domain).
std::vector<VoronoiCell> CellsOrEmpty(const ConvexPolygon& domain, const Points& p) {
  try {
    return ComputeClippedVoronoi(domain, p);
  } catch (const std::exception&) {
    return {};
  }
}

// Colours: agents orange (solid), adversaries green (dashed), as in the
// paper's Fig. "trajectories". Several shades so individual curves of the
// distance figure can be told apart.
constexpr const char* kAgentColor = "#e66100";
constexpr const char* kAdversaryColor = "#1a9850";
const std::vector<std::string> kAgentShades = {
    "#e66100", "#f4a582", "#b35806", "#fdb863", "#d95f02", "#8c510a"};
const std::vector<std::string> kAdversaryShades = {
    "#1a9850", "#66bd63", "#006837", "#a6d96a", "#00441b", "#41ab5d"};

// Light blue sequential palette for the risk density: stays pale so that the
// orange and green curves and the black cell edges remain readable.
constexpr const char* kDensityPalette =
    "set palette defined (0 '#ffffff', 1 '#deebf7', 2 '#9ecae1', 3 '#4292c6', 4 '#08519c')\n";

// A tick step of 1, 2, 2.5 or 5 times a power of ten that gives about
// `target` intervals over `span` (keeps tick labels of a paper-width figure
// from running into each other).
double NiceStep(double span, int target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double multiple : {1.0, 2.0, 2.5, 5.0}) {
    if (multiple * magnitude >= raw) return multiple * magnitude;
  }
  return 10.0 * magnitude;
}

// Smallest and largest positive finite values of a series (lo > hi if none).
std::pair<double, double> PositiveRange(const std::vector<double>& series) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  for (double v : series) {
    if (!std::isfinite(v) || v <= 0.0) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

// A series worth a log axis: its positive values span more than two decades
// and none is negative (zeros are dropped as missing points).
bool WantsLogScale(const std::vector<double>& series) {
  for (double v : series) {
    if (std::isfinite(v) && v < 0.0) return false;
  }
  const auto [lo, hi] = PositiveRange(series);
  return hi > 0.0 && hi / lo > 100.0;
}

// Log-axis settings for positive values in [lo, hi]: a range padded by 15%
// and tick labels at 1, 2, 5 x 10^k (1, 2, 3, 5, 7 x 10^k when the range is
// under a decade, as H(t) often is), so every log axis has labelled ticks.
std::string LogAxisSettings(char axis, double lo, double hi) {
  std::ostringstream gp;
  gp << "set logscale " << axis << "\n";
  if (!(hi > 0.0) || !(lo <= hi)) return gp.str();
  const double range_lo = lo / 1.15;
  const double range_hi = hi * 1.15;
  gp << "set " << axis << "range [" << Num(range_lo) << ":" << Num(range_hi) << "]\n";
  if (range_hi / range_lo > 1e4) {
    gp << "set format " << axis << " '10^{%T}'\n";
    return gp.str();
  }
  std::vector<double> ticks;
  for (int exponent = static_cast<int>(std::floor(std::log10(range_lo)));
       exponent <= static_cast<int>(std::ceil(std::log10(range_hi)));
       ++exponent) {
    const std::vector<double> multiples = range_hi / range_lo < 10.0
                                              ? std::vector<double>{1, 2, 3, 5, 7}
                                              : std::vector<double>{1, 2, 5};
    for (double multiple : multiples) {
      const double tick = multiple * std::pow(10.0, exponent);
      if (tick >= range_lo && tick <= range_hi) ticks.push_back(tick);
    }
  }
  gp << "set format " << axis << " '%g'\n";
  if (ticks.size() >= 2) {
    gp << "set " << axis << "tics (";
    for (size_t k = 0; k < ticks.size(); ++k) gp << (k ? ", " : "") << Num(ticks[k]);
    gp << ")\n";
  }
  gp << "set m" << axis << "tics 10\n";
  return gp.str();
}

std::string TimeAxisSettings(const RunData& run) {
  const double t0 = run.t.front();
  const double t1 = run.t.back() > t0 ? run.t.back() : t0 + 1.0;
  return "set xrange [" + Num(t0) + ":" + Num(t1) + "]\nset xlabel '{/:Italic t}'\n";
}

GnuplotFigure TrajectoriesFigure(const RunData& run, const PlotOptions& options) {
  GnuplotFigure figure;
  figure.name = "trajectories";
  const std::string& name = figure.name;
  const ConvexPolygon& domain = run.params.domain;
  const GameState& final_state = run.states.back();
  const int M = run.M();
  const int N = run.N();

  // Final partition and density (the figure shows where the run ended).
  std::ostringstream cells;
  for (const VoronoiCell& cell : CellsOrEmpty(domain, final_state.p))
    AppendPolygon(cells, cell.vertices);
  figure.data_files.emplace_back(
      name + "_cells.dat", "# x y: final clipped Voronoi cells, one block each\n" + cells.str());

  std::ostringstream boundary;
  AppendPolygon(boundary, domain.vertices());
  figure.data_files.emplace_back(name + "_domain.dat", "# x y: domain boundary\n" + boundary.str());

  const DensityGrid grid =
      RiskDensityGrid(run.params, final_state.s, options.density_grid, options.density_grid);
  std::ostringstream density;
  density << "# x y phibar: risk density at t_final (display grid; NaN outside the domain)\n";
  double density_max = 0.0;
  for (int iy = 0; iy < grid.ny; ++iy) {
    for (int ix = 0; ix < grid.nx; ++ix) {
      const double v = grid.value[static_cast<size_t>(iy * grid.nx + ix)];
      if (std::isfinite(v)) density_max = std::max(density_max, v);
      density << Num(grid.x_min + (ix + 0.5) * grid.dx) << ' '
              << Num(grid.y_min + (iy + 0.5) * grid.dy) << ' ' << Num(v) << '\n';
    }
    density << '\n';
  }
  figure.data_files.emplace_back(name + "_density.dat", density.str());

  // Trajectories, one index block per agent / adversary.
  const std::vector<int> rows = SubsampleIndices(run.size(), 20000);
  auto paths = [&](int count, bool agents) {
    std::ostringstream out;
    out << "# t x y: one block (index) per " << (agents ? "agent p_i" : "adversary s_j") << "\n";
    for (int k = 0; k < count; ++k) {
      for (int row : rows) {
        const Vec2& q = agents ? run.states[static_cast<size_t>(row)].p[static_cast<size_t>(k)]
                               : run.states[static_cast<size_t>(row)].s[static_cast<size_t>(k)];
        out << Num(run.t[static_cast<size_t>(row)]) << ' ' << Num(q.x()) << ' ' << Num(q.y())
            << '\n';
      }
      out << "\n\n";
    }
    return out.str();
  };
  figure.data_files.emplace_back(name + "_agents.dat", paths(M, true));
  figure.data_files.emplace_back(name + "_adversaries.dat", paths(N, false));

  std::ostringstream markers;
  markers << "# x y: index 0 agent starts, 1 agent ends, 2 adversary starts, 3 adversary ends\n";
  for (const Points* points :
       {&run.states.front().p, &final_state.p, &run.states.front().s, &final_state.s}) {
    for (const Vec2& q : *points) markers << Num(q.x()) << ' ' << Num(q.y()) << '\n';
    markers << "\n\n";
  }
  figure.data_files.emplace_back(name + "_markers.dat", markers.str());

  // The heat map is labelled in units of 10^e with e the decade of its
  // maximum, so the colour-box tick labels stay short ("0", "2", "4").
  const double density_top = density_max > 0.0 ? density_max : 1.0;
  const int density_exponent = static_cast<int>(std::floor(std::log10(density_top)));
  const double density_unit = std::pow(10.0, density_exponent);
  const Box box = BoundingBox(domain);
  const double span = std::max(box.x_max - box.x_min, box.y_max - box.y_min);
  std::ostringstream settings;
  settings << "M = " << M << "   # agents\nN = " << N << "   # adversaries\n"
           << "agent_color = '" << kAgentColor << "'\nadversary_color = '" << kAdversaryColor
           << "'\n"
           << "density_unit = " << Num(density_unit)
           << "   # colour box is labelled in these units\n"
           << "set xrange [" << Num(box.x_min) << ":" << Num(box.x_max) << "]\n"
           << "set yrange [" << Num(box.y_min) << ":" << Num(box.y_max) << "]\n"
           << "set xtics " << Num(NiceStep(span, 3)) << "\nset ytics " << Num(NiceStep(span, 3))
           << "\n"
           << "set size ratio -1\n"
           << "unset grid\n"
           << "set xlabel '{/:Italic x}' offset 0,0.4\nset ylabel '{/:Italic y}' offset 0.8,0\n"
           << kDensityPalette << "set cbrange [0:" << Num(density_top / density_unit) << "]\n"
           << "set cbtics " << Num(NiceStep(density_top / density_unit, 2)) << "\n"
           << "set format cb '%g'\n"
           << "set colorbox user origin graph 1.04, graph 0 size character 1.2, graph 0.36\n"
           << "set label 10 '{/:Italic φ̄} [10^{" << density_exponent
           << "}]' at graph 1.02, graph 0.43 left\n"
           << "set key outside right top Left reverse width -1 samplen 1.8\n"
           << "set rmargin at screen 0.64\n";
  std::ostringstream plot;
  plot << "plot '" << name << "_density.dat' using 1:2:($3/density_unit) with image notitle, \\\n"
       << "     '" << name << "_cells.dat' using 1:2 with lines lc rgb '#303030' lw 1 notitle, \\\n"
       << "     '" << name
       << "_domain.dat' using 1:2 with lines lc rgb 'black' lw 1.5 notitle, \\\n"
       << "     for [i=0:M-1] '" << name
       << "_agents.dat' index i using 2:3 with lines lc rgb agent_color"
       << " lw 1.5 dt solid title (i == 0 ? 'agents {/:Italic p}_{/:Italic i}' : ''), \\\n"
       << "     for [j=0:N-1] '" << name << "_adversaries.dat' index j using 2:3 with lines"
       << " lc rgb adversary_color lw 1.5 dt (5,3) title (j == 0 ? 'adversaries {/:Italic "
          "s}_{/:Italic j}' : ''), \\\n"
       << "     '" << name
       << "_markers.dat' index 0 using 1:2 with points pt 8 ps 1.6 lc rgb agent_color title "
          "'{/:Italic p}_{/:Italic i} start', \\\n"
       << "     '" << name
       << "_markers.dat' index 1 using 1:2 with points pt 9 ps 1.8 lc rgb agent_color title "
          "'{/:Italic p}_{/:Italic i} end', \\\n"
       << "     '" << name
       << "_markers.dat' index 2 using 1:2 with points pt 6 ps 1.4 lc rgb adversary_color title "
          "'{/:Italic s}_{/:Italic j} start', \\\n"
       << "     '" << name
       << "_markers.dat' index 3 using 1:2 with points pt 7 ps 1.0 lc rgb adversary_color title "
          "'{/:Italic s}_{/:Italic j} end'";
  figure.script =
      GnuplotFigureScript(name,
                          "trajectories over the final Voronoi partition and risk density",
                          settings.str(),
                          plot.str());
  return figure;
}

GnuplotFigure DistanceFigure(const RunData& run, const PlotOptions& options) {
  GnuplotFigure figure;
  figure.name = "distance";
  const std::string& name = figure.name;
  const CentroidDistances distances = ComputeCentroidDistances(run, options.max_distance_samples);
  const int M = run.M();
  const int N = run.N();
  std::ostringstream data;
  data << "# t |c^p_1-p_1| ... |c^p_M-p_M| |c^s_1-s_1| ... |c^s_N-s_N|  (M = " << M << ", N = " << N
       << ")\n";
  std::vector<double> all;
  for (size_t k = 0; k < distances.t.size(); ++k) {
    data << Num(distances.t[k]);
    for (int i = 0; i < M; ++i) {
      data << ' ' << Num(distances.agent[static_cast<size_t>(i)][k]);
      all.push_back(distances.agent[static_cast<size_t>(i)][k]);
    }
    for (int j = 0; j < N; ++j) {
      data << ' ' << Num(distances.adversary[static_cast<size_t>(j)][k]);
      all.push_back(distances.adversary[static_cast<size_t>(j)][k]);
    }
    data << '\n';
  }
  figure.data_files.emplace_back(name + ".dat", data.str());

  auto shade_array = [](const std::string& array_name, const std::vector<std::string>& shades) {
    std::ostringstream out;
    out << "array " << array_name << "[" << shades.size() << "] = [";
    for (size_t k = 0; k < shades.size(); ++k) out << (k ? ", " : "") << "'" << shades[k] << "'";
    out << "]\n";
    return out.str();
  };
  // Converging runs fall by many decades within a few time units; a log axis
  // shows the whole approach, a linear one only the first moments.
  const bool log_scale = WantsLogScale(all);
  const auto [lo, hi] = PositiveRange(all);
  std::ostringstream settings;
  settings << "M = " << M << "   # agents: columns 2..M+1\nN = " << N
           << "   # adversaries: columns M+2..M+N+1\n"
           << shade_array("agent_shade", kAgentShades)
           << shade_array("adversary_shade", kAdversaryShades) << TimeAxisSettings(run)
           << "set ylabel 'distance to centroid'\n"
           << "set key top right opaque box lc rgb '#cccccc'\n"
           << (log_scale ? LogAxisSettings('y', lo, hi) : "set yrange [0:*]\n");
  std::ostringstream plot;
  plot << "plot for [i=1:M] '" << name << ".dat' using 1:(column(i+1)) with lines lw 1.5 dt solid"
       << " lc rgb agent_shade[(i-1)%|agent_shade|+1]"
       << " title (i == 1 ? '‖{/:Italic c}@^{p}_{/:Italic i} − {/:Italic p}_{/:Italic i}‖' : ''), "
          "\\\n"
       << "     for [j=1:N] '" << name << ".dat' using 1:(column(M+j+1)) with lines lw 1.5 dt (5,3)"
       << " lc rgb adversary_shade[(j-1)%|adversary_shade|+1]"
       << " title (j == 1 ? '‖{/:Italic c}@^{s}_{/:Italic j} − {/:Italic s}_{/:Italic j}‖' : '')";
  if (distances.t.empty()) plot.str("plot 0 notitle");
  figure.script = GnuplotFigureScript(
      name,
      "distances of agents and adversaries to their centroids (paper, Fig. distance)",
      settings.str(),
      plot.str());
  return figure;
}

std::string SeriesData(const RunData& run,
                       const std::vector<double>& series,
                       const std::string& column_name,
                       bool positive_only) {
  std::ostringstream data;
  data << "# t " << column_name << "\n";
  for (int k = 0; k < run.size(); ++k) {
    const double v = series[static_cast<size_t>(k)];
    data << Num(run.t[static_cast<size_t>(k)]) << ' '
         << ((positive_only && !(v > 0.0)) ? "NaN" : Num(v)) << '\n';
  }
  return data.str();
}

GnuplotFigure PayoffFigure(const RunData& run) {
  GnuplotFigure figure;
  figure.name = "payoff";
  figure.data_files.emplace_back("payoff.dat", SeriesData(run, run.H, "H", true));
  const auto [lo, hi] = PositiveRange(run.H);
  std::ostringstream settings;
  settings << TimeAxisSettings(run) << LogAxisSettings('y', lo, hi) << "set ylabel '{/:Italic H}'\n"
           << "set key top right\n";
  const std::string plot =
      "plot 'payoff.dat' using 1:2 with lines lc rgb '#2c3e91' lw 1.5 title '{/:Italic "
      "H}({/:Italic t})'";
  figure.script = GnuplotFigureScript(
      figure.name, "game payoff H(t) on a logarithmic axis (paper, Fig. H)", settings.str(), plot);
  return figure;
}

GnuplotFigure LyapunovFigure(const RunData& run) {
  GnuplotFigure figure;
  figure.name = "lyapunov_ratio";
  figure.data_files.emplace_back(
      "lyapunov_ratio.dat",
      SeriesData(run, run.lyapunov_ratio, "lyapunov_ratio (inf written as NaN)", false));
  const double gamma = run.params.k_p / run.params.k_s;
  std::vector<double> with_gamma = run.lyapunov_ratio;
  with_gamma.push_back(gamma);
  const auto [lo, hi] = PositiveRange(with_gamma);
  std::ostringstream settings;
  settings << "gamma = " << Num(gamma) << "   # k_p / k_s of this run\n"
           << TimeAxisSettings(run)
           << (WantsLogScale(with_gamma) ? LogAxisSettings('y', lo, hi) : "set yrange [0:*]\n")
           << "set ylabel '{/:Italic γ}_c'\n"
           << "set key bottom right opaque box lc rgb '#cccccc'\n";
  const std::string plot =
      "plot 'lyapunov_ratio.dat' using 1:2 with lines lc rgb '#2c3e91' lw 1.5"
      " title 'Lyapunov ratio {/:Italic γ}_c({/:Italic t})', \\\n"
      "     gamma with lines lc rgb '#888888' dt (4,4) lw 1.5"
      " title '{/:Italic γ} = {/:Italic k}_p/{/:Italic k}_s'";
  figure.script = GnuplotFigureScript(
      figure.name,
      "Lyapunov ratio gamma_c(t): dH/dt < 0 exactly when gamma = k_p/k_s is above it",
      settings.str(),
      plot);
  return figure;
}

// ---------------------------------------------------------------------------
// Animation.

// Indents every line of a gnuplot snippet by two spaces (for a do-for body).
std::string Indented(const std::string& text) {
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  return out;
}

// Removes a directory tree when it goes out of scope.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix) {
    std::string pattern = (fs::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error(std::string("cannot create a temporary directory: ") +
                               std::strerror(errno));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

class ProgressBar {
 public:
  ProgressBar(bool enabled, int total, std::string label)
      : enabled_(enabled), total_(std::max(1, total)), label_(std::move(label)) {}
  void Update(int done) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    constexpr int kWidth = 30;
    const int filled = kWidth * done / total_;
    std::cerr << '\r' << label_ << " [" << std::string(static_cast<size_t>(filled), '#')
              << std::string(static_cast<size_t>(kWidth - filled), '.') << "] " << done << '/'
              << total_ << std::flush;
  }
  void Finish(const std::string& message) {
    if (enabled_) std::cerr << '\r' << message << std::string(40, ' ') << '\n' << std::flush;
  }

 private:
  bool enabled_;
  int total_;
  std::string label_;
  std::mutex mutex_;
};

bool FfmpegHasEncoder(const fs::path& ffmpeg, const std::string& encoder) {
  const ProcessResult result =
      RunProcess({ffmpeg.string(), "-hide_banner", "-encoders"}, fs::current_path());
  std::istringstream stream(result.output);
  std::string line;
  while (std::getline(stream, line)) {
    std::istringstream fields(line);
    std::string flags, name;
    fields >> flags >> name;
    if (name == encoder) return true;
  }
  return false;
}

std::string FormatFps(double fps) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", fps);
  return buffer;
}

// A sibling temp name in the same directory, so rename() is atomic.
fs::path TempSibling(const fs::path& target) {
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(getpid());
  return target.parent_path() / name;
}

void RunFfmpeg(const fs::path& ffmpeg,
               std::vector<std::string> args,
               const fs::path& cwd,
               const std::string& what) {
  args.insert(args.begin(),
              {ffmpeg.string(), "-hide_banner", "-loglevel", "error", "-nostdin", "-y"});
  const ProcessResult result = RunProcess(args, cwd);
  if (result.exit_code != 0)
    throw ExternalToolError("ffmpeg failed writing " + what + ": " + OutputTail(result.output));
}

}  // namespace

// ---------------------------------------------------------------------------
// Public functions.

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

RunData LoadRunDir(const fs::path& run_dir) {
  if (!fs::is_directory(run_dir)) {
    throw RunDirError(run_dir.string() +
                      ": not a directory (expected the --out directory of `covgame simulate`)");
  }
  const fs::path summary_path = run_dir / "summary.json";
  const fs::path csv_path = run_dir / "trajectory.csv";

  json summary;
  try {
    summary = json::parse(ReadWholeFile(summary_path));
  } catch (const json::parse_error& error) {
    throw RunDirError(summary_path.string() + ": invalid JSON: " + error.what());
  }

  // CSV: columns found by name, so extra columns are ignored.
  std::ifstream csv(csv_path);
  if (!csv)
    throw RunDirError(csv_path.string() +
                      ": cannot open (is this a `covgame simulate --out` directory?)");
  std::string line;
  if (!std::getline(csv, line))
    throw RunDirError(csv_path.string() + ": empty file, expected a header line");
  const std::vector<std::string> header = SplitCsvLine(line);
  const int col_t = ColumnIndex(header, "t");
  const int col_H = ColumnIndex(header, "H");
  const int col_ratio = ColumnIndex(header, "lyapunov_ratio");
  const int M = CountIndexedColumns(header, 'p');
  const int N = CountIndexedColumns(header, 's');
  if (col_t < 0 || col_H < 0)
    throw RunDirError(csv_path.string() + ": header must contain columns t and H");
  if (M < 1 || N < 1) {
    throw RunDirError(csv_path.string() +
                      ": header must contain p1x,p1y,... and s1x,s1y,... columns");
  }
  std::vector<int> col_p, col_s;  // x column; y is looked up too
  std::vector<int> col_py, col_sy;
  for (int i = 1; i <= M; ++i) {
    col_p.push_back(ColumnIndex(header, "p" + std::to_string(i) + "x"));
    col_py.push_back(ColumnIndex(header, "p" + std::to_string(i) + "y"));
  }
  for (int j = 1; j <= N; ++j) {
    col_s.push_back(ColumnIndex(header, "s" + std::to_string(j) + "x"));
    col_sy.push_back(ColumnIndex(header, "s" + std::to_string(j) + "y"));
  }
  if (std::find(col_py.begin(), col_py.end(), -1) != col_py.end() ||
      std::find(col_sy.begin(), col_sy.end(), -1) != col_sy.end()) {
    throw RunDirError(csv_path.string() + ": every pNx / sNx column needs its pNy / sNy partner");
  }

  std::vector<double> t, H, ratio;
  std::vector<GameState> states;
  int line_number = 1;
  while (std::getline(csv, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    if (fields.size() != header.size()) {
      throw RunDirError(csv_path.string() + ":" + std::to_string(line_number) + ": " +
                        std::to_string(fields.size()) + " fields, header has " +
                        std::to_string(header.size()));
    }
    auto get = [&](int col) {
      return ParseNumber(fields[static_cast<size_t>(col)], csv_path, line_number);
    };
    t.push_back(get(col_t));
    H.push_back(get(col_H));
    ratio.push_back(col_ratio >= 0 ? get(col_ratio) : std::numeric_limits<double>::quiet_NaN());
    GameState state;
    for (int i = 0; i < M; ++i)
      state.p.emplace_back(get(col_p[static_cast<size_t>(i)]), get(col_py[static_cast<size_t>(i)]));
    for (int j = 0; j < N; ++j)
      state.s.emplace_back(get(col_s[static_cast<size_t>(j)]), get(col_sy[static_cast<size_t>(j)]));
    if (!t.empty() && t.size() > 1 && t.back() < t[t.size() - 2]) {
      throw RunDirError(csv_path.string() + ":" + std::to_string(line_number) + ": t decreases");
    }
    states.push_back(std::move(state));
  }
  if (t.empty()) throw RunDirError(csv_path.string() + ": no data rows");

  // Scenario parameters.
  const json* vertices = FindKey(summary, {"scenario.domain.vertices", "domain.vertices"});
  if (vertices == nullptr)
    throw RunDirError(summary_path.string() + ": missing scenario.domain.vertices");
  Points domain_vertices = ParsePointList(*vertices, "scenario.domain.vertices", summary_path);
  auto number_at = [&](std::initializer_list<const char*> paths, const char* name) {
    const json* node = FindKey(summary, paths);
    if (node == nullptr || !node->is_number())
      throw RunDirError(summary_path.string() + ": missing number " + name);
    return node->get<double>();
  };
  const double k_p =
      number_at({"scenario.agents.gain", "scenario.k_p", "k_p"}, "scenario.agents.gain (k_p)");
  const double k_s = number_at({"scenario.adversaries.gain", "scenario.k_s", "k_s"},
                               "scenario.adversaries.gain (k_s)");
  std::vector<double> sigma;
  const json* sigma_node =
      FindKey(summary, {"scenario.adversaries.sigma", "scenario.sigma", "sigma"});
  if (sigma_node == nullptr)
    throw RunDirError(summary_path.string() + ": missing scenario.adversaries.sigma");
  if (sigma_node->is_number()) {
    sigma.assign(static_cast<size_t>(N), sigma_node->get<double>());
  } else if (sigma_node->is_array()) {
    for (const json& v : *sigma_node) {
      if (!v.is_number())
        throw RunDirError(summary_path.string() + ": scenario.sigma must hold numbers");
      sigma.push_back(v.get<double>());
    }
    if (sigma.size() == 1 && N > 1) sigma.assign(static_cast<size_t>(N), sigma.front());
  }
  if (static_cast<int>(sigma.size()) != N) {
    throw RunDirError(summary_path.string() + ": scenario.sigma has " +
                      std::to_string(sigma.size()) + " values but trajectory.csv has " +
                      std::to_string(N) + " adversaries");
  }
  for (double value : sigma) {
    if (!(value > 0.0))
      throw RunDirError(summary_path.string() + ": scenario.sigma values must be > 0");
  }
  if (const json* agents = FindKey(summary, {"final.agents"});
      agents && agents->is_array() && static_cast<int>(agents->size()) != M) {
    throw RunDirError(summary_path.string() + ": final.agents has " +
                      std::to_string(agents->size()) + " entries but trajectory.csv has " +
                      std::to_string(M) + " agents");
  }

  std::optional<ConvexPolygon> domain;
  try {
    domain.emplace(std::move(domain_vertices));
  } catch (const std::invalid_argument& error) {
    throw RunDirError(summary_path.string() + ": scenario.domain: " + error.what());
  }
  auto string_at = [&](const char* key) {
    const json* node = FindKey(summary, {key});
    return node && node->is_string() ? node->get<std::string>() : std::string();
  };
  return RunData{
      .run_dir = run_dir,
      .status = string_at("status"),
      .reason = string_at("reason"),
      .params =
          GameParameters{.domain = std::move(*domain), .k_p = k_p, .k_s = k_s, .sigma = sigma},
      .t = std::move(t),
      .H = std::move(H),
      .lyapunov_ratio = std::move(ratio),
      .states = std::move(states)};
}

namespace {
// Index k and weight w with t between t[k] and t[k+1]: value = (1-w) a_k + w a_{k+1}.
std::pair<int, double> Bracket(const std::vector<double>& times, double t) {
  const int n = static_cast<int>(times.size());
  if (n == 1 || t <= times.front()) return {0, 0.0};
  if (t >= times.back()) return {n - 1, 0.0};
  const int k =
      static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double span = times[static_cast<size_t>(k + 1)] - times[static_cast<size_t>(k)];
  return {k, span > 0.0 ? (t - times[static_cast<size_t>(k)]) / span : 0.0};
}
}  // namespace

GameState InterpolateState(const RunData& run, double t) {
  const auto [k, w] = Bracket(run.t, t);
  GameState state = run.states[static_cast<size_t>(k)];
  if (w == 0.0) return state;
  const GameState& next = run.states[static_cast<size_t>(k + 1)];
  for (size_t i = 0; i < state.p.size(); ++i) state.p[i] = (1.0 - w) * state.p[i] + w * next.p[i];
  for (size_t j = 0; j < state.s.size(); ++j) state.s[j] = (1.0 - w) * state.s[j] + w * next.s[j];
  return state;
}

double InterpolateSeries(const RunData& run, const std::vector<double>& series, double t) {
  const auto [k, w] = Bracket(run.t, t);
  if (w == 0.0) return series[static_cast<size_t>(k)];
  return (1.0 - w) * series[static_cast<size_t>(k)] + w * series[static_cast<size_t>(k + 1)];
}

DensityGrid RiskDensityGrid(const GameParameters& params, const Points& s, int nx, int ny) {
  if (nx < 1 || ny < 1) throw std::invalid_argument("RiskDensityGrid: nx and ny must be >= 1");
  const Box box = BoundingBox(params.domain);
  DensityGrid grid;
  grid.x_min = box.x_min;
  grid.y_min = box.y_min;
  grid.nx = nx;
  grid.ny = ny;
  grid.dx = (box.x_max - box.x_min) / nx;
  grid.dy = (box.y_max - box.y_min) / ny;
  grid.value.assign(static_cast<size_t>(nx) * static_cast<size_t>(ny),
                    std::numeric_limits<double>::quiet_NaN());
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 q(grid.x_min + (ix + 0.5) * grid.dx, grid.y_min + (iy + 0.5) * grid.dy);
      if (!params.domain.Contains(q)) continue;
      double phibar = 0.0;
      for (size_t j = 0; j < s.size(); ++j) {
        const double sigma2 = params.sigma[j] * params.sigma[j];
        phibar += std::exp(-(q - s[j]).squaredNorm() / (2.0 * sigma2)) /
                  (2.0 * std::numbers::pi * sigma2);
      }
      grid.value[static_cast<size_t>(iy * nx + ix)] = phibar;
    }
  }
  return grid;
}

std::vector<int> SubsampleIndices(int size, int max_count) {
  std::vector<int> indices;
  if (size <= 0) return indices;
  if (max_count < 2) max_count = 2;
  if (size <= max_count) {
    for (int k = 0; k < size; ++k) indices.push_back(k);
    return indices;
  }
  for (int k = 0; k < max_count; ++k) {
    const int index =
        static_cast<int>(std::llround(static_cast<double>(k) * (size - 1) / (max_count - 1)));
    if (indices.empty() || index != indices.back()) indices.push_back(index);
  }
  return indices;
}

CentroidDistances ComputeCentroidDistances(const RunData& run, int max_samples) {
  CentroidDistances distances;
  distances.agent.resize(static_cast<size_t>(run.M()));
  distances.adversary.resize(static_cast<size_t>(run.N()));
  for (int row : SubsampleIndices(run.size(), max_samples)) {
    const GameState& state = run.states[static_cast<size_t>(row)];
    GameEvaluation evaluation;
    try {
      evaluation = EvaluateGame(run.params, state);
    } catch (const std::invalid_argument&) {
      continue;  // no partition at this state
    }
    distances.t.push_back(run.t[static_cast<size_t>(row)]);
    for (int i = 0; i < run.M(); ++i) {
      distances.agent[static_cast<size_t>(i)].push_back(
          (evaluation.centroid_p[static_cast<size_t>(i)] - state.p[static_cast<size_t>(i)]).norm());
    }
    for (int j = 0; j < run.N(); ++j) {
      distances.adversary[static_cast<size_t>(j)].push_back(
          (evaluation.centroid_s[static_cast<size_t>(j)] - state.s[static_cast<size_t>(j)]).norm());
    }
  }
  return distances;
}

std::string GnuplotFigureScript(const std::string& name,
                                const std::string& description,
                                const std::string& settings,
                                const std::string& plot_command) {
  std::ostringstream gp;
  gp << "# covgame plot: " << description << ".\n"
     << "# Edit freely and run `gnuplot " << name << ".gp` in this directory to rebuild\n"
     << "# " << name << ".png (" << kFigureWidthPx << "x" << kFigureHeightPx
     << " px = 3.5in x 2.6in at 300 dpi) and " << name << ".svg.\n"
     << "set encoding utf8\n"
     << "set datafile missing 'NaN'\n"
     << "set border lw 1.5\n"
     << "set tics out nomirror\n"
     << "set grid lc rgb '#dddddd' lw 1\n"
     << "set key samplen 2.5 spacing 1.1\n"
     << settings
     << "\n"
     // The plot command is emitted once and replayed on the second terminal.
     << "set terminal pngcairo size " << kFigureWidthPx << "," << kFigureHeightPx
     << " enhanced font 'DejaVu Sans,22' linewidth 2\n"
     << "set output '" << name << ".png'\n"
     << plot_command << "\n"
     << "set terminal svg size 700,520 enhanced font 'DejaVu Sans,15' linewidth 1.4 background "
        "'#ffffff'\n"
     << "set output '" << name << ".svg'\n"
     << "replot\n"
     << "set output\n";
  return gp.str();
}

std::vector<fs::path> RenderGnuplotFigures(const std::vector<GnuplotFigure>& figures,
                                           const fs::path& out_dir) {
  const fs::path gnuplot = RequireProgram("gnuplot", "gnuplot-nox");
  fs::create_directories(fs::absolute(out_dir).parent_path());
  // Everything is produced in a hidden sibling directory first, so that a
  // failing script leaves out_dir as it was; the files are then renamed in
  // (same file system, so each rename is atomic).
  const fs::path staging = TempSibling(fs::absolute(out_dir) / "covgame-plot");
  fs::remove_all(staging);
  fs::create_directories(staging);
  struct RemoveOnExit {
    fs::path path;
    ~RemoveOnExit() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } cleanup{staging};

  std::vector<std::string> produced;
  for (const GnuplotFigure& figure : figures) {
    for (const auto& [file_name, contents] : figure.data_files) {
      WriteTextFile(staging / file_name, contents);
      produced.push_back(file_name);
    }
    WriteTextFile(staging / (figure.name + ".gp"), figure.script);
    produced.push_back(figure.name + ".gp");
    RunGnuplot(gnuplot, staging / (figure.name + ".gp"), staging);
    for (const char* extension : {".png", ".svg"}) {
      const std::string image = figure.name + extension;
      std::error_code error;
      if (!fs::is_regular_file(staging / image, error) ||
          fs::file_size(staging / image, error) == 0) {
        throw ExternalToolError("gnuplot did not write " + image + " from " + figure.name + ".gp");
      }
      produced.push_back(image);
    }
  }
  fs::create_directories(out_dir);
  std::vector<fs::path> images;
  for (const std::string& file_name : produced) {
    fs::rename(staging / file_name, out_dir / file_name);
    const std::string extension = fs::path(file_name).extension().string();
    if (extension == ".png" || extension == ".svg") images.push_back(out_dir / file_name);
  }
  return images;
}

std::vector<GnuplotFigure> RunFigures(const RunData& run, const PlotOptions& options) {
  return {TrajectoriesFigure(run, options),
          DistanceFigure(run, options),
          PayoffFigure(run),
          LyapunovFigure(run)};
}

std::vector<fs::path> WritePlots(const RunData& run, const PlotOptions& options) {
  const fs::path dir = options.out_dir.empty() ? run.run_dir / "figures" : options.out_dir;
  return RenderGnuplotFigures(RunFigures(run, options), dir);
}

AnimationResult WriteAnimation(const RunData& run, const AnimationOptions& options) {
  if (!(options.fps > 0.0) || !(options.duration > 0.0)) {
    throw std::invalid_argument("--fps and --duration must be positive");
  }
  const long frame_count_long = std::lround(options.fps * options.duration);
  if (frame_count_long < 1 || frame_count_long > 100000) {
    throw std::invalid_argument("--fps x --duration must give between 1 and 100000 frames");
  }
  if (options.width % 2 != 0 || options.height % 2 != 0) {
    throw std::invalid_argument("animation width and height must be even (yuv420p)");
  }
  const int frames = static_cast<int>(frame_count_long);
  const fs::path gnuplot = RequireProgram("gnuplot", "gnuplot-nox");
  const fs::path ffmpeg = RequireProgram("ffmpeg", "ffmpeg");
  const fs::path out_file =
      options.out_file.empty() ? run.run_dir / "animation.mp4" : options.out_file;
  if (!out_file.parent_path().empty()) fs::create_directories(out_file.parent_path());

  TempDir temp("covgame-frames-");
  const fs::path& dir = temp.path();
  const ConvexPolygon& domain = run.params.domain;
  const int M = run.M();
  const int N = run.N();

  // Frame times, evenly spaced over the run.
  std::vector<double> frame_t(static_cast<size_t>(frames));
  std::vector<GameState> frame_state;
  const double t0 = run.t.front();
  const double t1 = run.t.back();
  for (int f = 0; f < frames; ++f) {
    frame_t[static_cast<size_t>(f)] = frames == 1 ? t1 : t0 + (t1 - t0) * f / (frames - 1);
    frame_state.push_back(InterpolateState(run, frame_t[static_cast<size_t>(f)]));
  }

  // Data: cells, positions and density per frame; trails and H(t) once.
  std::ostringstream cells, agents_now, adversaries_now, boundary;
  double density_max = 0.0;
  for (int f = 0; f < frames; ++f) {
    const GameState& state = frame_state[static_cast<size_t>(f)];
    const std::vector<VoronoiCell> frame_cells = CellsOrEmpty(domain, state.p);
    cells << "# frame " << f << "\n";
    if (frame_cells.empty()) cells << "NaN NaN\n\n";  // keeps the index numbering
    for (const VoronoiCell& cell : frame_cells) AppendPolygon(cells, cell.vertices);
    cells << "\n";
    for (const Vec2& q : state.p) agents_now << Num(q.x()) << ' ' << Num(q.y()) << '\n';
    for (const Vec2& q : state.s) adversaries_now << Num(q.x()) << ' ' << Num(q.y()) << '\n';
    agents_now << "\n\n";
    adversaries_now << "\n\n";

    const DensityGrid grid =
        RiskDensityGrid(run.params, state.s, options.density_grid, options.density_grid);
    std::vector<float> values(grid.value.size());
    for (size_t k = 0; k < values.size(); ++k) {
      values[k] = static_cast<float>(grid.value[k]);
      if (std::isfinite(grid.value[k])) density_max = std::max(density_max, grid.value[k]);
    }
    char file_name[64];
    std::snprintf(file_name, sizeof file_name, "density_%05d.bin", f);
    std::ofstream out(dir / file_name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(values.data()),
              static_cast<std::streamsize>(values.size() * sizeof(float)));
  }
  WriteTextFile(dir / "cells.dat", cells.str());
  WriteTextFile(dir / "agents_now.dat", agents_now.str());
  WriteTextFile(dir / "adversaries_now.dat", adversaries_now.str());
  AppendPolygon(boundary, domain.vertices());
  WriteTextFile(dir / "domain.dat", boundary.str());
  // Trails from every stored sample (t x y), not only the frame states, so
  // that a short video still shows the curved paths; the trail at frame f is
  // the samples with t <= T[f] (the marker sits at the interpolated position).
  std::ostringstream agent_trails, adversary_trails, payoff;
  auto trail = [&](std::ostringstream& out, bool agents, size_t index) {
    for (int k = 0; k < run.size(); ++k) {
      const GameState& state = run.states[static_cast<size_t>(k)];
      const Vec2& q = agents ? state.p[index] : state.s[index];
      out << Num(run.t[static_cast<size_t>(k)]) << ' ' << Num(q.x()) << ' ' << Num(q.y()) << '\n';
    }
    out << "\n\n";
  };
  for (int i = 0; i < M; ++i) trail(agent_trails, true, static_cast<size_t>(i));
  for (int j = 0; j < N; ++j) trail(adversary_trails, false, static_cast<size_t>(j));
  WriteTextFile(dir / "agent_trails.dat", agent_trails.str());
  WriteTextFile(dir / "adversary_trails.dat", adversary_trails.str());
  double H_min = std::numeric_limits<double>::infinity(), H_max = 0.0;
  for (int k = 0; k < run.size(); ++k) {
    const double h = run.H[static_cast<size_t>(k)];
    payoff << Num(run.t[static_cast<size_t>(k)]) << ' ' << (h > 0.0 ? Num(h) : "NaN") << '\n';
    if (h > 0.0 && std::isfinite(h)) {
      H_min = std::min(H_min, h);
      H_max = std::max(H_max, h);
    }
  }
  WriteTextFile(dir / "payoff.dat", payoff.str());
  const bool have_H = H_max > 0.0;

  // One script per worker; each renders every W-th frame and prints a line per frame.
  const Box box = BoundingBox(domain);
  const double tick_step = NiceStep(std::max(box.x_max - box.x_min, box.y_max - box.y_min), 4);
  const DensityGrid shape =
      RiskDensityGrid(run.params, {}, options.density_grid, options.density_grid);
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const int workers =
      static_cast<int>(std::min<unsigned>({hardware, 4u, static_cast<unsigned>(frames)}));
  std::ostringstream common;
  common << "set terminal pngcairo size " << options.width << "," << options.height
         << " enhanced font 'DejaVu Sans,16' linewidth 1.5 background '#ffffff'\n"
         << "set encoding utf8\nset datafile missing 'NaN'\nset print '-'\n"
         << "M = " << M << "\nN = " << N << "\nF = " << frames << "\n"
         << "array T[F]\narray HF[F]\n";
  for (int f = 0; f < frames; ++f) {
    common << "T[" << f + 1 << "] = " << Num(frame_t[static_cast<size_t>(f)]) << "; HF[" << f + 1
           << "] = " << Num(InterpolateSeries(run, run.H, frame_t[static_cast<size_t>(f)])) << "\n";
  }
  common << kDensityPalette << "set cbrange [0:" << Num(density_max > 0 ? density_max : 1.0)
         << "]\n";
  const std::string agent_color = kAgentColor;
  const std::string adversary_color = kAdversaryColor;
  for (int w = 0; w < workers; ++w) {
    std::ostringstream gp;
    gp << common.str() << "do for [f=" << w << ":F-1:" << workers << "] {\n"
       << "  set output sprintf('frame_%05d.png', f)\n"
       << "  set multiplot\n"
       // Main panel: the square domain on the left.
       << "  set origin 0,0\n  set size 0.6,1\n  set lmargin 8\n  set rmargin 2\n  set tmargin "
          "1.5\n  set bmargin 3\n"
       << "  unset logscale\n  unset colorbox\n  set size ratio -1\n  unset key\n  unset grid\n"
       << "  set xrange [" << Num(box.x_min) << ":" << Num(box.x_max) << "]\n"
       << "  set yrange [" << Num(box.y_min) << ":" << Num(box.y_max) << "]\n"
       << "  set xtics " << Num(tick_step) << "\n  set ytics " << Num(tick_step) << "\n"
       << "  set mxtics default\n  set mytics default\n  set format y '%g'\n"
       << "  set xlabel '{/:Italic x}' offset 0,0.5\n  set ylabel '{/:Italic y}' offset 1,0\n  set "
          "tics out nomirror\n"
       << "  plot sprintf('density_%05d.bin', f) binary array=(" << shape.nx << "," << shape.ny
       << ") format='%float32' origin=(" << Num(shape.x_min + 0.5 * shape.dx) << ","
       << Num(shape.y_min + 0.5 * shape.dy) << ") dx=" << Num(shape.dx) << " dy=" << Num(shape.dy)
       << " with image, \\\n"
       << "       'cells.dat' index f using 1:2 with lines lc rgb '#303030' lw 1, \\\n"
       << "       'domain.dat' using 1:2 with lines lc rgb 'black' lw 1.5, \\\n"
       << "       for [i=0:M-1] 'agent_trails.dat' index i using ($1 <= T[f+1] ? $2 : NaN):3 with "
          "lines lc rgb '"
       << agent_color << "' lw 1.5, \\\n"
       << "       for [j=0:N-1] 'adversary_trails.dat' index j using ($1 <= T[f+1] ? $2 : NaN):3 "
          "with lines lc rgb '"
       << adversary_color << "' lw 1.5 dt (6,4), \\\n"
       << "       'agents_now.dat' index f using 1:2 with points pt 9 ps 2.6 lc rgb '"
       << agent_color << "', \\\n"
       << "       'adversaries_now.dat' index f using 1:2 with points pt 7 ps 1.5 lc rgb '"
       << adversary_color
       << "'\n"
       // Side panel: time readout and H(t) with the current time marked.
       << "  set origin 0.6,0.12\n  set size 0.4,0.62\n  set size noratio\n  set lmargin 10\n  set "
          "rmargin 3\n"
       << "  set grid lc rgb '#dddddd'\n  set xrange [" << Num(t0) << ":"
       << Num(t1 > t0 ? t1 : t0 + 1) << "]\n"
       << "  set xtics autofreq\n"
       << (have_H ? Indented(LogAxisSettings('y', H_min, H_max))
                  : "  set autoscale y\n  set ytics autofreq\n")
       << "  set xlabel '{/:Italic t}'\n  set ylabel '{/:Italic H}' offset 1,0\n"
       << "  set label 1 sprintf('{/:Italic t} = %.2f', T[f+1]) at screen 0.64, screen 0.92 font "
          "',22'\n"
       << "  set label 2 sprintf('{/:Italic H} = %.5g', HF[f+1]) at screen 0.64, screen 0.85 font "
          "',18'\n"
       << "  set label 3 '" << M << " agents (triangles), " << N
       << " adversaries (circles)' at screen 0.64, screen 0.79 font ',13'\n"
       << "  plot 'payoff.dat' using 1:2 with lines lc rgb '#bbbbbb' lw 1.5, \\\n"
       << "       'payoff.dat' using 1:($1 <= T[f+1] ? $2 : NaN) with lines lc rgb '#2c3e91' lw 2, "
          "\\\n"
       << "       '+' using (T[f+1]):(HF[f+1]) every ::0::0 with points pt 7 ps 1.5 lc rgb "
          "'#2c3e91'\n"
       << "  unset label 1\n  unset label 2\n  unset label 3\n"
       << "  unset multiplot\n"
       << "  print sprintf('frame %d', f)\n"
       << "}\nset output\n";
    WriteTextFile(dir / ("frames_" + std::to_string(w) + ".gp"), gp.str());
  }

  ProgressBar progress(options.progress, frames, "rendering frames");
  std::atomic<int> done{0};
  std::vector<std::string> errors(static_cast<size_t>(workers));
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      try {
        RunGnuplot(gnuplot,
                   dir / ("frames_" + std::to_string(w) + ".gp"),
                   dir,
                   [&](const std::string& line) {
                     if (line.rfind("frame ", 0) == 0) progress.Update(++done);
                   });
      } catch (const std::exception& error) {
        errors[static_cast<size_t>(w)] = error.what();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (const std::string& error : errors) {
    if (!error.empty()) throw ExternalToolError(error);
  }
  progress.Finish("rendered " + std::to_string(frames) + " frames; encoding");

  AnimationResult result;
  result.frames = frames;
  result.codec = FfmpegHasEncoder(ffmpeg, "libx264") ? "libx264" : "mpeg4";
  const std::string fps = FormatFps(options.fps);
  std::vector<std::string> encode = {
      "-framerate", fps, "-i", "frame_%05d.png", "-c:v", result.codec};
  if (result.codec == "libx264") {
    encode.insert(encode.end(), {"-preset", "medium", "-crf", "20"});
  } else {
    encode.insert(encode.end(), {"-q:v", "3"});
  }
  const fs::path mp4_temp = TempSibling(fs::absolute(out_file));
  encode.insert(encode.end(),
                {"-pix_fmt",
                 "yuv420p",
                 "-r",
                 fps,
                 "-movflags",
                 "+faststart",
                 "-f",
                 "mp4",
                 mp4_temp.string()});
  try {
    RunFfmpeg(ffmpeg, encode, dir, out_file.filename().string());
    fs::rename(mp4_temp, out_file);
  } catch (...) {
    std::error_code ignored;
    fs::remove(mp4_temp, ignored);
    throw;
  }
  result.mp4 = out_file;

  if (options.gif) {
    fs::path gif_file = out_file;
    gif_file.replace_extension(".gif");
    const fs::path gif_temp = TempSibling(fs::absolute(gif_file));
    // Half-size, palette-optimised GIF at up to 15 frames per second.
    const std::string gif_fps = FormatFps(std::min(options.fps, 15.0));
    const std::string filter = "fps=" + gif_fps + ",scale=" + std::to_string(options.width / 2) +
                               ":-1:flags=lanczos,split[a][b];[a]palettegen[p];[b][p]paletteuse";
    try {
      RunFfmpeg(ffmpeg,
                {"-framerate",
                 fps,
                 "-i",
                 "frame_%05d.png",
                 "-vf",
                 filter,
                 "-f",
                 "gif",
                 gif_temp.string()},
                dir,
                gif_file.filename().string());
      fs::rename(gif_temp, gif_file);
    } catch (...) {
      std::error_code ignored;
      fs::remove(gif_temp, ignored);
      throw;
    }
    result.gif = gif_file;
  }
  if (options.progress)
    std::cerr << "wrote " << result.mp4.string()
              << (result.gif.empty() ? "" : " and " + result.gif.string()) << '\n';
  return result;
}

}  // namespace covgame
