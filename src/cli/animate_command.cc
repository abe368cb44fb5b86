// `covgame animate RUN_DIR`: an MP4 (and optionally a GIF) of the run, frames
// by gnuplot, encoding by ffmpeg (covgame/render/animation.h).
#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/animation.h"
#include "covgame/render/gnuplot.h"

namespace covgame::cli {
namespace {

struct AnimateArguments {
  std::string run_dir;
  std::string out_file;
  double fps = 30.0;
  double duration = 10.0;
  bool gif = false;
  bool quiet = false;
  std::optional<double> from;
  std::optional<double> to;
  double trail = 0.0;
};

void RunAnimate(const AnimateArguments& arguments) {
  if (!(arguments.fps > 0.0) || arguments.fps > 240.0)
    throw UserError("--fps: must be in (0, 240]");
  if (!(arguments.duration > 0.0) || arguments.duration > 3600.0) {
    throw UserError("--duration: must be in (0, 3600] seconds");
  }
  try {
    const RunData run = LoadRunDir(arguments.run_dir);
    AnimationOptions options;
    options.out_file = arguments.out_file;
    options.fps = arguments.fps;
    options.duration = arguments.duration;
    options.gif = arguments.gif;
    options.t_from = arguments.from;
    options.t_to = arguments.to;
    options.trail = arguments.trail;
    options.progress = !arguments.quiet && isatty(STDERR_FILENO) == 1;
    const AnimationResult result = WriteAnimation(run, options);
    std::cout << result.mp4.string() << '\n';
    if (!result.gif.empty()) std::cout << result.gif.string() << '\n';
  } catch (const RunDirError& error) {
    throw UserError(error.what());
  } catch (const ExternalToolError& error) {
    throw UserError(error.what());
  } catch (const std::invalid_argument& error) {
    throw UserError(error.what());
  }
}

}  // namespace

void AddAnimateCommand(CLI::App& app) {
  auto arguments = std::make_shared<AnimateArguments>();
  CLI::App* command = app.add_subcommand(
      "animate",
      "Render an MP4 of a simulate output directory: moving Voronoi cells, risk density, "
      "trails and H(t) (gnuplot frames, ffmpeg encoding)");
  command
      ->add_option("RUN_DIR", arguments->run_dir, "Directory written by `covgame simulate --out`")
      ->required();
  command->add_option("--out", arguments->out_file, "Output file (default RUN_DIR/animation.mp4)")
      ->type_name("FILE");
  command->add_option("--fps", arguments->fps, "Frames per second")->capture_default_str();
  command->add_option("--duration", arguments->duration, "Length of the video in seconds")
      ->capture_default_str();
  command->add_flag("--gif", arguments->gif, "Also write a GIF next to the MP4 (same name, .gif)");
  command
      ->add_option(
          "--from", arguments->from, "Start the video at this time (default: the run's start)")
      ->type_name("T");
  command->add_option("--to", arguments->to, "End the video at this time (default: the run's end)")
      ->type_name("T");
  command
      ->add_option("--trail",
                   arguments->trail,
                   "Trail length in time units: show each path over [t - T, t] only (default 0: "
                   "the whole path since --from)")
      ->type_name("T");
  command->add_flag("-q,--quiet", arguments->quiet, "No progress bar");
  command->footer(
      "Example:\n"
      "  covgame animate out/gamma1 --fps 30 --duration 10 --gif\n"
      "  covgame animate out/gamma1 --from 100 --to 200 --trail 20");
  command->callback([arguments] { RunAnimate(*arguments); });
}

}  // namespace covgame::cli
