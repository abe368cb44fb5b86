// `covgame view RUN_DIR`: a self-contained interactive HTML page of the run
// (covgame/render/html_viewer.h).
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "covgame/io/run_directory.h"
#include "covgame/render/html_viewer.h"

namespace covgame::cli {
namespace {

struct ViewArguments {
  std::string run_dir;
  std::string out_file;
  int max_frames = 600;
};

void RunView(const ViewArguments& arguments) {
  if (arguments.max_frames < 2) throw UserError("--max-frames: must be at least 2");
  try {
    const RunData run = LoadRunDir(arguments.run_dir);
    ViewerOptions options;
    options.out_file = arguments.out_file;
    options.max_frames = arguments.max_frames;
    std::cout << WriteHtmlViewer(run, options).string() << '\n';
  } catch (const RunDirError& error) {
    throw UserError(error.what());
  }
}

}  // namespace

void AddViewCommand(CLI::App& app) {
  auto arguments = std::make_shared<ViewArguments>();
  CLI::App* command = app.add_subcommand(
      "view",
      "Write a self-contained interactive HTML viewer of a simulate output directory "
      "(time slider, play/pause, cells/density/trails toggles, hover readouts)");
  command
      ->add_option("RUN_DIR", arguments->run_dir, "Directory written by `covgame simulate --out`")
      ->required();
  command->add_option("--out", arguments->out_file, "Output file (default RUN_DIR/viewer.html)")
      ->type_name("FILE");
  command
      ->add_option("--max-frames",
                   arguments->max_frames,
                   "Embed at most this many frames (evenly subsampled)")
      ->capture_default_str();
  command->footer(
      "Example:\n"
      "  covgame view out/gamma1 && xdg-open out/gamma1/viewer.html");
  command->callback([arguments] { RunView(*arguments); });
}

}  // namespace covgame::cli
