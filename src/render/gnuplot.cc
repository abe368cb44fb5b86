// gnuplot figures (covgame/render/gnuplot.h) and the calls to external
// programs (external_tools.h).
#include "covgame/render/gnuplot.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "covgame/io/atomic_write.h"
#include "external_tools.h"
#include "internal/number_format.h"
#include "internal/scratch_files.h"

namespace covgame {
namespace fs = std::filesystem;

namespace internal {

fs::path RequireProgram(const std::string& program, const std::string& debian_package) {
  const fs::path path = FindProgram(program);
  if (path.empty()) {
    throw ExternalToolError(program +
                            " not found on PATH: run scripts/setup.sh or `apt-get install " +
                            debian_package + "`");
  }
  return path;
}

ProcessResult RunExternal(const std::vector<std::string>& argv,
                          const fs::path& cwd,
                          const std::function<void(const std::string&)>& on_line) {
  try {
    return RunProcess(argv, cwd, on_line);
  } catch (const std::system_error& error) {
    throw ExternalToolError(error.what());
  }
}

void RunGnuplot(const fs::path& gnuplot,
                const fs::path& script,
                const fs::path& cwd,
                const std::function<void(const std::string&)>& on_line) {
  const ProcessResult result =
      RunExternal({gnuplot.string(), script.filename().string()}, cwd, on_line);
  if (result.exit_code != 0) {
    throw ExternalToolError("gnuplot failed on " + script.filename().string() + ": " +
                            OutputTail(result.output));
  }
}

}  // namespace internal

namespace {

std::string GnuplotNumber(double value) { return internal::FormatGnuplot(value); }

}  // namespace

// One division, so the scales print as the short decimals they are.
double PngPointScale() {
  return kSvgMarkerPerPointSize * kFigureWidthPx / (kSvgWidth * kCairoMarkerPerPointSize);
}

double PdfPointScale() {
  return kSvgMarkerPerPointSize * kPdfWidthPt / (kSvgWidth * kCairoMarkerPerPointSize);
}

std::string GnuplotCentroidSymbol(const std::string& team, const std::string& index) {
  return "{/:Italic c}@^{/*0.6 ^{/*1.666 {/:Italic " + team + "}}}_{" + index + "}";
}

std::string GnuplotFigureScript(const std::string& name,
                                const std::string& description,
                                const std::string& settings,
                                const std::string& plot_command,
                                const std::string& title) {
  std::ostringstream gp;
  gp << "# covgame plot: " << description << ".\n"
     << "# Edit freely and run `gnuplot " << name << ".gp` in this directory to rebuild\n"
     << "# " << name << ".png (" << kFigureWidthPx << "x" << kFigureHeightPx
     << " px = 3.5in x 2.6in at 300 dpi) and " << name << ".svg.\n"
     << "if (!exists(\"formats\")) formats = 'png svg'  # any of png svg pdf, e.g. gnuplot -e "
        "\"formats='pdf'\" "
     << name << ".gp\n"
     << "set encoding utf8\n"
     << "set datafile missing 'NaN'\n"
     << "set border lw 1.5\n"
     << "set tics out nomirror\n"
     << "set grid lc rgb '#dddddd' lw 1\n"
     << "set key samplen 2.5 spacing 1.1\n"
     << settings << "\n";
  if (!title.empty()) gp << "set title \"" << title << "\" offset 0,-0.6\n";
  // The plot command is emitted once (PNG) and replayed on the vector
  // terminals that `formats` names. Markers take the same fraction of the
  // width on every terminal (FigureTerminals in gnuplot.h derives the point
  // scales).
  gp << "set terminal pngcairo size " << kFigureWidthPx << "," << kFigureHeightPx
     << " enhanced font 'DejaVu Sans,22' linewidth " << GnuplotNumber(kPngLineWidth)
     << " pointscale " << GnuplotNumber(PngPointScale()) << "\n"
     << "set output '" << name << ".png'\n"
     << plot_command << "\n"
     << "if (strstrt(formats, 'svg')) {\n"
     << "  set terminal svg size " << kSvgWidth << "," << kSvgHeight
     << " enhanced font 'DejaVu Sans," << GnuplotNumber(kSvgFontSize) << "' linewidth "
     << GnuplotNumber(kSvgLineWidth) << " background '#ffffff'\n"
     << "  set output '" << name << ".svg'\n"
     << "  replot\n"
     << "}\n"
     << "if (strstrt(formats, 'pdf')) {\n"
     << "  set terminal pdfcairo size 3.5in,2.6in enhanced font 'DejaVu Sans,7.5' linewidth "
     << GnuplotNumber(kPdfLineWidth) << " pointscale " << GnuplotNumber(PdfPointScale()) << "\n"
     << "  set output '" << name << ".pdf'\n"
     << "  replot\n"
     << "}\n"
     << "set output\n";
  return gp.str();
}

std::vector<std::string> ParseFigureFormats(const std::string& list) {
  std::vector<std::string> formats;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string format = list.substr(start, comma - start);
    if (format != "png" && format != "svg" && format != "pdf") {
      throw std::invalid_argument("'" + format +
                                  "' is not a figure format; give a comma list of png, svg, pdf");
    }
    if (std::find(formats.begin(), formats.end(), format) == formats.end())
      formats.push_back(format);
    start = comma + 1;
  }
  return formats;
}

std::vector<fs::path> RenderGnuplotFigures(const std::vector<GnuplotFigure>& figures,
                                           const fs::path& out_dir,
                                           const std::vector<std::string>& formats) {
  if (formats.empty()) throw std::invalid_argument("RenderGnuplotFigures: no image format");
  std::string format_list;
  for (const std::string& format : formats)
    format_list += (format_list.empty() ? "" : " ") + format;
  const fs::path gnuplot = internal::RequireProgram("gnuplot", "gnuplot-nox");
  fs::create_directories(fs::absolute(out_dir).parent_path());
  // Everything is produced in a hidden staging directory inside out_dir
  // first, so that a failing script leaves no partial output; the files then
  // replace their previous versions as one set.
  const fs::path staging = internal::TemporarySibling(fs::absolute(out_dir) / "covgame-plot");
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
      internal::WriteTextFile(staging / file_name, contents);
      produced.push_back(file_name);
    }
    // The kept script renders the requested formats when re-run as is.
    internal::WriteTextFile(
        staging / (figure.name + ".gp"),
        "if (!exists(\"formats\")) formats = '" + format_list + "'\n" + figure.script);
    produced.push_back(figure.name + ".gp");
    internal::RunGnuplot(gnuplot, staging / (figure.name + ".gp"), staging);
    for (const std::string& format : formats) {
      const std::string image = figure.name + "." + format;
      std::error_code error;
      if (!fs::is_regular_file(staging / image, error) ||
          fs::file_size(staging / image, error) == 0) {
        throw ExternalToolError("gnuplot did not write " + image + " from " + figure.name + ".gp");
      }
      produced.push_back(image);
    }
  }
  // The figures, scripts and data replace their previous versions as one
  // set (WriteFilesAtomically: journalled, fsync'd, signals held).
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<fs::path> images;
  for (const std::string& file_name : produced) {
    files.emplace_back(file_name, internal::ReadWholeFile(staging / file_name));
    const std::string extension = fs::path(file_name).extension().string();
    if (extension == ".png" || extension == ".svg" || extension == ".pdf")
      images.push_back(out_dir / file_name);
  }
  WriteFilesAtomically(out_dir.string(), files);
  return images;
}

}  // namespace covgame
