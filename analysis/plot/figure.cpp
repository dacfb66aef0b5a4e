#include "analysis/plot/figure.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace pipeflow::plot {

namespace {
constexpr double kPngScale = 2.0;  // pixels per point
constexpr const char* kFont = "DejaVu Sans";

// ---- Layout, in points. The sizes are chosen to read on paper and at the PNG's 2 px/pt; each
// gap is the least that keeps two neighbours from touching.
// Text: tick labels a step below axis labels, a panel's title above them; legend names the
// smallest, since the legend sits inside the axes over the data.
constexpr double kTickTextSize = 11;      // tick labels, colour-bar ticks, category names
constexpr double kAxisTextSize = 12;      // axis labels, the colour bar's label
constexpr double kPanelTitleSize = 12.5;  // a panel's title (bold)
constexpr double kLegendTextSize = 10.5;  // series names
// DejaVu Sans' capitals reach about this share of its ascent (which makes room for accents):
// "top" and "middle" anchor at the capitals, so that a label lines up with its tick.
constexpr double kCapShareOfAscent = 0.8;
// Figure header: the bold title, shrunk in half points down to 11 pt before it is cut with "...",
// then the subtitle wrapped into lines; both centred with side margins.
constexpr double kTitleSize = 15, kTitleMinSize = 11, kTitleShrinkStep = 0.5;
constexpr double kTitleTop = 10;       // the title's top below the canvas edge
constexpr double kTitleMargins = 20;   // both side margins of the title together
constexpr double kSubtitleSize = 11.5, kSubtitleLine = 15;
constexpr double kSubtitleTop = 32;    // the first subtitle line's top: under a 15 pt title
constexpr double kSubtitleMargins = 24;  // a little narrower than the title: wrapped lines stay off the edges
constexpr double kHeaderGap = 4;       // below the title and below the last subtitle line
// Ticks and grid.
constexpr int kTicksPerAxis = 6;          // about this many ticks (nice_ticks' target)
constexpr double kTickLength = 4;         // outward tick marks
constexpr double kTickLabelGap = 6;       // from the axis line to a tick label: the tick and 2 pt of air
constexpr double kGridGrey = 0.9;         // grid lines light enough for the data to read over them
constexpr double kGridLineWidth = 0.6;
constexpr double kOutlineWidth = 0.8;     // the colour bar's and the swatches' outline
// Colour bar: this many bands look continuous at any bar height; each band is drawn half a point
// taller than its share, so that no background shows through the seams of antialiasing.
constexpr int kColourBarBands = 128;
constexpr double kBandOverlap = 0.5;
constexpr double kBarLabelGap = 12;       // from the bar to its tick labels' far side: two label gaps
// Category legend: a row at most this tall however tall the bar, a swatch this much inside its
// row at top and bottom (so that swatches do not touch), the label this far above the rows.
constexpr double kCategoryRowMax = 24, kSwatchInset = 3, kCategoryLabelGap = 6;
// Markers about 6.4 pt across: larger than the 1.6 pt lines and the 1 pt error bars they sit on.
constexpr double kDotRadius = 3.2;
constexpr double kTriangleApex = 4.2, kTriangleBase = 2.8, kTriangleHalfWidth = 3.8;  // centroid near the point
constexpr double kTriangleLineWidth = 1.3, kCircleLineWidth = 1.2;  // open markers' outlines
constexpr double kSquareHalf = 3;
// A line panel: margins for the title, the tick labels and the axis labels around the axes.
constexpr double kPanelLeft = 66;         // y tick labels and the rotated y label
constexpr double kPanelRight = 12;
constexpr double kPanelTop = 10, kPanelTopTitled = 26;  // air only, or a 12.5 pt title line
constexpr double kPanelBottom = 44;       // x tick labels and the x label
constexpr double kPanelTitleTop = 4, kPanelTitleMargins = 10;
constexpr double kXLabelBottom = 4;       // the x label's bottom above the panel's edge
constexpr double kYLabelGap = 12;         // from the widest y tick label to the y label
// The data range is widened on each side by these fractions, so that a marker at an extreme is
// not cut by the frame.
constexpr double kYPad = 0.06, kXPad = 0.03;
constexpr double kZeroLineGrey = 0.3, kZeroLineWidth = 0.9;  // y = 0, darker than the grid
constexpr double kFrameWidth = 1;
constexpr double kSeriesLineWidth = 1.6, kErrorBarWidth = 1.0;
constexpr double kDash[] = {5, 3};        // a dashed series: 5 pt on, 3 pt off
// Legend placement: a point within this margin of the box counts as hidden by it (a marker's
// size); a line counts by this many samples per segment.
constexpr double kCoverMargin = 4, kLineSampleStep = 0.2;
// Legend box: rows of this height, a sample line from 6 to 28 pt with the marker at its middle,
// the name from 33 pt; the box this far inside the axes, white enough to read over the data.
constexpr double kLegendRow = 15, kLegendInset = 6, kLegendFirstRow = 10.5;
constexpr double kLegendLineFrom = 6, kLegendLineTo = 28, kLegendMarkerX = 17, kLegendTextX = 33;
constexpr double kLegendExtraWidth = 38;  // the sample, the gaps and 5 pt of air after the name
constexpr double kLegendAlpha = 0.85, kLegendBorderGrey = 0.6, kLegendBorderWidth = 0.6;
// Panels in a grid: the figure at least this wide, so that one narrow panel still leaves room for
// the header's title and subtitle; margins of 10 pt around the panels.
constexpr double kMinFigureWidth = 640, kFigureMargin = 10;

Rgb lerp(Rgb a, Rgb b, double t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }

Rgb from_table(const std::vector<Rgb>& table, double t) {
  const double x = std::clamp(t, 0.0, 1.0) * static_cast<double>(table.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), table.size() - 2);
  return lerp(table[i], table[i + 1], x - static_cast<double>(i));
}
}  // namespace

Rgb colour(Colormap m, double t) {
  if (!std::isfinite(t)) return {0.85, 0.85, 0.85};
  static const std::vector<Rgb> viridis = {
      {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
      {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
      {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
  static const std::vector<Rgb> diverging = {  // RdBu reversed: blue (low) - white - red (high)
      {0.020, 0.188, 0.380}, {0.129, 0.400, 0.675}, {0.263, 0.576, 0.765}, {0.573, 0.773, 0.871},
      {0.820, 0.898, 0.941}, {0.969, 0.969, 0.969}, {0.992, 0.859, 0.780}, {0.957, 0.647, 0.510},
      {0.839, 0.376, 0.302}, {0.698, 0.094, 0.169}, {0.404, 0.000, 0.122}};
  return from_table(m == Colormap::Viridis ? viridis : diverging, t);
}

Rgb category_colour(int i) {
  static const std::vector<Rgb> c = {{0.000, 0.447, 0.698}, {0.835, 0.369, 0.000}, {0.000, 0.620, 0.451},
                                     {0.800, 0.475, 0.655}, {0.337, 0.706, 0.914}, {0.902, 0.624, 0.000},
                                     {0.941, 0.894, 0.259}, {0.0, 0.0, 0.0}};
  return c[static_cast<std::size_t>(((i % 8) + 8) % 8)];
}

Format format_of(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    if (path.size() < s.size()) return false;
    std::string tail = path.substr(path.size() - s.size());
    std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char ch) { return std::tolower(ch); });
    return tail == s;
  };
  if (ends(".png")) return Format::Png;
  if (ends(".svg")) return Format::Svg;
  if (ends(".pdf")) return Format::Pdf;
  throw std::invalid_argument(path + ": unknown picture format (use a .png, .svg or .pdf name)");
}

namespace {
/// The PNG encoding of an image surface, in memory: the one encoder of PNG files and PNG bytes
/// alike (cairo's, as cairo_surface_write_to_png uses it). Throws naming `what` on failure.
std::string encode_png(cairo_surface_t* image, const std::string& what) {
  std::string bytes;
  auto append = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  const cairo_status_t st = cairo_surface_write_to_png_stream(image, append, &bytes);
  if (st != CAIRO_STATUS_SUCCESS) throw std::runtime_error("cannot write " + what + ": " + cairo_status_to_string(st));
  return bytes;
}
}  // namespace

Canvas::Canvas(const Target& to, double width, double height)
    : to_(to), format_(to.is_file() ? format_of(to.path()) : Format::Png), w_(width), h_(height) {
  const char* path = to.path().c_str();
  switch (format_) {
    case Format::Png:
      surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(std::ceil(width * kPngScale)),
                                            static_cast<int>(std::ceil(height * kPngScale)));
      break;
    case Format::Svg: surface_ = cairo_svg_surface_create(path, width, height); break;
    case Format::Pdf: surface_ = cairo_pdf_surface_create(path, width, height); break;
  }
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    throw std::runtime_error("cannot write " + to.path() + ": " + why);
  }
  cr_ = cairo_create(surface_);
  if (format_ == Format::Png) cairo_scale(cr_, kPngScale, kPngScale);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
}

Canvas::~Canvas() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
}

namespace {
/// `bytes` as the file `path`, whole; the error text is cairo's, as when cairo wrote the file.
void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path + ": " + cairo_status_to_string(CAIRO_STATUS_WRITE_ERROR));
}
}  // namespace

void Canvas::finish() {
  if (finished_) return;
  finished_ = true;
  const cairo_status_t st = cairo_status(cr_);
  if (st != CAIRO_STATUS_SUCCESS) throw std::runtime_error("cannot write " + to_.path() + ": " + cairo_status_to_string(st));
  cairo_surface_flush(surface_);
  if (format_ == Format::Png) {
    std::string png = encode_png(surface_, to_.is_file() ? to_.path() : "a PNG in memory");
    if (to_.is_file()) write_file(to_.path(), png);
    else *to_.bytes() = std::move(png);
    return;
  }
  cairo_surface_finish(surface_);
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cannot write " + to_.path() + ": " + cairo_status_to_string(cairo_surface_status(surface_)));
}

void set_colour(cairo_t* cr, Rgb c, double alpha) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

namespace {
void select_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}
}  // namespace

double text_width(cairo_t* cr, const std::string& s, double size, bool bold) {
  select_font(cr, size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

std::string fit_text(cairo_t* cr, const std::string& s, double size, double width, bool bold) {
  if (text_width(cr, s, size, bold) <= width) return s;
  std::string t = s;
  while (!t.empty() && text_width(cr, t + "...", size, bold) > width) t.pop_back();
  return t + "...";
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, HAlign h, VAlign v, double angle,
          bool bold) {
  select_font(cr, size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  double dx = h == HAlign::Left ? 0 : h == HAlign::Centre ? -0.5 * e.x_advance : -e.x_advance;
  // Vertical anchors from the font's ascent/descent, so that labels of one row line up.
  double dy = v == VAlign::Baseline ? 0
              : v == VAlign::Top    ? fe.ascent * kCapShareOfAscent
              : v == VAlign::Bottom ? -fe.descent
                                    : 0.5 * (fe.ascent * kCapShareOfAscent - fe.descent);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -angle);
  cairo_move_to(cr, dx, dy);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

namespace {
/// Words of s into lines no wider than width (measured with a scratch surface).
std::vector<std::string> wrap(const std::string& s, double size, double width) {
  cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  cairo_t* cr = cairo_create(scratch);
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&]() {
    if (word.empty()) return;
    const std::string trial = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(cr, trial, size) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = trial;
    }
    word.clear();
  };
  for (char ch : s) {
    if (ch == ' ') flush_word();
    else word += ch;
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  cairo_destroy(cr);
  cairo_surface_destroy(scratch);
  return lines;
}
}  // namespace

double header_height(double width, const std::string& title, const std::string& subtitle) {
  (void)title;
  return kSubtitleTop + kHeaderGap +
         kSubtitleLine * static_cast<double>(wrap(subtitle, kSubtitleSize, width - kSubtitleMargins).size()) + kHeaderGap;
}

void draw_header(cairo_t* cr, double width, const std::string& title, const std::string& subtitle) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  double size = kTitleSize;
  while (size > kTitleMinSize && text_width(cr, title, size, true) > width - kTitleMargins) size -= kTitleShrinkStep;
  text(cr, 0.5 * width, kTitleTop, fit_text(cr, title, size, width - kTitleMargins, true), size, HAlign::Centre,
       VAlign::Top, 0, true);
  const auto lines = wrap(subtitle, kSubtitleSize, width - kSubtitleMargins);
  for (std::size_t i = 0; i < lines.size(); ++i)
    text(cr, 0.5 * width, kSubtitleTop + kSubtitleLine * static_cast<double>(i), lines[i], kSubtitleSize, HAlign::Centre,
         VAlign::Top);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const double a = std::max(std::fabs(v), std::fabs(step));
  if (v == 0) return "0";
  if (a >= 1e5 || a < 1e-3) {
    std::snprintf(buf, sizeof buf, "%.2g", v);
    return buf;
  }
  const double e = std::floor(std::log10(std::fabs(step)) + 1e-9);
  const double mantissa = std::fabs(step) / std::pow(10.0, e);
  const int digits = std::max(0, static_cast<int>(-e) + (std::fabs(mantissa - 2.5) < 1e-6 ? 1 : 0));
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void finite_range(const std::vector<double>& v, double& lo, double& hi) {
  lo = INFINITY;
  hi = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi == lo) {
    const double pad = lo == 0 ? 1 : 0.05 * std::fabs(lo);
    lo -= pad;
    hi += pad;
  }
}

void colour_bar(cairo_t* cr, Rect r, double lo, double hi, Colormap m, const std::string& label) {
  const int steps = kColourBarBands;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) / steps;
    set_colour(cr, colour(m, t));
    const double y0 = r.y + r.h * (1 - static_cast<double>(i + 1) / steps);
    cairo_rectangle(cr, r.x, y0, r.w, r.h / steps + kBandOverlap);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, kOutlineWidth);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  cairo_stroke(cr);
  const auto ticks = nice_ticks(lo, hi, kTicksPerAxis);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::fabs(hi - lo);
  double widest = 0;
  const Scale s{lo, hi, r.y + r.h, r.y};
  for (double t : ticks) {
    const double y = s(t);
    cairo_move_to(cr, r.x + r.w, y);
    cairo_line_to(cr, r.x + r.w + kTickLength, y);
    cairo_stroke(cr);
    const std::string l = tick_label(t, step);
    widest = std::max(widest, text_width(cr, l, kTickTextSize));
    text(cr, r.x + r.w + kTickLabelGap, y, l, kTickTextSize, HAlign::Left, VAlign::Middle);
  }
  text(cr, r.x + r.w + kBarLabelGap + widest + kTickLabelGap, r.y + 0.5 * r.h, label, kAxisTextSize, HAlign::Centre,
       VAlign::Top, M_PI / 2);
}

void category_legend(cairo_t* cr, Rect r, const std::vector<std::string>& names, Colormap m, const std::string& label) {
  const double k = static_cast<double>(names.size()), row = std::min(kCategoryRowMax, r.h / std::max(1.0, k));
  text(cr, r.x, r.y + r.h - k * row - kCategoryLabelGap, label, kTickTextSize, HAlign::Left, VAlign::Bottom, 0, true);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double y = r.y + r.h - (static_cast<double>(i) + 1) * row;
    set_colour(cr, colour(m, (static_cast<double>(i) + 0.5) / k));
    cairo_rectangle(cr, r.x, y + kSwatchInset, r.w, row - 2 * kSwatchInset);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, kOutlineWidth);
    cairo_stroke(cr);
    text(cr, r.x + r.w + kTickLabelGap, y + 0.5 * row, names[i], kTickTextSize, HAlign::Left, VAlign::Middle);
  }
}

// ---------------------------------------------------------------- line panels
namespace {
void marker(cairo_t* cr, Marker kind, double x, double y, Rgb c) {
  set_colour(cr, c);
  cairo_new_sub_path(cr);
  switch (kind) {
    case Marker::FilledCircle:
      cairo_arc(cr, x, y, kDotRadius, 0, 2 * M_PI);
      cairo_fill(cr);
      break;
    case Marker::OpenTriangle:
      cairo_move_to(cr, x, y - kTriangleApex);
      cairo_line_to(cr, x + kTriangleHalfWidth, y + kTriangleBase);
      cairo_line_to(cr, x - kTriangleHalfWidth, y + kTriangleBase);
      cairo_close_path(cr);
      cairo_set_line_width(cr, kTriangleLineWidth);
      cairo_stroke(cr);
      break;
    case Marker::FilledSquare:
      cairo_rectangle(cr, x - kSquareHalf, y - kSquareHalf, 2 * kSquareHalf, 2 * kSquareHalf);
      cairo_fill(cr);
      break;
    case Marker::OpenCircle:
      cairo_arc(cr, x, y, kDotRadius, 0, 2 * M_PI);
      cairo_set_line_width(cr, kCircleLineWidth);
      cairo_stroke(cr);
      break;
    case Marker::None: break;
  }
}
}  // namespace

namespace {
/// The axes of a panel (its frame inside the margins for title, ticks and labels) and the scales
/// from data to page.
struct PanelAxes {
  Rect a;
  Scale sx, sy;
};

/// Frame and scales of a panel: the data range of its series (y with the error bars, and 0 when
/// it draws y = 0), padded a little, or its fixed y range.
PanelAxes panel_axes(Rect r, const Panel& p) {
  const double left = kPanelLeft, right = kPanelRight, top = p.title.empty() ? kPanelTop : kPanelTopTitled,
               bottom = kPanelBottom;
  const Rect a{r.x + left, r.y + top, r.w - left - right, r.h - top - bottom};
  std::vector<double> xs, ys;
  for (const auto& s : p.series) {
    xs.insert(xs.end(), s.x.begin(), s.x.end());
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      ys.push_back(s.y[i]);
      if (i < s.yerr.size() && std::isfinite(s.yerr[i])) ys.push_back(s.y[i] + s.yerr[i]), ys.push_back(s.y[i] - s.yerr[i]);
    }
  }
  if (p.zero_line) ys.push_back(0);
  double xlo, xhi, ylo, yhi;
  finite_range(xs, xlo, xhi);
  finite_range(ys, ylo, yhi);
  if (p.fixed_y) ylo = p.ylo, yhi = p.yhi;
  else {
    const double pad = kYPad * (yhi - ylo);
    ylo -= pad;
    yhi += pad;
  }
  { const double pad = kXPad * (xhi - xlo); xlo -= pad; xhi += pad; }
  return {a, Scale{xlo, xhi, a.x, a.x + a.w}, Scale{ylo, yhi, a.y + a.h, a.y}};
}

/// Grid lines, ticks and tick labels of both axes; returns the width of the widest y tick label
/// (the y axis label goes beyond it).
double draw_ticks(cairo_t* cr, const PanelAxes& ax) {
  const Rect& a = ax.a;
  const Scale &sx = ax.sx, &sy = ax.sy;
  cairo_set_line_width(cr, kGridLineWidth);
  const auto xt = nice_ticks(sx.lo, sx.hi, kTicksPerAxis), yt = nice_ticks(sy.lo, sy.hi, kTicksPerAxis);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
    cairo_move_to(cr, sx(t), a.y);
    cairo_line_to(cr, sx(t), a.y + a.h);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, sx(t), a.y + a.h);
    cairo_line_to(cr, sx(t), a.y + a.h + kTickLength);
    cairo_stroke(cr);
    text(cr, sx(t), a.y + a.h + kTickLabelGap, tick_label(t, xstep), kTickTextSize, HAlign::Centre, VAlign::Top);
  }
  double widest = 0;
  for (double t : yt) {
    cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
    cairo_move_to(cr, a.x, sy(t));
    cairo_line_to(cr, a.x + a.w, sy(t));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, a.x - kTickLength, sy(t));
    cairo_line_to(cr, a.x, sy(t));
    cairo_stroke(cr);
    const std::string l = tick_label(t, ystep);
    widest = std::max(widest, text_width(cr, l, kTickTextSize));
    text(cr, a.x - kTickLabelGap, sy(t), l, kTickTextSize, HAlign::Right, VAlign::Middle);
  }
  return widest;
}

/// The y = 0 line (when asked for and inside the range), the frame and the axis labels.
void draw_frame(cairo_t* cr, Rect r, const PanelAxes& ax, const Panel& p, double widest_y_tick) {
  const Rect& a = ax.a;
  if (p.zero_line && ax.sy.lo < 0 && ax.sy.hi > 0) {
    cairo_set_source_rgb(cr, kZeroLineGrey, kZeroLineGrey, kZeroLineGrey);
    cairo_set_line_width(cr, kZeroLineWidth);
    cairo_move_to(cr, a.x, ax.sy(0));
    cairo_line_to(cr, a.x + a.w, ax.sy(0));
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, kFrameWidth);
  cairo_rectangle(cr, a.x, a.y, a.w, a.h);
  cairo_stroke(cr);
  text(cr, a.x + 0.5 * a.w, r.y + r.h - kXLabelBottom, p.xlabel, kAxisTextSize, HAlign::Centre, VAlign::Bottom);
  text(cr, a.x - widest_y_tick - kYLabelGap, a.y + 0.5 * a.h, fit_text(cr, p.ylabel, kAxisTextSize, a.h), kAxisTextSize,
       HAlign::Centre, VAlign::Bottom, M_PI / 2);
}

/// One series: its line (broken at non-finite points), error bars and markers.
void draw_series(cairo_t* cr, const PanelAxes& ax, const Series& s) {
  const Scale &sx = ax.sx, &sy = ax.sy;
  set_colour(cr, s.colour);
  cairo_set_line_width(cr, kSeriesLineWidth);
  if (s.dashed) cairo_set_dash(cr, kDash, 2, 0);
  if (s.line) {
    bool pen = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) { pen = false; continue; }
      if (pen) cairo_line_to(cr, sx(s.x[i]), sy(s.y[i]));
      else cairo_move_to(cr, sx(s.x[i]), sy(s.y[i]));
      pen = true;
    }
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_width(cr, kErrorBarWidth);
  for (std::size_t i = 0; i < s.yerr.size() && i < s.x.size(); ++i) {
    if (!std::isfinite(s.yerr[i]) || !std::isfinite(s.y[i])) continue;
    cairo_move_to(cr, sx(s.x[i]), sy(s.y[i] - s.yerr[i]));
    cairo_line_to(cr, sx(s.x[i]), sy(s.y[i] + s.yerr[i]));
    cairo_stroke(cr);
  }
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) marker(cr, s.marker, sx(s.x[i]), sy(s.y[i]), s.colour);
}

/// How many data points (with a 4 pt margin) and samples along the lines (five per segment, no
/// margin) a legend box of lw x lh at (cx, cy) would cover.
int points_covered(const PanelAxes& ax, const Panel& p, double cx, double cy, double lw, double lh) {
  const Scale &sx = ax.sx, &sy = ax.sy;
  int covered = 0;
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const double px = sx(s.x[i]), py = sy(s.y[i]);
      covered += px >= cx - kCoverMargin && px <= cx + lw + kCoverMargin && py >= cy - kCoverMargin &&
                 py <= cy + lh + kCoverMargin;
      if (s.line && i + 1 < s.x.size() && std::isfinite(s.x[i + 1]) && std::isfinite(s.y[i + 1]))
        for (double t = kLineSampleStep; t < 1; t += kLineSampleStep) {
          const double qx = px + t * (sx(s.x[i + 1]) - px), qy = py + t * (sy(s.y[i + 1]) - py);
          covered += qx >= cx && qx <= cx + lw && qy >= cy && qy <= cy + lh;
        }
    }
  return covered;
}

/// The legend of the labelled series, inside the axes in the corner whose box covers the fewest
/// data points (points_covered); on a tie the first of top right, top left, bottom right, bottom
/// left. No labelled series: no legend.
void draw_legend(cairo_t* cr, const PanelAxes& ax, const Panel& p) {
  const Rect& a = ax.a;
  std::vector<const Series*> named;
  for (const auto& s : p.series)
    if (!s.label.empty()) named.push_back(&s);
  if (named.empty()) return;
  double w = 0;
  for (auto* s : named) w = std::max(w, text_width(cr, s->label, kLegendTextSize));
  const double lw = w + kLegendExtraWidth, lh = kLegendRow * static_cast<double>(named.size()) + kLegendInset;
  double lx = a.x + a.w - lw - kLegendInset, ly = a.y + kLegendInset;
  int fewest = -1;
  for (int corner = 0; corner < 4; ++corner) {
    const double cx = corner % 2 == 0 ? a.x + a.w - lw - kLegendInset : a.x + kLegendInset;
    const double cy = corner < 2 ? a.y + kLegendInset : a.y + a.h - lh - kLegendInset;
    const int covered = points_covered(ax, p, cx, cy, lw, lh);
    if (fewest < 0 || covered < fewest) fewest = covered, lx = cx, ly = cy;
  }
  cairo_set_source_rgba(cr, 1, 1, 1, kLegendAlpha);
  cairo_rectangle(cr, lx, ly, lw, lh);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, kLegendBorderGrey, kLegendBorderGrey, kLegendBorderGrey);
  cairo_set_line_width(cr, kLegendBorderWidth);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < named.size(); ++i) {
    const double y = ly + kLegendFirstRow + kLegendRow * static_cast<double>(i);
    set_colour(cr, named[i]->colour);
    cairo_set_line_width(cr, kSeriesLineWidth);
    if (named[i]->dashed) cairo_set_dash(cr, kDash, 2, 0);
    if (named[i]->line) {
      cairo_move_to(cr, lx + kLegendLineFrom, y);
      cairo_line_to(cr, lx + kLegendLineTo, y);
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
    marker(cr, named[i]->marker, lx + kLegendMarkerX, y, named[i]->colour);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + kLegendTextX, y, named[i]->label, kLegendTextSize, HAlign::Left, VAlign::Middle);
  }
}
}  // namespace

void draw_panel(cairo_t* cr, Rect r, const Panel& p) {
  const PanelAxes ax = panel_axes(r, p);
  const Rect& a = ax.a;
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!p.title.empty())
    text(cr, a.x + 0.5 * a.w, r.y + kPanelTitleTop, fit_text(cr, p.title, kPanelTitleSize, r.w - kPanelTitleMargins, true),
         kPanelTitleSize, HAlign::Centre, VAlign::Top, 0, true);
  const double widest_y_tick = draw_ticks(cr, ax);
  draw_frame(cr, r, ax, p, widest_y_tick);
  // Series, clipped to the axes.
  cairo_save(cr);
  cairo_rectangle(cr, a.x, a.y, a.w, a.h);
  cairo_clip(cr);
  for (const auto& s : p.series) draw_series(cr, ax, s);
  cairo_restore(cr);
  draw_legend(cr, ax, p);
}

void render_panels(const Target& to, const std::string& title, const std::string& subtitle,
                   const std::vector<Panel>& panels, int columns, double pw, double ph) {
  columns = std::max(1, std::min(columns, static_cast<int>(panels.size())));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  if (pw * columns < kMinFigureWidth) pw = kMinFigureWidth / columns;
  const double head = header_height(pw * columns + 2 * kFigureMargin, title, subtitle);
  Canvas c(to, pw * columns + 2 * kFigureMargin, ph * rows + head + kFigureMargin);
  cairo_t* cr = c.cr();
  draw_header(cr, c.width(), title, subtitle);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    draw_panel(cr, Rect{kFigureMargin + col * pw, head + row * ph, pw, ph}, panels[i]);
  }
  c.finish();
}

}  // namespace pipeflow::plot
