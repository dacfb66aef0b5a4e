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
              : v == VAlign::Top    ? fe.ascent * 0.8
              : v == VAlign::Bottom ? -fe.descent
                                    : 0.5 * (fe.ascent * 0.8 - fe.descent);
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
constexpr double kSubtitleSize = 11.5, kSubtitleLine = 15;
}  // namespace

double header_height(double width, const std::string& title, const std::string& subtitle) {
  (void)title;
  return 36 + kSubtitleLine * static_cast<double>(wrap(subtitle, kSubtitleSize, width - 24).size()) + 4;
}

void draw_header(cairo_t* cr, double width, const std::string& title, const std::string& subtitle) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  double size = 15;
  while (size > 11 && text_width(cr, title, size, true) > width - 20) size -= 0.5;
  text(cr, 0.5 * width, 10, fit_text(cr, title, size, width - 20, true), size, HAlign::Centre, VAlign::Top, 0, true);
  const auto lines = wrap(subtitle, kSubtitleSize, width - 24);
  for (std::size_t i = 0; i < lines.size(); ++i)
    text(cr, 0.5 * width, 32 + kSubtitleLine * static_cast<double>(i), lines[i], kSubtitleSize, HAlign::Centre, VAlign::Top);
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
  const int steps = 128;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) / steps;
    set_colour(cr, colour(m, t));
    const double y0 = r.y + r.h * (1 - static_cast<double>(i + 1) / steps);
    cairo_rectangle(cr, r.x, y0, r.w, r.h / steps + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.8);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  cairo_stroke(cr);
  const auto ticks = nice_ticks(lo, hi, 6);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::fabs(hi - lo);
  double widest = 0;
  const Scale s{lo, hi, r.y + r.h, r.y};
  for (double t : ticks) {
    const double y = s(t);
    cairo_move_to(cr, r.x + r.w, y);
    cairo_line_to(cr, r.x + r.w + 4, y);
    cairo_stroke(cr);
    const std::string l = tick_label(t, step);
    widest = std::max(widest, text_width(cr, l, 11));
    text(cr, r.x + r.w + 6, y, l, 11, HAlign::Left, VAlign::Middle);
  }
  text(cr, r.x + r.w + 12 + widest + 6, r.y + 0.5 * r.h, label, 12, HAlign::Centre, VAlign::Top, M_PI / 2);
}

void category_legend(cairo_t* cr, Rect r, const std::vector<std::string>& names, Colormap m, const std::string& label) {
  const double k = static_cast<double>(names.size()), row = std::min(24.0, r.h / std::max(1.0, k));
  text(cr, r.x, r.y + r.h - k * row - 6, label, 11, HAlign::Left, VAlign::Bottom, 0, true);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double y = r.y + r.h - (static_cast<double>(i) + 1) * row;
    set_colour(cr, colour(m, (static_cast<double>(i) + 0.5) / k));
    cairo_rectangle(cr, r.x, y + 3, r.w, row - 6);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    text(cr, r.x + r.w + 6, y + 0.5 * row, names[i], 11, HAlign::Left, VAlign::Middle);
  }
}

// ---------------------------------------------------------------- line panels
namespace {
void marker(cairo_t* cr, int kind, double x, double y, Rgb c) {
  set_colour(cr, c);
  cairo_new_sub_path(cr);
  switch (kind) {
    case 1:
      cairo_arc(cr, x, y, 3.2, 0, 2 * M_PI);
      cairo_fill(cr);
      break;
    case 2:
      cairo_move_to(cr, x, y - 4.2);
      cairo_line_to(cr, x + 3.8, y + 2.8);
      cairo_line_to(cr, x - 3.8, y + 2.8);
      cairo_close_path(cr);
      cairo_set_line_width(cr, 1.3);
      cairo_stroke(cr);
      break;
    case 3:
      cairo_rectangle(cr, x - 3, y - 3, 6, 6);
      cairo_fill(cr);
      break;
    case 4:
      cairo_arc(cr, x, y, 3.2, 0, 2 * M_PI);
      cairo_set_line_width(cr, 1.2);
      cairo_stroke(cr);
      break;
    default: break;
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
  const double left = 66, right = 12, top = p.title.empty() ? 10 : 26, bottom = 44;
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
    const double pad = 0.06 * (yhi - ylo);
    ylo -= pad;
    yhi += pad;
  }
  { const double pad = 0.03 * (xhi - xlo); xlo -= pad; xhi += pad; }
  return {a, Scale{xlo, xhi, a.x, a.x + a.w}, Scale{ylo, yhi, a.y + a.h, a.y}};
}

/// Grid lines, ticks and tick labels of both axes; returns the width of the widest y tick label
/// (the y axis label goes beyond it).
double draw_ticks(cairo_t* cr, const PanelAxes& ax) {
  const Rect& a = ax.a;
  const Scale &sx = ax.sx, &sy = ax.sy;
  cairo_set_line_width(cr, 0.6);
  const auto xt = nice_ticks(sx.lo, sx.hi, 6), yt = nice_ticks(sy.lo, sy.hi, 6);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, sx(t), a.y);
    cairo_line_to(cr, sx(t), a.y + a.h);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, sx(t), a.y + a.h);
    cairo_line_to(cr, sx(t), a.y + a.h + 4);
    cairo_stroke(cr);
    text(cr, sx(t), a.y + a.h + 6, tick_label(t, xstep), 11, HAlign::Centre, VAlign::Top);
  }
  double widest = 0;
  for (double t : yt) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, a.x, sy(t));
    cairo_line_to(cr, a.x + a.w, sy(t));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, a.x - 4, sy(t));
    cairo_line_to(cr, a.x, sy(t));
    cairo_stroke(cr);
    const std::string l = tick_label(t, ystep);
    widest = std::max(widest, text_width(cr, l, 11));
    text(cr, a.x - 6, sy(t), l, 11, HAlign::Right, VAlign::Middle);
  }
  return widest;
}

/// The y = 0 line (when asked for and inside the range), the frame and the axis labels.
void draw_frame(cairo_t* cr, Rect r, const PanelAxes& ax, const Panel& p, double widest_y_tick) {
  const Rect& a = ax.a;
  if (p.zero_line && ax.sy.lo < 0 && ax.sy.hi > 0) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    cairo_set_line_width(cr, 0.9);
    cairo_move_to(cr, a.x, ax.sy(0));
    cairo_line_to(cr, a.x + a.w, ax.sy(0));
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, a.x, a.y, a.w, a.h);
  cairo_stroke(cr);
  text(cr, a.x + 0.5 * a.w, r.y + r.h - 4, p.xlabel, 12, HAlign::Centre, VAlign::Bottom);
  text(cr, a.x - widest_y_tick - 12, a.y + 0.5 * a.h, fit_text(cr, p.ylabel, 12, a.h), 12, HAlign::Centre,
       VAlign::Bottom, M_PI / 2);
}

/// One series: its line (broken at non-finite points), error bars and markers.
void draw_series(cairo_t* cr, const PanelAxes& ax, const Series& s) {
  const Scale &sx = ax.sx, &sy = ax.sy;
  set_colour(cr, s.colour);
  cairo_set_line_width(cr, 1.6);
  if (s.dashed) {
    const double d[] = {5, 3};
    cairo_set_dash(cr, d, 2, 0);
  }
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
  cairo_set_line_width(cr, 1.0);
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
      covered += px >= cx - 4 && px <= cx + lw + 4 && py >= cy - 4 && py <= cy + lh + 4;
      if (s.line && i + 1 < s.x.size() && std::isfinite(s.x[i + 1]) && std::isfinite(s.y[i + 1]))
        for (double t = 0.2; t < 1; t += 0.2) {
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
  for (auto* s : named) w = std::max(w, text_width(cr, s->label, 10.5));
  const double lw = w + 38, lh = 15.0 * static_cast<double>(named.size()) + 6;
  double lx = a.x + a.w - lw - 6, ly = a.y + 6;
  int fewest = -1;
  for (int corner = 0; corner < 4; ++corner) {
    const double cx = corner % 2 == 0 ? a.x + a.w - lw - 6 : a.x + 6;
    const double cy = corner < 2 ? a.y + 6 : a.y + a.h - lh - 6;
    const int covered = points_covered(ax, p, cx, cy, lw, lh);
    if (fewest < 0 || covered < fewest) fewest = covered, lx = cx, ly = cy;
  }
  cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
  cairo_rectangle(cr, lx, ly, lw, lh);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 0.6);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < named.size(); ++i) {
    const double y = ly + 10.5 + 15.0 * static_cast<double>(i);
    set_colour(cr, named[i]->colour);
    cairo_set_line_width(cr, 1.6);
    if (named[i]->dashed) {
      const double d[] = {5, 3};
      cairo_set_dash(cr, d, 2, 0);
    }
    if (named[i]->line) {
      cairo_move_to(cr, lx + 6, y);
      cairo_line_to(cr, lx + 28, y);
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
    marker(cr, named[i]->marker, lx + 17, y, named[i]->colour);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, lx + 33, y, named[i]->label, 10.5, HAlign::Left, VAlign::Middle);
  }
}
}  // namespace

void draw_panel(cairo_t* cr, Rect r, const Panel& p) {
  const PanelAxes ax = panel_axes(r, p);
  const Rect& a = ax.a;
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!p.title.empty()) text(cr, a.x + 0.5 * a.w, r.y + 4, fit_text(cr, p.title, 12.5, r.w - 10, true), 12.5, HAlign::Centre, VAlign::Top, 0, true);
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
  if (pw * columns < 640) pw = 640.0 / columns;
  const double head = header_height(pw * columns + 20, title, subtitle);
  Canvas c(to, pw * columns + 20, ph * rows + head + 10);
  cairo_t* cr = c.cr();
  draw_header(cr, c.width(), title, subtitle);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    draw_panel(cr, Rect{10 + col * pw, head + row * ph, pw, ph}, panels[i]);
  }
  c.finish();
}

}  // namespace pipeflow::plot
