// Figures of a finished run (paper, Section 5 and its figures): reads the
// directory written by `covgame simulate --out DIR`, computes what to draw
// (clipped Voronoi cells, agent-centroid distances, the risk density on a grid)
// and renders it with gnuplot (static figures) and gnuplot + ffmpeg
// (animation).
//
// Everything here is display code: the numbers that define the game come from
// the library (ComputeClippedVoronoi, EvaluateGame); the density grid is only
// used to paint the heat map.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "covgame/game/game.h"
#include "covgame/geometry/types.h"

namespace covgame {

// A run directory that cannot be read: missing file, malformed CSV/JSON,
// inconsistent sizes. The message names the file and what is wrong; the CLI
// prints it and exits with code 2.
class RunDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An external program (gnuplot, ffmpeg) is missing or failed. The message is
// one line that says how to install it or what the program reported.
class ExternalToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run as stored on disk: the game parameters from summary.json and one
// sample per row of trajectory.csv.
struct RunData {
  std::filesystem::path run_dir;
  std::string status;  // summary.json "status" ("converged", "t_end", ...)
  std::string reason;  // summary.json "reason"
  GameParameters params;
  std::vector<double> t;               // sample times, non-decreasing
  std::vector<double> H;               // H(t) as written by the simulator
  std::vector<double> lyapunov_ratio;  // as written (may hold inf)
  std::vector<GameState> states;       // (P, S) at each sample

  int M() const { return states.empty() ? 0 : states.front().M(); }
  int N() const { return states.empty() ? 0 : states.front().N(); }
  int size() const { return static_cast<int>(t.size()); }
};

// Reads RUN_DIR/trajectory.csv and RUN_DIR/summary.json. Throws RunDirError.
// Requires at least one row, M >= 1, N >= 1, one sigma per adversary and a
// column count of 3 + 2M + 2N that matches summary.json.
RunData LoadRunDir(const std::filesystem::path& run_dir);

// The state at time t, linearly interpolated between the two neighbouring
// samples (clamped to [t.front(), t.back()]). Display only: used to resample
// an animation to a fixed frame rate.
GameState InterpolateState(const RunData& run, double t);

// Linear interpolation of a per-sample series (same clamping).
double InterpolateSeries(const RunData& run, const std::vector<double>& series, double t);

// The risk density phibar(q) = sum_j phi_j(q) (paper, eq. phibar with
// Sigma_j = sigma_j^2 I) sampled on an nx-by-ny grid of cell centres over the
// domain's bounding box; NaN outside the domain. Display only.
struct DensityGrid {
  double x_min = 0.0, y_min = 0.0;  // lower-left corner of the bounding box
  double dx = 0.0, dy = 0.0;        // grid spacing
  int nx = 0, ny = 0;
  std::vector<double> value;  // value[iy * nx + ix] at (x_min + (ix+1/2) dx, y_min + (iy+1/2) dy)
};
DensityGrid RiskDensityGrid(const GameParameters& params, const Points& s, int nx, int ny);

// Indices of at most `max_count` samples, evenly spread, always including the
// first and the last. Returns all indices when size <= max_count.
std::vector<int> SubsampleIndices(int size, int max_count);

// Distances |c^p_i - p_i| and |c^s_j - s_j| (paper, Fig. "distance") at a
// subsample of the run, from EvaluateGame at each kept sample. A sample whose
// state has no partition (the last state of a failed run) is skipped.
struct CentroidDistances {
  std::vector<double> t;
  std::vector<std::vector<double>> agent;      // agent[i][k] at t[k]
  std::vector<std::vector<double>> adversary;  // adversary[j][k] at t[k]
};
CentroidDistances ComputeCentroidDistances(const RunData& run, int max_samples);

// ---- static figures: `covgame plot` ----

struct PlotOptions {
  std::filesystem::path out_dir;    // created if missing
  int max_distance_samples = 2000;  // EvaluateGame calls for the distance figure
  int density_grid = 200;           // heat-map resolution per side
};

// One gnuplot figure before rendering: a script and the data files it reads,
// all named relative to the output directory (no absolute paths, so a user
// can move the directory and re-run `gnuplot NAME.gp`). The script must write
// NAME.png and NAME.svg. Figures of other inputs (e.g. analysis CSVs) are
// added by building more of these and passing them to RenderGnuplotFigures.
struct GnuplotFigure {
  std::string name;  // NAME.gp, NAME.png, NAME.svg
  std::string script;
  std::vector<std::pair<std::string, std::string>> data_files;  // (file name, contents)
};

// The house style around a plot command: a comment naming the figure, common
// settings (UTF-8, "NaN" as missing data, outward tics, light grid), then
// `settings`, then `plot_command` rendered to NAME.png (pngcairo,
// kFigureWidthPx x kFigureHeightPx, i.e. 3.5in x 2.6in at 300 dpi) and
// replotted to NAME.svg.
std::string GnuplotFigureScript(const std::string& name,
                                const std::string& description,
                                const std::string& settings,
                                const std::string& plot_command);

// Writes each figure's data and script, runs gnuplot on it and returns the
// NAME.png and NAME.svg paths. All files are produced in a temporary sibling
// of out_dir and renamed into out_dir only after every figure has rendered,
// so a failure leaves no partial output. Throws ExternalToolError when
// gnuplot is missing, fails, or writes no image.
std::vector<std::filesystem::path> RenderGnuplotFigures(const std::vector<GnuplotFigure>& figures,
                                                        const std::filesystem::path& out_dir);

// The figures of a simulate run: trajectories (a), distance (b), payoff (c)
// and lyapunov_ratio (d), each with its NAME*.dat data.
std::vector<GnuplotFigure> RunFigures(const RunData& run, const PlotOptions& options);

// RenderGnuplotFigures(RunFigures(run, options), out_dir), with out_dir
// defaulting to RUN_DIR/figures.
std::vector<std::filesystem::path> WritePlots(const RunData& run, const PlotOptions& options);

// Pixel size of the PNG figures.
inline constexpr int kFigureWidthPx = 1050;
inline constexpr int kFigureHeightPx = 780;

// ---- animation: `covgame animate` ----

struct AnimationOptions {
  std::filesystem::path out_file;  // .mp4; written atomically (temp + rename)
  double fps = 30.0;
  double duration = 10.0;  // seconds of video; frames = round(fps * duration)
  bool gif = false;        // also write out_file with extension .gif
  bool progress = true;    // progress bar on stderr
  int width = 1280;        // even, for yuv420p
  int height = 720;
  int density_grid = 120;
};

struct AnimationResult {
  std::filesystem::path mp4;
  std::filesystem::path gif;  // empty unless requested
  int frames = 0;
  std::string codec;  // "libx264" or "mpeg4"
};

// Renders round(fps * duration) frames, evenly spaced in [t_0, t_final], with
// gnuplot into a temporary directory (removed afterwards) and encodes them with
// ffmpeg. Throws ExternalToolError (gnuplot/ffmpeg missing or failing) and
// std::invalid_argument for bad options.
AnimationResult WriteAnimation(const RunData& run, const AnimationOptions& options);

// ---- helpers shared with the tests ----

// Full path of `program` found on PATH, or empty.
std::filesystem::path FindProgram(const std::string& program);

}  // namespace covgame
