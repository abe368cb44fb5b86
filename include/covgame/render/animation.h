// The animation of a finished run (`covgame animate`): moving clipped
// Voronoi cells over the risk density, the trails of both teams and H(t),
// frames drawn by gnuplot and encoded by ffmpeg.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "covgame/game/game.h"
#include "covgame/io/run_directory.h"

namespace covgame {

struct AnimationOptions {
  std::filesystem::path out_file;  // .mp4 (default RUN_DIR/animation.mp4); written atomically
  double fps = 30.0;
  double duration = 10.0;  // seconds of video; frames = round(fps * duration)
  bool gif = false;        // also write out_file with extension .gif
  bool progress = true;    // progress line and messages on stderr
  int width = 1280;        // even, for yuv420p
  int height = 720;
  int density_grid = 120;
  // The time window shown, clamped to the run (default: all of it), and the
  // trail length in time units (0: the whole trail since the window's start).
  std::optional<double> t_from;
  std::optional<double> t_to;
  double trail = 0.0;
};

struct AnimationResult {
  std::filesystem::path mp4;
  std::filesystem::path gif;  // empty unless requested
  int frames = 0;
  std::string codec;  // "libx264" or "mpeg4"
};

// Renders round(fps * duration) frames, evenly spaced in the window
// [max(t_from, t_0), min(t_to, t_final)], with
// gnuplot (at most min(ThreadCount(), 4) processes at once) into a
// temporary directory (removed afterwards) and encodes them with ffmpeg.
// Throws ExternalToolError (covgame/render/gnuplot.h: gnuplot/ffmpeg missing
// or failing) and std::invalid_argument for bad options (fps or duration not
// positive, not 1..100000 frames, odd width or height, a window that misses
// the run or has t_from >= t_to, a negative or non-finite trail).
AnimationResult WriteAnimation(const RunData& run, const AnimationOptions& options);

// The frame times of WriteAnimation: round(fps * duration) times evenly
// spaced over the shown window (the last one alone when there is one frame).
// Same std::invalid_argument errors as WriteAnimation for the window, fps and
// duration.
std::vector<double> AnimationFrameTimes(const RunData& run, const AnimationOptions& options);

// The state at time t, linearly interpolated between the two neighbouring
// samples (clamped to [t.front(), t.back()]). Display only: resamples the
// run to the animation's frame rate.
GameState InterpolateState(const RunData& run, double t);

// Linear interpolation of a per-sample series (same clamping).
double InterpolateSeries(const RunData& run, const std::vector<double>& series, double t);

}  // namespace covgame
