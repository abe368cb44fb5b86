// What the figures of a run and its animation share (not installed): the
// colours of the two teams and of the risk density, number spelling in
// gnuplot text, axis ticks, and the polygons drawn (domain, cells).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "covgame/geometry/clipped_voronoi.h"
#include "covgame/geometry/convex_polygon.h"
#include "covgame/geometry/types.h"

namespace covgame::internal {

// Colours: agents orange (solid), adversaries green (dashed), as in the
// paper's Fig. "trajectories". Several shades so individual curves of the
// distance figure can be told apart.
inline constexpr const char* kAgentColor = "#e66100";
inline constexpr const char* kAdversaryColor = "#1a9850";
inline const std::vector<std::string> kAgentShades = {
    "#e66100", "#f4a582", "#b35806", "#fdb863", "#d95f02", "#8c510a"};
inline const std::vector<std::string> kAdversaryShades = {
    "#1a9850", "#66bd63", "#006837", "#a6d96a", "#00441b", "#41ab5d"};

// Light blue sequential palette for the risk density: stays pale so that the
// orange and green curves and the black cell edges remain readable.
inline constexpr const char* kDensityPalette =
    "set palette defined (0 '#ffffff', 1 '#deebf7', 2 '#9ecae1', 3 '#4292c6', 4 '#08519c')\n";

// A number in gnuplot data or script text: FormatShortest when finite, and
// gnuplot's missing-data marker "NaN" (GnuplotFigureScript sets `datafile
// missing 'NaN'`) for NaN and +-inf, which a figure cannot place (e.g. a
// lyapunov_ratio of +inf).
std::string GnuplotNumber(double value);

// A tick step of 1, 2, 2.5 or 5 times a power of ten that gives about
// `target` intervals over `span` (keeps tick labels of a paper-width figure
// from running into each other); 1 for a span that is not positive.
double NiceStep(double span, int target);

// Smallest and largest positive finite values of a series (lo > hi if none).
std::pair<double, double> PositiveRange(const std::vector<double>& series);

// A series worth a log axis: its positive values span more than two decades
// and none is negative (zeros are dropped as missing points).
bool WantsLogScale(const std::vector<double>& series);

// Log-axis settings for positive values in [lo, hi]: a range padded by 15%
// and tick labels at 1, 2, 5 x 10^k (1, 2, 3, 5, 7 x 10^k when the range is
// under a decade, as H(t) often is), so every log axis has labelled ticks.
std::string LogAxisSettings(char axis, double lo, double hi);

// Colour-box ticks for a linear scale [0, top] (top > 0): `set cbtics`
// with an explicit list that labels both ends, 0 and top (the top to 3
// significant digits), and the multiples of NiceStep(top, target) between
// them that are at least 0.35 of a step below the top (closer, their labels
// would touch the top's).
std::string ColourBoxTics(double top, int target);

struct Box {
  double x_min, x_max, y_min, y_max;
};

// The bounding box of the domain's vertices.
Box BoundingBox(const ConvexPolygon& domain);

// A closed polygon as gnuplot lines "x y" (first vertex repeated), followed
// by a blank line; nothing for an empty polygon.
std::string PolygonLines(const Points& polygon);

// Cells of the partition by p, or none when the state has no partition
// (coincident agents, an agent outside the domain).
std::vector<VoronoiCell> CellsOrEmpty(const ConvexPolygon& domain, const Points& p);

}  // namespace covgame::internal
