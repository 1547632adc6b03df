#pragma once
// Figures through gnuplot: a Figure (axes with units, series, legend) is
// written as NAME.dat (one data block per series) and NAME.gp (the script,
// kept beside the PNG so anyone can tweak and rerun `gnuplot NAME.gp` in the
// report folder), then gnuplot runs in that folder with the pngcairo
// terminal and must leave NAME.png behind.
//
// gnuplot is found on PATH once per report (find_gnuplot); a missing gnuplot
// is a ToolError that says what to install, raised before any figure is
// drawn, so a report never stops half-way for that reason.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace demlab {

// The environment lacks a tool the report needs, or the tool failed.
class ToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlotSeries {
  std::string title;               // legend entry, shown as typed (no enhanced-text markup)
  std::vector<double> x, y;        // NaN values are gaps
  std::string style = "points pt 7 ps 0.8";  // gnuplot "with" clause
  bool y2 = false;                 // against the right-hand axis
  // Further columns (3, 4, ...), each of x.size() values, for styles that
  // take them: `circles` (x y radius), `vectors` (x y dx dy).
  std::vector<std::vector<double>> more = {};
};

struct Figure {
  std::string name;                // file stem: NAME.dat, NAME.gp, NAME.png
  std::string title;               // enhanced text: ε_{ax}, σ^2 are fine
  std::string xlabel, ylabel, y2label;  // with units, e.g. "axial strain ε_{ax} [-]"
  std::vector<PlotSeries> series;
  std::string key = "top left";    // legend position
  bool logx = false, logy = false;
  int width = 900, height = 600;   // PNG size [px]
  std::vector<std::string> extra;  // raw gnuplot commands placed before `plot`
};

// Absolute path of an executable found on PATH, or "" when there is none.
std::string find_on_path(const std::string& program);
// Path of gnuplot on PATH; throws ToolError naming what to install when absent.
std::string find_gnuplot();

// Writes DIR/NAME.dat and DIR/NAME.gp and runs gnuplot there. Throws
// ToolError with gnuplot's own messages when it fails or leaves no PNG;
// throws InputError when the figure has no series with a finite point.
void draw(const Figure& figure, const std::string& dir, const std::string& gnuplot);

// Escapes a string for a single-quoted gnuplot string literal.
std::string gnuplot_quote(const std::string& text);

// PNG header check: the 8-byte signature, then the IHDR chunk first with the
// width and height (big-endian) that a report promises.
struct PngInfo {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
};
PngInfo read_png_header(const std::string& path);

// Picks a unit for an axis of stresses: divisor and label, e.g. {1e6, "MPa"}.
struct Unit {
  double scale = 1.0;
  const char* name = "Pa";
};
Unit stress_unit(double magnitude);
// The same for forces: {1e6, "MN"}, {1e3, "kN"} or {1, "N"}.
Unit force_unit(double magnitude);

}  // namespace demlab
