#include "analysis/plot/phase.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/plot/voronoi.hpp"

namespace pipeflow::plot {

namespace {

void cross(cairo_t* cr, double x, double y, double s) {
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, x - s, y - s);
  cairo_line_to(cr, x + s, y + s);
  cairo_move_to(cr, x - s, y + s);
  cairo_line_to(cr, x + s, y - s);
  cairo_stroke(cr);
}

/// Vertical arrow centred at (x, y), pointing down (dir = +1, with the flow) or up (-1).
void arrow(cairo_t* cr, double x, double y, double len, int dir) {
  const double tip = y + dir * 0.5 * len, tail = y - dir * 0.5 * len, head = 0.32 * len;
  cairo_set_line_width(cr, 1.8);
  cairo_move_to(cr, x, tail);
  cairo_line_to(cr, x, tip - dir * head * 0.6);
  cairo_stroke(cr);
  cairo_move_to(cr, x, tip);
  cairo_line_to(cr, x - 0.6 * head, tip - dir * head);
  cairo_line_to(cr, x + 0.6 * head, tip - dir * head);
  cairo_close_path(cr);
  cairo_fill(cr);
}

/// Marching squares over cell centres at one level.
void contour(cairo_t* cr, const PhaseFacet& f, double level, const Scale& sx, const Scale& sy) {
  const int nx = static_cast<int>(f.xlevels.size()), ny = static_cast<int>(f.ylevels.size());
  auto v = [&](int i, int j) { return f.values[static_cast<std::size_t>(j * nx + i)]; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const double c[4] = {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)};
      if (!std::all_of(c, c + 4, [](double x) { return std::isfinite(x); })) continue;
      const double px[4] = {double(i), double(i + 1), double(i + 1), double(i)};
      const double py[4] = {double(j), double(j), double(j + 1), double(j + 1)};
      std::vector<std::pair<double, double>> pts;
      for (int e = 0; e < 4; ++e) {
        const int k = (e + 1) % 4;
        if ((c[e] < level) != (c[k] < level)) {
          const double t = (level - c[e]) / (c[k] - c[e]);
          pts.emplace_back(px[e] + t * (px[k] - px[e]), py[e] + t * (py[k] - py[e]));
        }
      }
      for (std::size_t p = 0; p + 1 < pts.size(); p += 2) {
        cairo_move_to(cr, sx(pts[p].first), sy(pts[p].second));
        cairo_line_to(cr, sx(pts[p + 1].first), sy(pts[p + 1].second));
      }
    }
  cairo_stroke(cr);
}

/// Sizes of a phase figure [pt]: facets of one size in a grid of at most 3 columns, a colour bar
/// right of them and a line for the symbol legend below.
struct PhaseLayout {
  static constexpr double bottom = 52, top = 30, gap = 24, bar = 100, legend = 22;
  int columns = 1, rows = 1;
  double aw = 0, ah = 0;  // the heat map of a facet
  double left = 0;        // margin left of the map: the y level labels and the y label
  double fw = 0, fh = 0;  // a facet with its margins
  double width = 0, head = 0;
};

PhaseLayout phase_layout(const PhaseFigure& f) {
  PhaseLayout l;
  const int n = std::max<int>(1, static_cast<int>(f.facets.size()));
  l.columns = std::min(n, 3);
  l.rows = (n + l.columns - 1) / l.columns;
  int nx = 1, ny = 1;
  for (const auto& x : f.facets) nx = std::max<int>(nx, static_cast<int>(x.xlevels.size())), ny = std::max<int>(ny, static_cast<int>(x.ylevels.size()));
  // Cells of 34 to 70 pt, heat maps at least 240 x 200 pt.
  const double cell = std::clamp(360.0 / std::max(nx, ny), 34.0, 70.0);
  l.aw = std::max(240.0, cell * nx);
  l.ah = std::max(200.0, cell * ny);
  // Left margin: room for the widest y level label (≈ 6.2 pt per character at 10.5 pt), at least 78.
  std::size_t widest = 0;
  for (const auto& x : f.facets)
    for (const auto& lv : x.ylevels) widest = std::max(widest, lv.size());
  l.left = std::clamp(30.0 + 6.2 * static_cast<double>(widest), 78.0, 160.0);
  l.fw = l.left + l.aw + l.gap;
  l.fh = l.top + l.ah + l.bottom;
  l.width = std::max(640.0, 20 + l.columns * l.fw + l.bar);
  l.head = header_height(l.width, f.title, f.subtitle);
  return l;
}

/// The values the colour map spans (the colour bar's range).
struct ColourRange {
  double lo = 0, hi = 1;
  double t(double v) const { return (v - lo) / (hi - lo); }  ///< v's place in the map, 0 .. 1
};

/// The symbols drawn in some cell, for the legend.
struct SymbolsUsed {
  bool jammed = false, missing = false, direction = false;
  bool points = false, boundary = false, missed = false;
};

/// A dashed outline just inside the current path (which it clips to): a cell that missed its
/// error target.
void outline_inside(cairo_t* cr, double ink) {
  cairo_save(cr);
  cairo_clip_preserve(cr);
  cairo_set_source_rgb(cr, ink, ink, ink);
  cairo_set_line_width(cr, 8.0);  // 4 pt inside the path, beyond a boundary line's halo
  const double dash[2] = {5.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_stroke(cr);
  cairo_restore(cr);
}

/// Hatching over a cell without a result.
void hatch(cairo_t* cr, double x0, double y0, double cw, double ch) {
  cairo_save(cr);
  cairo_rectangle(cr, x0, y0, cw, ch);
  cairo_clip(cr);
  cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
  cairo_set_line_width(cr, 0.8);
  for (double d = -ch; d < cw; d += 7) {
    cairo_move_to(cr, x0 + d, y0 + ch);
    cairo_line_to(cr, x0 + d + ch, y0);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

/// Cell (i, j) of facet p in the map a (cells cw x ch): its colour, then its mark, wave arrow and
/// value, in black or white, whichever shows on that colour.
void draw_cell(cairo_t* cr, const PhaseFigure& f, const PhaseFacet& p, int i, int j, const Rect& a, double cw,
               double ch, const ColourRange& range, SymbolsUsed& used) {
  const int fx = static_cast<int>(p.xlevels.size());
  const std::size_t idx = static_cast<std::size_t>(j * fx + i);
  const double v = p.values[idx];
  const double x0 = a.x + i * cw, y0 = a.y + a.h - (j + 1) * ch;
  const Rgb c = colour(f.colormap, range.t(v));
  set_colour(cr, c);
  cairo_rectangle(cr, x0, y0, cw + 0.3, ch + 0.3);
  cairo_fill(cr);
  const CellMark m = idx < p.marks.size() ? p.marks[idx] : CellMark::None;
  const double lum = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  const double ink = lum > 0.55 ? 0.0 : 1.0;
  if (m == CellMark::Missing) {  // hatched: no result
    used.missing = true;
    hatch(cr, x0, y0, cw, ch);
    return;
  }
  if (idx < p.missed.size() && p.missed[idx]) {
    used.missed = true;
    cairo_rectangle(cr, x0, y0, cw, ch);
    outline_inside(cr, ink);
  }
  const double s = std::min(cw, ch);
  if (m == CellMark::Jammed) {
    used.jammed = true;
    cairo_set_source_rgb(cr, ink, ink, ink);
    cross(cr, x0 + 0.5 * cw, y0 + 0.5 * ch, 0.22 * s);
  }
  const int dir = idx < p.direction.size() ? p.direction[idx] : 0;
  if (dir != 0) {
    used.direction = true;
    cairo_set_source_rgb(cr, ink, ink, ink);
    arrow(cr, x0 + (m == CellMark::Jammed ? 0.8 : (f.annotate && s >= 40 ? 0.78 : 0.5)) * cw, y0 + 0.5 * ch, 0.5 * s, dir);
  }
  if (f.annotate && s >= 40 && std::isfinite(v) && m != CellMark::Jammed) {
    cairo_set_source_rgb(cr, ink, ink, ink);
    const auto code = static_cast<std::size_t>(std::lround(v));
    const std::string label =
        f.categories.empty() ? number_text(v).substr(0, 7) : code < f.categories.size() ? f.categories[code] : "?";
    text(cr, x0 + (dir ? 0.4 : 0.5) * cw, y0 + 0.5 * ch, fit_text(cr, label, std::min(10.0, s / 4.5), 0.9 * cw),
         std::min(10.0, s / 4.5), HAlign::Centre, VAlign::Middle);
  }
}

/// Category ticks of both axes: every label if they fit, else every k-th. Returns the width of
/// the widest y level label drawn (the y label goes beyond it).
double draw_level_ticks(cairo_t* cr, const PhaseFacet& p, const Rect& a, const Scale& sx, const Scale& sy,
                        double cw, double ch, double left) {
  const int fx = static_cast<int>(p.xlevels.size()), fy = static_cast<int>(p.ylevels.size());
  double wx = 0;
  for (const auto& l : p.xlevels) wx = std::max(wx, text_width(cr, l, 10.5));
  const int every_x = std::max(1, static_cast<int>(std::ceil((wx + 6) / cw)));
  for (int i = 0; i < fx; i += every_x) {
    cairo_move_to(cr, sx(i), a.y + a.h);
    cairo_line_to(cr, sx(i), a.y + a.h + 4);
    cairo_stroke(cr);
    text(cr, sx(i), a.y + a.h + 6, p.xlevels[static_cast<std::size_t>(i)], 10.5, HAlign::Centre, VAlign::Top);
  }
  const int every_y = std::max(1, static_cast<int>(std::ceil(14.0 / ch)));
  double wy = 0;
  for (int j = 0; j < fy; j += every_y) {
    cairo_move_to(cr, a.x - 4, sy(j));
    cairo_line_to(cr, a.x, sy(j));
    cairo_stroke(cr);
    const std::string l = fit_text(cr, p.ylevels[static_cast<std::size_t>(j)], 10.5, left - 24);
    wy = std::max(wy, text_width(cr, l, 10.5));
    text(cr, a.x - 6, sy(j), l, 10.5, HAlign::Right, VAlign::Middle);
  }
  return wy;
}

/// The values of a numeric axis that an irregular facet spans, mapped to [0, 1].
struct AxisSpan {
  double lo = 0, hi = 1;
  double u(double v) const { return hi > lo ? (v - lo) / (hi - lo) : 0.5; }
};

AxisSpan span_of(const std::vector<PhasePoint>& pts, bool x) {
  AxisSpan s{INFINITY, -INFINITY};
  for (const auto& q : pts) {
    s.lo = std::min(s.lo, x ? q.x : q.y);
    s.hi = std::max(s.hi, x ? q.x : q.y);
  }
  return s;
}

/// Whether the boundary runs between two neighbouring points (see PhasePoint).
bool differs(const PhaseFigure& f, const PhasePoint& a, const PhasePoint& b) {
  if (f.boundary_step > 0)
    return std::isfinite(a.level) && std::isfinite(b.level) && std::fabs(a.level - b.level) > f.boundary_step;
  return !a.category.empty() && !b.category.empty() && a.category != b.category;
}

void polygon(cairo_t* cr, const std::vector<P2>& poly, const Rect& a) {
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const double x = a.x + poly[k].x * a.w, y = a.y + a.h - poly[k].y * a.h;
    if (k == 0) cairo_move_to(cr, x, y);
    else cairo_line_to(cr, x, y);
  }
  cairo_close_path(cr);
}

/// Numeric ticks of an irregular facet's axes. Returns the width of the widest y tick label.
double draw_number_ticks(cairo_t* cr, const Rect& a, const AxisSpan& xs, const AxisSpan& ys) {
  const Scale sx{xs.lo, xs.hi, a.x, a.x + a.w}, sy{ys.lo, ys.hi, a.y + a.h, a.y};
  const auto tx = nice_ticks(xs.lo, xs.hi, 5), ty = nice_ticks(ys.lo, ys.hi, 5);
  const double stx = tx.size() > 1 ? tx[1] - tx[0] : 1, sty = ty.size() > 1 ? ty[1] - ty[0] : 1;
  for (double v : tx) {
    cairo_move_to(cr, sx(v), a.y + a.h);
    cairo_line_to(cr, sx(v), a.y + a.h + 4);
    cairo_stroke(cr);
    text(cr, sx(v), a.y + a.h + 6, tick_label(v, stx), 10.5, HAlign::Centre, VAlign::Top);
  }
  double wy = 0;
  for (double v : ty) {
    cairo_move_to(cr, a.x - 4, sy(v));
    cairo_line_to(cr, a.x, sy(v));
    cairo_stroke(cr);
    const std::string l = tick_label(v, sty);
    wy = std::max(wy, text_width(cr, l, 10.5));
    text(cr, a.x - 6, sy(v), l, 10.5, HAlign::Right, VAlign::Middle);
  }
  return wy;
}

/// An irregular facet in the map a: each point's nearest-point cell in the axes' normalised
/// coordinates, coloured by its value (hatched: none; dashed outline: missed its error target),
/// the boundary between neighbours that differ, and the points as dots (X: jammed). Returns the
/// width of the widest y tick label.
double draw_point_cells(cairo_t* cr, const PhaseFigure& f, const PhaseFacet& p, const Rect& a, const ColourRange& range,
                        SymbolsUsed& used) {
  const AxisSpan xs = span_of(p.points, true), ys = span_of(p.points, false);
  std::vector<P2> norm;
  for (const auto& q : p.points) norm.push_back({xs.u(q.x), ys.u(q.y)});
  const auto cells = voronoi_cells(norm);
  auto ink_of = [&](const PhasePoint& q) {
    const Rgb c = colour(f.colormap, range.t(q.value));
    return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b > 0.55 ? 0.0 : 1.0;
  };
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const PhasePoint& q = p.points[i];
    if (cells[i].empty()) continue;
    set_colour(cr, colour(f.colormap, range.t(q.value)));
    polygon(cr, cells[i], a);
    cairo_fill(cr);
    if (q.mark == CellMark::Missing || !std::isfinite(q.value)) {
      used.missing = true;
      cairo_save(cr);
      polygon(cr, cells[i], a);
      cairo_clip(cr);
      hatch(cr, a.x, a.y, a.w, a.h);
      cairo_restore(cr);
    } else if (q.missed_target) {
      used.missed = true;
      polygon(cr, cells[i], a);
      outline_inside(cr, ink_of(q));
    }
  }
  // Thin cell edges, then the boundary on top (a white halo under a black line).
  cairo_set_source_rgba(cr, 1, 1, 1, 0.35);
  cairo_set_line_width(cr, 0.6);
  for (const auto& c : cells)
    if (!c.empty()) polygon(cr, c, a), cairo_stroke(cr);
  const auto edges = voronoi_edges(norm);
  for (const double width : {4.2, 2.0}) {
    for (const auto& e : edges) {
      if (!differs(f, p.points[e.a], p.points[e.b])) continue;
      used.boundary = true;
      cairo_move_to(cr, a.x + e.p.x * a.w, a.y + a.h - e.p.y * a.h);
      cairo_line_to(cr, a.x + e.q.x * a.w, a.y + a.h - e.q.y * a.h);
    }
    if (width > 3) cairo_set_source_rgb(cr, 1, 1, 1);
    else cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, width);
    cairo_stroke(cr);
  }
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const PhasePoint& q = p.points[i];
    const double x = a.x + norm[i].x * a.w, y = a.y + a.h - norm[i].y * a.h;
    used.points = true;
    if (q.mark == CellMark::Jammed) {
      used.jammed = true;
      const double ink = ink_of(q);
      cairo_set_source_rgb(cr, ink, ink, ink);
      cross(cr, x, y, 4);
    } else {
      cairo_arc(cr, x, y, 2.4, 0, 2 * M_PI);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_set_line_width(cr, 0.8);
      cairo_stroke(cr);
    }
    if (q.direction != 0) {
      used.direction = true;
      const double ink = ink_of(q);
      cairo_set_source_rgb(cr, ink, ink, ink);
      arrow(cr, x + 8, y, 10, q.direction);
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  return draw_number_ticks(cr, a, xs, ys);
}

/// Facet k at its place in the grid: title, cells, contours (at the colour bar's ticks), frame,
/// level ticks and axis labels.
void draw_facet(cairo_t* cr, const PhaseFigure& f, int k, const PhaseLayout& l, const ColourRange& range,
                SymbolsUsed& used) {
  const PhaseFacet& p = f.facets[static_cast<std::size_t>(k)];
  const int fx = static_cast<int>(p.xlevels.size()), fy = static_cast<int>(p.ylevels.size());
  const double ox = 10 + (k % l.columns) * l.fw, oy = l.head + (k / l.columns) * l.fh;
  const Rect a{ox + l.left, oy + l.top, l.aw, l.ah};
  const double cw = a.w / fx, ch = a.h / fy;
  const Scale sx{-0.5, fx - 0.5, a.x, a.x + a.w}, sy{-0.5, fy - 0.5, a.y + a.h, a.y};
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!p.title.empty()) text(cr, a.x + 0.5 * a.w, oy + 8, fit_text(cr, p.title, 12.5, l.fw - 10, true), 12.5, HAlign::Centre, VAlign::Top, 0, true);
  if (!p.points.empty()) {
    const double wy = draw_point_cells(cr, f, p, a, range, used);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_stroke(cr);
    text(cr, a.x + 0.5 * a.w, oy + l.fh - 8, f.xlabel, 12, HAlign::Centre, VAlign::Bottom);
    text(cr, a.x - wy - 12, a.y + 0.5 * a.h, fit_text(cr, f.ylabel, 12, a.h), 12, HAlign::Centre, VAlign::Bottom, M_PI / 2);
    return;
  }
  for (int j = 0; j < fy; ++j)
    for (int i = 0; i < fx; ++i) draw_cell(cr, f, p, i, j, a, cw, ch, range, used);
  if (f.contours) {
    cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
    cairo_set_line_width(cr, 1.3);
    for (double level : nice_ticks(range.lo, range.hi, 6)) contour(cr, p, level, sx, sy);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, a.x, a.y, a.w, a.h);
  cairo_stroke(cr);
  const double wy = draw_level_ticks(cr, p, a, sx, sy, cw, ch, l.left);
  text(cr, a.x + 0.5 * a.w, oy + l.fh - 8, f.xlabel, 12, HAlign::Centre, VAlign::Bottom);
  text(cr, a.x - wy - 12, a.y + 0.5 * a.h, fit_text(cr, f.ylabel, 12, a.h), 12, HAlign::Centre, VAlign::Bottom, M_PI / 2);
}

/// One line below the facets naming the symbols that some cell shows (none: no line).
/// Whether the figure's legend may take a second line: figures of nearest-point cells or with
/// replicate marks have more symbols (the legend of plain grids stays one line, as it was).
bool roomy_legend(const PhaseFigure& f) {
  for (const auto& p : f.facets)
    if (!p.points.empty() || std::find(p.missed.begin(), p.missed.end(), true) != p.missed.end()) return true;
  return false;
}

/// The line(s) below the facets naming the symbols that some cell shows (none: nothing drawn);
/// the last line's bottom at y, at most `width` wide when `roomy` (else one line).
void draw_symbol_legend(cairo_t* cr, const PhaseFigure& f, const SymbolsUsed& used, double x, double y, double width,
                        bool roomy) {
  std::vector<std::string> items;
  if (used.points) items.push_back("dots = runs, cells = nearest run");
  if (used.boundary) items.push_back("line = " + f.boundary_label);
  if (used.missed) items.push_back("dashed outline = error target missed");
  if (used.jammed) items.push_back("X = jammed");
  if (used.direction)
    items.push_back(f.direction_legend.empty() ? "arrow down = density waves travel with the flow, up = against it"
                                               : f.direction_legend);
  if (used.missing) items.push_back("hatched = no result");
  std::vector<std::string> lines(1);
  for (const auto& item : items) {
    const std::string joined = lines.back().empty() ? item : lines.back() + "    " + item;
    if (roomy && !lines.back().empty() && text_width(cr, joined, 10.5) > width) lines.push_back(item);
    else lines.back() = joined;
  }
  if (items.empty()) return;
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  for (std::size_t k = 0; k < lines.size(); ++k)
    text(cr, x, y - 14.0 * static_cast<double>(lines.size() - 1 - k), lines[k], 10.5, HAlign::Left, VAlign::Bottom);
}

}  // namespace

void render_phase(const Target& to, const PhaseFigure& f) {
  const PhaseLayout l = phase_layout(f);
  const bool roomy = roomy_legend(f);
  Canvas canvas(to, l.width, l.head + l.rows * l.fh + l.legend + 10 + (roomy ? 14 : 0));
  cairo_t* cr = canvas.cr();
  ColourRange range{f.lo, f.hi};
  const double codes = static_cast<double>(f.categories.size());
  if (!f.categories.empty()) range = {-0.5, codes - 0.5};  // code k at the middle of its 1/K of the map
  else if (!f.fixed_range) {
    std::vector<double> all;
    for (const auto& x : f.facets) {
      all.insert(all.end(), x.values.begin(), x.values.end());
      for (const auto& q : x.points) all.push_back(q.value);
    }
    finite_range(all, range.lo, range.hi);
  }
  draw_header(cr, canvas.width(), f.title, f.subtitle);
  // Centre the facets (and the colour bar) when the canvas is wider than they need.
  const double shift = 0.5 * (l.width - (20 + l.columns * l.fw + l.bar));
  cairo_translate(cr, shift, 0);
  SymbolsUsed used;
  for (int k = 0; k < static_cast<int>(f.facets.size()); ++k) draw_facet(cr, f, k, l, range, used);
  const Rect bar{20 + l.columns * l.fw - 4, l.head + l.top, 16, std::min(l.ah, l.rows * l.fh - l.top - l.bottom)};
  if (f.categories.empty()) colour_bar(cr, bar, range.lo, range.hi, f.colormap, f.metric_label);
  else category_legend(cr, bar, f.categories, f.colormap, f.metric_label);
  const double legend_x = 10 + l.left - shift + 10;
  draw_symbol_legend(cr, f, used, legend_x, canvas.height() - 12, canvas.width() - shift - legend_x - 10, roomy);
  canvas.finish();
}

}  // namespace pipeflow::plot
