// A small figure helper over cairo: one canvas whose surface (PNG, SVG or PDF) follows the output
// file's extension (or PNG bytes in memory), text, ticks, colour maps, colour bars, heat-map cells,
// rasters and line panels. Everything is in points (1/72 inch); PNGs are rendered at 2 pixels per
// point.
#pragma once
#include <cairo.h>

#include <string>
#include <utility>
#include <vector>

namespace pipeflow::plot {

struct Rgb {
  double r = 0, g = 0, b = 0;
};

enum class Colormap { Viridis, Diverging };
/// t in [0, 1] (clamped; NaN gives light grey).
Rgb colour(Colormap m, double t);
/// Distinct colours for lines (Okabe-Ito palette).
Rgb category_colour(int i);

/// Throws std::invalid_argument naming the file when the extension is not .png, .svg or .pdf.
enum class Format { Png, Svg, Pdf };
Format format_of(const std::string& path);

/// Where a figure goes: a file, whose extension names the format, or PNG bytes in memory (a
/// figure embedded in a document without a file of its own).
class Target {
 public:
  Target(std::string path) : path_(std::move(path)) {}  // implicit: a file name is a target
  static Target png_bytes(std::string& bytes) { return Target(&bytes); }
  bool is_file() const { return bytes_ == nullptr; }
  const std::string& path() const { return path_; }  ///< "" for PNG bytes
  std::string* bytes() const { return bytes_; }       ///< nullptr for a file

 private:
  explicit Target(std::string* bytes) : bytes_(bytes) {}
  std::string path_;
  std::string* bytes_ = nullptr;
};

class Canvas {
 public:
  Canvas(const Target& to, double width, double height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  cairo_t* cr() { return cr_; }
  double width() const { return w_; }
  double height() const { return h_; }
  /// Writes the file or the bytes; throws std::runtime_error naming the file on failure.
  void finish();

 private:
  Target to_;
  Format format_;
  double w_, h_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  bool finished_ = false;
};

struct Rect {
  double x = 0, y = 0, w = 0, h = 0;
};

enum class HAlign { Left, Centre, Right };
enum class VAlign { Top, Middle, Baseline, Bottom };
void set_colour(cairo_t* cr, Rgb c, double alpha = 1);
/// Text at (x, y) anchored as given; angle in radians (counter-clockwise positive on paper).
void text(cairo_t* cr, double x, double y, const std::string& s, double size, HAlign h = HAlign::Centre,
          VAlign v = VAlign::Middle, double angle = 0, bool bold = false);
double text_width(cairo_t* cr, const std::string& s, double size, bool bold = false);
/// Shortens s (with "...") to fit into width at this size.
std::string fit_text(cairo_t* cr, const std::string& s, double size, double width, bool bold = false);

/// Height [pt] that draw_header needs at this canvas width (title line + wrapped subtitle lines).
double header_height(double width, const std::string& title, const std::string& subtitle);
/// The title (bold, shrunk to fit) and the subtitle wrapped into lines at spaces, centred.
void draw_header(cairo_t* cr, double width, const std::string& title, const std::string& subtitle);

/// About `target` round tick values (1, 2, 2.5, 5 x 10^k steps) inside [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
/// Tick label: as few digits as the step needs; scientific for very large / small values.
std::string tick_label(double v, double step);
/// Short text of a number for labels ("0.2", "1.5e-05").
std::string number_text(double v);

/// Linear map of [lo, hi] onto [a, b].
struct Scale {
  double lo = 0, hi = 1, a = 0, b = 1;
  double operator()(double v) const { return hi == lo ? 0.5 * (a + b) : a + (v - lo) / (hi - lo) * (b - a); }
};

/// A vertical colour bar in r with ticks on its right and a rotated label beyond them.
void colour_bar(cairo_t* cr, Rect r, double lo, double hi, Colormap m, const std::string& label);

/// In place of a colour bar, for category codes 0 .. K-1 drawn on [-0.5, K - 0.5] of the map: one
/// swatch per category, code 0 at the bottom, with its name, and the label above them.
void category_legend(cairo_t* cr, Rect r, const std::vector<std::string>& names, Colormap m, const std::string& label);

/// Data range of finite values; [0, 1] if none; widened if lo == hi.
void finite_range(const std::vector<double>& v, double& lo, double& hi);

// ---------------------------------------------------------------- line panels
/// The mark drawn at each point of a series.
enum class Marker { None, FilledCircle, OpenTriangle, FilledSquare, OpenCircle };

struct Series {
  std::string label;
  std::vector<double> x, y, yerr;  ///< yerr empty or one per point
  Rgb colour;
  bool line = true;
  bool dashed = false;
  Marker marker = Marker::None;
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  bool zero_line = false;  ///< draw y = 0
  bool fixed_y = false;
  double ylo = 0, yhi = 1;
};

/// Frame, ticks, labels, series and legend of one panel; r is the whole panel including labels.
void draw_panel(cairo_t* cr, Rect r, const Panel& p);

/// A figure of panels in a grid (columns wide), a title line and an optional subtitle.
void render_panels(const Target& to, const std::string& title, const std::string& subtitle,
                   const std::vector<Panel>& panels, int columns, double panel_w = 420, double panel_h = 300);

}  // namespace pipeflow::plot
