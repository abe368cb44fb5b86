// Rendering figures with gnuplot: a figure is a script plus the data files
// it reads, written next to the PNG and SVG they produce, so a user can edit
// the script and re-run `gnuplot NAME.gp`. Every covgame figure (a run's,
// an analysis', a sweep's phase diagram, the paper reproduction) is built as
// a GnuplotFigure and drawn by RenderGnuplotFigures.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace covgame {

// An external program (gnuplot, ffmpeg) is missing or failed. The message is
// one line that says how to install it or what the program reported.
class ExternalToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Pixel size of the PNG figures (3.5in x 2.6in at 300 dpi).
inline constexpr int kFigureWidthPx = 1050;
inline constexpr int kFigureHeightPx = 780;

// The vector terminals: SVG at 700 x 520 user units, font 15; PDF at
// 3.5in x 2.6in = 252 x 187.2 pt. Marker sizes and line widths are matched
// to the SVG's as fractions of the figure width (fonts are not: the PDF's
// are set for a printed column). What each terminal draws, measured on
// gnuplot 5.4 (tests/render/gnuplot_test.cc checks the result):
//   - svg: a marker of pointsize ps is 0.75 * font * ps units across, a line
//     of lw is lw * linewidth units wide;
//   - pngcairo / pdfcairo: a marker is 6 * pointscale * ps px (pt) across;
//     a line is lw * linewidth px in a PNG and 0.5 * lw * linewidth pt in a
//     PDF.
// So PNG pointscale = (0.75 * 15 / 700) * 1050 / 6 = 2.8125, PDF pointscale
// = (0.75 * 15 / 700) * 252 / 6 = 0.675, PNG linewidth = 1.4 / 700 * 1050 =
// 2.1, PDF linewidth = 2 * 1.4 / 700 * 252 = 1.008.
inline constexpr int kSvgWidth = 700;
inline constexpr int kSvgHeight = 520;
inline constexpr double kSvgFontSize = 15.0;
inline constexpr double kSvgLineWidth = 1.4;
inline constexpr double kPdfWidthPt = 252.0;
inline constexpr double kSvgMarkerPerPointSize = 0.75 * kSvgFontSize;
inline constexpr double kCairoMarkerPerPointSize = 6.0;
inline constexpr double kPngLineWidth = kSvgLineWidth / kSvgWidth * kFigureWidthPx;
inline constexpr double kPdfLineWidth = 2.0 * kSvgLineWidth / kSvgWidth * kPdfWidthPt;
// The pointscale options of the PNG (2.8125) and PDF (0.675) terminals.
double PngPointScale();
double PdfPointScale();

// One gnuplot figure before rendering: a script and the data files it reads,
// all named relative to the output directory (no absolute paths, so a user
// can move the directory and re-run `gnuplot NAME.gp`). The script must write
// NAME.png and NAME.svg.
struct GnuplotFigure {
  std::string name;  // NAME.gp, NAME.png, NAME.svg
  std::string script;
  std::vector<std::pair<std::string, std::string>> data_files;  // (file name, contents)
};

// The paper's centroid c^team_index (team "p" or "s") in gnuplot enhanced
// text, italic, the superscript stacked over the subscript. A plain
// `c@^p_i` puts the superscript's descender on the subscript's dot: the
// superscript is raised a little more (a nested superscript of a smaller
// font, scaled back to the usual size) to clear it.
// `index` is enhanced text itself (e.g. "{/:Italic i}" or "1").
std::string GnuplotCentroidSymbol(const std::string& team, const std::string& index);

// The house style around a plot command: a comment naming the figure, common
// settings (UTF-8, "NaN" as missing data, outward tics, light grid), then
// `settings`, then, when `title` is not empty, `set title "TITLE"` (gnuplot
// enhanced text), then `plot_command` rendered to NAME.png (pngcairo,
// kFigureWidthPx x kFigureHeightPx) and replotted to NAME.svg and NAME.pdf
// (pdfcairo, 3.5in x 2.6in), markers and lines scaled alike on all three
// (kPngLineWidth, PngPointScale and the PDF's), when the gnuplot variable `formats` names them
// (default "png svg").
std::string GnuplotFigureScript(const std::string& name,
                                const std::string& description,
                                const std::string& settings,
                                const std::string& plot_command,
                                const std::string& title = "");

// Writes each figure's data and script, runs gnuplot on it and returns the
// NAME.png and NAME.svg paths. All files are produced in a hidden staging
// directory inside out_dir and, only after every figure has rendered, replace
// their previous versions in out_dir as one set (WriteFilesAtomically,
// covgame/io/atomic_write.h), so a failure or a kill leaves the complete
// previous set or the complete new one (out_dir itself is created). Throws
// ExternalToolError when gnuplot is missing, fails, or writes no image, and
// OutputError when out_dir cannot be written.
//
// `formats` (any of "png", "svg", "pdf") selects the images kept; the PNG
// is always drawn first (the vector terminals replay it) and dropped when
// not asked for. The kept NAME.gp renders the same formats when re-run
// (override with `gnuplot -e "formats='pdf'" NAME.gp`). Returns the images
// in the order written. Throws std::invalid_argument for an empty list.
std::vector<std::filesystem::path> RenderGnuplotFigures(const std::vector<GnuplotFigure>& figures,
                                                        const std::filesystem::path& out_dir,
                                                        const std::vector<std::string>& formats = {
                                                            "png", "svg"});

// A comma list of image formats ("pdf,png,svg") as RenderGnuplotFigures
// takes it, duplicates dropped. Throws std::invalid_argument naming a format
// that is not png, svg or pdf.
std::vector<std::string> ParseFigureFormats(const std::string& list);

}  // namespace covgame
