// Interactive viewer of a finished run: one self-contained HTML file (data as
// embedded JSON, inline JavaScript drawing on a canvas, no external URLs)
// with a time slider, play/pause, toggles for cells, density, trails and
// centroids, hover readouts and H(t).
#pragma once

#include <filesystem>
#include <string>

#include "covgame/io/run_directory.h"

namespace covgame {

struct ViewerOptions {
  std::filesystem::path out_file;  // default RUN_DIR/viewer.html
  // At most this many frames are embedded (evenly subsampled, first and last
  // kept). Each frame carries the clipped Voronoi cells, masses and centroids
  // from EvaluateGame, so the page needs no numerics beyond the display-only
  // density heat map.
  int max_frames = 600;
};

// The page as a string; `title` is shown in the header (HTML-escaped).
std::string RenderHtmlViewer(const RunData& run,
                             const ViewerOptions& options,
                             const std::string& title);

// Writes the page with WriteFilesAtomically (covgame/io/atomic_write.h;
// throws OutputError) and returns its path. The title is the run
// directory's name.
std::filesystem::path WriteHtmlViewer(const RunData& run, const ViewerOptions& options);

}  // namespace covgame
