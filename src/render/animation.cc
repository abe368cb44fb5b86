// The animation of a run (covgame/render/animation.h): frame data and
// gnuplot scripts in a scratch directory, frames rendered by parallel
// gnuplot processes, then ffmpeg.
#include "covgame/render/animation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "covgame/common/threads.h"
#include "covgame/io/atomic_write.h"
#include "covgame/render/gnuplot.h"
#include "covgame/render/run_figures.h"
#include "external_tools.h"
#include "figure_style.h"
#include "internal/number_format.h"
#include "internal/parallel_for.h"
#include "internal/progress_line.h"
#include "internal/scratch_files.h"

namespace covgame {
namespace fs = std::filesystem;

namespace {

using internal::GnuplotNumber;

// At most this many gnuplot processes render frames at once (each renders
// every W-th frame); more would mostly contend for the disk.
constexpr int kMaxFrameWorkers = 4;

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

// Indents every line of a gnuplot snippet by two spaces (for a do-for body).
std::string Indented(const std::string& text) {
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  return out;
}

// The frames: times evenly spaced over the run and the states there.
struct Frames {
  std::vector<double> t;
  std::vector<GameState> state;
  int size() const { return static_cast<int>(t.size()); }
};

// round(fps * duration), checked.
int FrameCount(const AnimationOptions& options) {
  if (!(options.fps > 0.0) || !(options.duration > 0.0)) {
    throw std::invalid_argument("--fps and --duration must be positive");
  }
  const double frames = std::round(options.fps * options.duration);
  if (!(frames >= 1.0 && frames <= 100000.0)) {
    throw std::invalid_argument("--fps x --duration must give between 1 and 100000 frames");
  }
  return static_cast<int>(frames);
}

// The shown window [t0, t1] of the run.
struct Window {
  double t0 = 0.0;
  double t1 = 0.0;
};

Window ShownWindow(const RunData& run, const AnimationOptions& options) {
  Window w{run.t.front(), run.t.back()};
  if (options.t_from) w.t0 = std::max(w.t0, *options.t_from);
  if (options.t_to) w.t1 = std::min(w.t1, *options.t_to);
  if ((options.t_from && !std::isfinite(*options.t_from)) ||
      (options.t_to && !std::isfinite(*options.t_to)) || !(w.t0 <= w.t1) ||
      (options.t_from && options.t_to && !(*options.t_from < *options.t_to))) {
    throw std::invalid_argument("--from/--to: need from < to, overlapping the run's times [" +
                                internal::FormatSignificant(run.t.front(), 6) + ", " +
                                internal::FormatSignificant(run.t.back(), 6) + "]");
  }
  return w;
}

Frames FrameStates(const RunData& run, const Window& window, int count) {
  Frames frames;
  const double t0 = window.t0;
  const double t1 = window.t1;
  for (int f = 0; f < count; ++f) {
    frames.t.push_back(count == 1 ? t1 : t0 + (t1 - t0) * f / (count - 1));
    frames.state.push_back(InterpolateState(run, frames.t.back()));
  }
  return frames;
}

// Writes the per-frame data into `dir`: cells.dat, agents_now.dat and
// adversaries_now.dat (one index block per frame), domain.dat and the
// density of each frame as float32 density_%05d.bin. Returns the largest
// density value over all frames.
double WriteFrameData(const RunData& run,
                      const Frames& frames,
                      int density_grid,
                      const fs::path& dir) {
  const ConvexPolygon& domain = run.params.domain;
  std::ostringstream cells, agents_now, adversaries_now;
  double density_max = 0.0;
  for (int f = 0; f < frames.size(); ++f) {
    const GameState& state = frames.state[static_cast<size_t>(f)];
    const std::vector<VoronoiCell> frame_cells = internal::CellsOrEmpty(domain, state.p);
    cells << "# frame " << f << "\n";
    if (frame_cells.empty()) cells << "NaN NaN\n\n";  // keeps the index numbering
    for (const VoronoiCell& cell : frame_cells) cells << internal::PolygonLines(cell.vertices);
    cells << "\n";
    for (const Vec2& q : state.p)
      agents_now << GnuplotNumber(q.x()) << ' ' << GnuplotNumber(q.y()) << '\n';
    for (const Vec2& q : state.s)
      adversaries_now << GnuplotNumber(q.x()) << ' ' << GnuplotNumber(q.y()) << '\n';
    agents_now << "\n\n";
    adversaries_now << "\n\n";

    const DensityGrid grid = RiskDensityGrid(run.params, state.s, density_grid, density_grid);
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
  internal::WriteTextFile(dir / "cells.dat", cells.str());
  internal::WriteTextFile(dir / "agents_now.dat", agents_now.str());
  internal::WriteTextFile(dir / "adversaries_now.dat", adversaries_now.str());
  internal::WriteTextFile(dir / "domain.dat", internal::PolygonLines(domain.vertices()));
  return density_max;
}

// Positive range of H over the shown window (lo > hi when H is never positive there).
struct PayoffRange {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
};

// Writes the data drawn once for all frames: agent_trails.dat and
// adversary_trails.dat (t x y, one index block per member) from every stored
// sample, not only the frame states, so that a short video still shows the
// curved paths (the trail at frame f is the samples with t <= T[f]; the
// marker sits at the interpolated position), and payoff.dat (t H).
PayoffRange WriteTrailData(const RunData& run, const Window& window, const fs::path& dir) {
  std::ostringstream agent_trails, adversary_trails, payoff;
  auto trail = [&](std::ostringstream& out, bool agents, size_t index) {
    for (int k = 0; k < run.size(); ++k) {
      const GameState& state = run.states[static_cast<size_t>(k)];
      const Vec2& q = agents ? state.p[index] : state.s[index];
      out << GnuplotNumber(run.t[static_cast<size_t>(k)]) << ' ' << GnuplotNumber(q.x()) << ' '
          << GnuplotNumber(q.y()) << '\n';
    }
    out << "\n\n";
  };
  for (int i = 0; i < run.M(); ++i) trail(agent_trails, true, static_cast<size_t>(i));
  for (int j = 0; j < run.N(); ++j) trail(adversary_trails, false, static_cast<size_t>(j));
  internal::WriteTextFile(dir / "agent_trails.dat", agent_trails.str());
  internal::WriteTextFile(dir / "adversary_trails.dat", adversary_trails.str());
  PayoffRange range;
  for (int k = 0; k < run.size(); ++k) {
    const double h = run.H[static_cast<size_t>(k)];
    payoff << GnuplotNumber(run.t[static_cast<size_t>(k)]) << ' '
           << (h > 0.0 ? GnuplotNumber(h) : "NaN") << '\n';
    const double t = run.t[static_cast<size_t>(k)];
    if (h > 0.0 && std::isfinite(h) && t >= window.t0 && t <= window.t1) {
      range.lo = std::min(range.lo, h);
      range.hi = std::max(range.hi, h);
    }
  }
  internal::WriteTextFile(dir / "payoff.dat", payoff.str());
  return range;
}

// The settings every frame script starts with: terminal, the frame times
// T[f] and the interpolated payoff HF[f], the density palette.
std::string CommonSettings(const RunData& run,
                           const Frames& frames,
                           const AnimationOptions& options) {
  std::ostringstream common;
  common << "set terminal pngcairo size " << options.width << "," << options.height
         << " enhanced font 'DejaVu Sans,16' linewidth 1.5 background '#ffffff'\n"
         << "set encoding utf8\nset datafile missing 'NaN'\nset print '-'\n"
         << "M = " << run.M() << "\nN = " << run.N() << "\nF = " << frames.size() << "\n"
         << "array T[F]\narray HF[F]\n";
  for (int f = 0; f < frames.size(); ++f) {
    const double t = frames.t[static_cast<size_t>(f)];
    common << "T[" << f + 1 << "] = " << GnuplotNumber(t) << "; HF[" << f + 1
           << "] = " << GnuplotNumber(InterpolateSeries(run, run.H, t)) << "\n";
  }
  common << internal::kDensityPalette;
  return common.str();
}

// The H axis of the side panel: logarithmic over more than a decade (the
// transient of a converging run), linear otherwise (a cycle's narrow band,
// where a log axis would show at most one tick).
std::string PayoffAxis(const PayoffRange& payoff) {
  if (!(payoff.hi > 0.0)) return "  set autoscale y\n  set ytics autofreq\n";
  if (payoff.hi / payoff.lo > 10.0) {
    return Indented(internal::LogAxisSettings('y', payoff.lo, payoff.hi));
  }
  const double pad = payoff.hi > payoff.lo ? 0.08 * (payoff.hi - payoff.lo) : 0.01 * payoff.hi;
  std::ostringstream gp;
  gp << "  set yrange [" << GnuplotNumber(payoff.lo - pad) << ":" << GnuplotNumber(payoff.hi + pad)
     << "]\n  set ytics " << GnuplotNumber(internal::NiceStep(payoff.hi - payoff.lo + 2 * pad, 3))
     << "\n  set format y '%g'\n";
  return gp.str();
}

// The do-for loop of worker `worker` of `workers`: it renders frames
// worker, worker + workers, ... and prints "frame F" after each. Left panel:
// density, cells, trails and positions over the domain; right panel: the
// time, H and H(t) with the current time marked.
std::string FrameLoop(const RunData& run,
                      const Window& window,
                      const AnimationOptions& options,
                      int worker,
                      int workers,
                      double density_max,
                      const PayoffRange& payoff) {
  const int M = run.M();
  const int N = run.N();
  const int density_grid = options.density_grid;
  const double t0 = window.t0;
  const double t1 = window.t1 > window.t0 ? window.t1 : window.t0 + 1.0;
  // A trail shows the samples in [max(t0, T - trail), T].
  const std::string trail_from =
      options.trail > 0.0
          ? "(T[f+1] - " + GnuplotNumber(options.trail) + " > " + GnuplotNumber(t0) +
                " ? T[f+1] - " + GnuplotNumber(options.trail) + " : " + GnuplotNumber(t0) + ")"
          : GnuplotNumber(t0);
  const std::string in_trail = "($1 <= T[f+1] && $1 >= " + trail_from + " ? $2 : NaN)";
  // The density's colour bar, horizontal under the H(t) panel, labelled in
  // units of a power of ten.
  const double density_top = density_max > 0.0 ? density_max : 1.0;
  const int density_exponent = static_cast<int>(std::floor(std::log10(density_top)));
  const double density_unit = std::pow(10.0, density_exponent);
  const internal::Box box = internal::BoundingBox(run.params.domain);
  const double tick_step =
      internal::NiceStep(std::max(box.x_max - box.x_min, box.y_max - box.y_min), 4);
  const DensityGrid shape = RiskDensityGrid(run.params, {}, density_grid, density_grid);
  const std::string agent_color = internal::kAgentColor;
  const std::string adversary_color = internal::kAdversaryColor;
  std::ostringstream gp;
  gp << "do for [f=" << worker << ":F-1:" << workers << "] {\n"
     << "  set output sprintf('frame_%05d.png', f)\n"
     << "  set multiplot\n"
     // Main panel: the square domain on the left.
     << "  set origin 0,0\n  set size 0.6,1\n  set lmargin 8\n  set rmargin 2\n  set tmargin "
        "1.5\n  set bmargin 3\n"
     << "  unset logscale\n  set size ratio -1\n  unset key\n  unset grid\n"
     << "  set colorbox user horizontal origin screen 0.68, screen 0.075 size screen 0.27, screen "
        "0.028\n"
     << "  set cbrange [0:" << GnuplotNumber(density_top / density_unit) << "]\n  "
     << internal::ColourBoxTics(density_top / density_unit, 3) << "  set cbtics out nomirror\n"
     << "  set label 4 '{/:Italic φ̄} [10^{" << density_exponent
     << "}]' at screen 0.66, screen 0.089 right font ',15'\n"
     << "  set xrange [" << GnuplotNumber(box.x_min) << ":" << GnuplotNumber(box.x_max) << "]\n"
     << "  set yrange [" << GnuplotNumber(box.y_min) << ":" << GnuplotNumber(box.y_max) << "]\n"
     << "  set xtics " << GnuplotNumber(tick_step) << "\n  set ytics " << GnuplotNumber(tick_step)
     << "\n"
     << "  set mxtics default\n  set mytics default\n  set format y '%g'\n"
     << "  set xlabel '{/:Italic x}' offset 0,0.5\n  set ylabel '{/:Italic y}' offset 1,0\n  set "
        "tics out nomirror\n"
     << "  plot sprintf('density_%05d.bin', f) binary array=(" << shape.nx << "," << shape.ny
     << ") format='%float32' origin=(" << GnuplotNumber(shape.x_min + 0.5 * shape.dx) << ","
     << GnuplotNumber(shape.y_min + 0.5 * shape.dy) << ") dx=" << GnuplotNumber(shape.dx)
     << " dy=" << GnuplotNumber(shape.dy) << " using ($1 / " << GnuplotNumber(density_unit)
     << ") with image, \\\n"
     << "       'cells.dat' index f using 1:2 with lines lc rgb '#303030' lw 1, \\\n"
     << "       'domain.dat' using 1:2 with lines lc rgb 'black' lw 1.5, \\\n"
     << "       for [i=0:M-1] 'agent_trails.dat' index i using " << in_trail
     << ":3 with lines lc rgb '" << agent_color << "' lw 1.5, \\\n"
     << "       for [j=0:N-1] 'adversary_trails.dat' index j using " << in_trail
     << ":3 with lines lc rgb '" << adversary_color << "' lw 1.5 dt (6,4), \\\n"
     << "       'agents_now.dat' index f using 1:2 with points pt 9 ps 2.6 lc rgb '" << agent_color
     << "', \\\n"
     << "       'adversaries_now.dat' index f using 1:2 with points pt 7 ps 1.5 lc rgb '"
     << adversary_color
     << "'\n"
     // Side panel: time readout and H(t) with the current time marked.
     << "  unset colorbox\n  unset label 4\n"
     << "  set origin 0.6,0.17\n  set size 0.4,0.57\n  set size noratio\n  set lmargin 11\n  set "
        "rmargin 3\n"
     << "  set grid lc rgb '#dddddd'\n  set xrange [" << GnuplotNumber(t0) << ":"
     << GnuplotNumber(t1 > t0 ? t1 : t0 + 1)
     << "]\n"
     // Explicit tick steps: autofreq crowds the narrow panel's labels.
     << "  set xtics " << GnuplotNumber(internal::NiceStep(t1 - t0, 3)) << "\n"
     << PayoffAxis(payoff)
     << "  set xlabel '{/:Italic t}'\n  set ylabel '{/:Italic H}' offset -0.5,0\n"
     << "  set label 1 sprintf('{/:Italic t} = %.2f', T[f+1]) at screen 0.64, screen 0.92 font "
        "',22'\n"
     << "  set label 2 sprintf('{/:Italic H} = %.5g', HF[f+1]) at screen 0.64, screen 0.85 font "
        "',18'\n"
     // Legend: the markers and trails as drawn on the map.
     << "  set label 3 '" << M
     << " agents {/:Italic p_i}' at screen 0.66, screen 0.79 left font "
        "',14' point pt 9 ps 2.2 lc rgb '"
     << agent_color << "' offset 1.6,0\n"
     << "  set label 5 '" << N
     << " adversaries {/:Italic s_j}' at screen 0.82, screen 0.79 left font ',14' point pt 7 ps "
        "1.4 lc rgb '"
     << adversary_color << "' offset 1.4,0\n"
     << "  plot 'payoff.dat' using 1:2 with lines lc rgb '#bbbbbb' lw 1.5, \\\n"
     << "       'payoff.dat' using 1:($1 <= T[f+1] ? $2 : NaN) with lines lc rgb '#2c3e91' lw 2, "
        "\\\n"
     << "       '+' using (T[f+1]):(HF[f+1]) every ::0::0 with points pt 7 ps 1.5 lc rgb "
        "'#2c3e91'\n"
     << "  unset label 1\n  unset label 2\n  unset label 3\n  unset label 5\n"
     << "  unset multiplot\n"
     << "  print sprintf('frame %d', f)\n"
     << "}\nset output\n";
  return gp.str();
}

// Runs the `workers` scripts frames_W.gp in `dir` side by side
// (ParallelFor, one item per script), counting the frames they report.
void RenderFrames(
    const fs::path& gnuplot, const fs::path& dir, int workers, int frames, bool progress) {
  internal::ProgressLine line(progress);
  std::atomic<int> done{0};
  internal::ParallelFor(workers, 1, 1, [&](int begin, int end) {
    for (int w = begin; w < end; ++w) {
      internal::RunGnuplot(
          gnuplot, dir / ("frames_" + std::to_string(w) + ".gp"), dir, [&](const std::string& out) {
            if (out.rfind("frame ", 0) != 0) return;
            const int count = ++done;
            line.Update(static_cast<double>(count) / frames,
                        "rendering frames " + std::to_string(count) + "/" + std::to_string(frames));
          });
    }
  });
  line.Clear();
  if (progress) std::cerr << "rendered " << frames << " frames; encoding" << std::endl;
}

bool FfmpegHasEncoder(const fs::path& ffmpeg, const std::string& encoder) {
  const internal::ProcessResult result =
      internal::RunExternal({ffmpeg.string(), "-hide_banner", "-encoders"}, fs::current_path());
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

// Runs ffmpeg with `args` in `cwd`, writing `output` (in the scratch
// directory). Throws ExternalToolError "ffmpeg failed writing NAME: ..."
// when ffmpeg fails.
void Encode(const fs::path& ffmpeg,
            std::vector<std::string> args,
            const fs::path& cwd,
            const fs::path& output,
            const std::string& name) {
  args.insert(args.begin(),
              {ffmpeg.string(), "-hide_banner", "-loglevel", "error", "-nostdin", "-y"});
  args.push_back(output.string());
  const internal::ProcessResult result = internal::RunExternal(args, cwd);
  if (result.exit_code != 0) {
    throw ExternalToolError("ffmpeg failed writing " + name + ": " +
                            internal::OutputTail(result.output));
  }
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

std::vector<double> AnimationFrameTimes(const RunData& run, const AnimationOptions& options) {
  return FrameStates(run, ShownWindow(run, options), FrameCount(options)).t;
}

AnimationResult WriteAnimation(const RunData& run, const AnimationOptions& options) {
  const int frame_count = FrameCount(options);
  if (options.width % 2 != 0 || options.height % 2 != 0) {
    throw std::invalid_argument("animation width and height must be even (yuv420p)");
  }
  const fs::path gnuplot = internal::RequireProgram("gnuplot", "gnuplot-nox");
  const fs::path ffmpeg = internal::RequireProgram("ffmpeg", "ffmpeg");
  const fs::path out_file =
      options.out_file.empty() ? run.run_dir / "animation.mp4" : options.out_file;
  if (!out_file.parent_path().empty()) fs::create_directories(out_file.parent_path());

  internal::TemporaryDirectory scratch("covgame-frames-");
  const fs::path& dir = scratch.path();
  if (!(options.trail >= 0.0) || !std::isfinite(options.trail)) {
    throw std::invalid_argument("--trail: must be a finite length of time >= 0 (0: whole trail)");
  }
  const Window window = ShownWindow(run, options);
  const Frames frames = FrameStates(run, window, frame_count);
  const double density_max = WriteFrameData(run, frames, options.density_grid, dir);
  const PayoffRange payoff = WriteTrailData(run, window, dir);
  const int workers = std::min({ThreadCount(), kMaxFrameWorkers, frame_count});
  const std::string common = CommonSettings(run, frames, options);
  for (int w = 0; w < workers; ++w) {
    internal::WriteTextFile(
        dir / ("frames_" + std::to_string(w) + ".gp"),
        common + FrameLoop(run, window, options, w, workers, density_max, payoff));
  }
  RenderFrames(gnuplot, dir, workers, frame_count, options.progress);

  AnimationResult result;
  result.frames = frame_count;
  result.codec = FfmpegHasEncoder(ffmpeg, "libx264") ? "libx264" : "mpeg4";
  const std::string fps = internal::FormatSignificant(options.fps, 6);
  std::vector<std::string> encode = {
      "-framerate", fps, "-i", "frame_%05d.png", "-c:v", result.codec};
  if (result.codec == "libx264") {
    encode.insert(encode.end(), {"-preset", "medium", "-crf", "20"});
  } else {
    encode.insert(encode.end(), {"-q:v", "3"});
  }
  encode.insert(encode.end(),
                {"-pix_fmt", "yuv420p", "-r", fps, "-movflags", "+faststart", "-f", "mp4"});
  Encode(ffmpeg, encode, dir, dir / "video.mp4", out_file.filename().string());
  std::vector<std::pair<std::string, std::string>> outputs = {
      {out_file.filename().string(), internal::ReadWholeFile(dir / "video.mp4")}};
  result.mp4 = out_file;

  if (options.gif) {
    fs::path gif_file = out_file;
    gif_file.replace_extension(".gif");
    // Half size, at most 12 frames per second, a 64-colour palette from the
    // pixels that change (stats_mode=diff) and only the changed rectangle
    // re-encoded per frame: the map's background and the H(t) panel stay,
    // so this is several times smaller than a full-palette GIF.
    const std::string gif_fps = internal::FormatSignificant(std::min(options.fps, 12.0), 6);
    const std::string filter =
        "fps=" + gif_fps + ",scale=" + std::to_string(options.width / 2) +
        ":-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64:stats_mode=diff[p];"
        "[b][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle";
    Encode(ffmpeg,
           {"-framerate", fps, "-i", "frame_%05d.png", "-vf", filter, "-f", "gif"},
           dir,
           dir / "video.gif",
           gif_file.filename().string());
    outputs.emplace_back(gif_file.filename().string(), internal::ReadWholeFile(dir / "video.gif"));
    result.gif = gif_file;
  }
  // The video and the GIF replace their previous versions as one set.
  WriteFilesAtomically(out_file.parent_path().string(), outputs);
  if (options.progress)
    std::cerr << "wrote " << result.mp4.string()
              << (result.gif.empty() ? "" : " and " + result.gif.string()) << '\n';
  return result;
}

}  // namespace covgame
