#include "analysis/plot/phase.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace

void render_phase(const std::string& path, const PhaseFigure& f) {
  const int n = std::max<int>(1, static_cast<int>(f.facets.size()));
  const int columns = std::min(n, 3), rows = (n + columns - 1) / columns;
  int nx = 1, ny = 1;
  for (const auto& x : f.facets) nx = std::max<int>(nx, static_cast<int>(x.xlevels.size())), ny = std::max<int>(ny, static_cast<int>(x.ylevels.size()));
  // Cells at least 34 pt, facets at least 300 x 240.
  const double cell = std::clamp(360.0 / std::max(nx, ny), 34.0, 70.0);
  const double aw = std::max(240.0, cell * nx), ah = std::max(200.0, cell * ny);
  // Left margin: room for the widest y level label (≈ 6.2 pt per character at 10.5 pt), at least 78.
  std::size_t widest = 0;
  for (const auto& x : f.facets)
    for (const auto& l : x.ylevels) widest = std::max(widest, l.size());
  const double left = std::clamp(30.0 + 6.2 * static_cast<double>(widest), 78.0, 160.0);
  const double bottom = 52, top = 30, gap = 24, bar = 100;
  const double fw = left + aw + gap, fh = top + ah + bottom;
  const double width = std::max(640.0, 20 + columns * fw + bar);
  const double head = header_height(width, f.title, f.subtitle), legend = 22;
  Canvas canvas(path, width, head + rows * fh + legend + 10);
  cairo_t* cr = canvas.cr();
  double lo = f.lo, hi = f.hi;
  if (!f.fixed_range) {
    std::vector<double> all;
    for (const auto& x : f.facets) all.insert(all.end(), x.values.begin(), x.values.end());
    finite_range(all, lo, hi);
  }
  auto t_of = [&](double v) { return (v - lo) / (hi - lo); };
  draw_header(cr, canvas.width(), f.title, f.subtitle);
  // Centre the facets (and the colour bar) when the canvas is wider than they need.
  const double shift = 0.5 * (width - (20 + columns * fw + bar));
  cairo_translate(cr, shift, 0);
  bool any_jam = false, any_missing = false, any_dir = false;
  for (int k = 0; k < static_cast<int>(f.facets.size()); ++k) {
    const PhaseFacet& p = f.facets[static_cast<std::size_t>(k)];
    const int fx = static_cast<int>(p.xlevels.size()), fy = static_cast<int>(p.ylevels.size());
    const double ox = 10 + (k % columns) * fw, oy = head + (k / columns) * fh;
    const Rect a{ox + left, oy + top, aw, ah};
    const double cw = a.w / fx, ch = a.h / fy;
    const Scale sx{-0.5, fx - 0.5, a.x, a.x + a.w}, sy{-0.5, fy - 0.5, a.y + a.h, a.y};
    cairo_set_source_rgb(cr, 0, 0, 0);
    if (!p.title.empty()) text(cr, a.x + 0.5 * a.w, oy + 8, fit_text(cr, p.title, 12.5, fw - 10, true), 12.5, HAlign::Centre, VAlign::Top, 0, true);
    for (int j = 0; j < fy; ++j)
      for (int i = 0; i < fx; ++i) {
        const std::size_t idx = static_cast<std::size_t>(j * fx + i);
        const double v = p.values[idx];
        const double x0 = a.x + i * cw, y0 = a.y + a.h - (j + 1) * ch;
        const Rgb c = colour(f.colormap, t_of(v));
        set_colour(cr, c);
        cairo_rectangle(cr, x0, y0, cw + 0.3, ch + 0.3);
        cairo_fill(cr);
        const CellMark m = idx < p.marks.size() ? p.marks[idx] : CellMark::None;
        const double lum = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
        const double ink = lum > 0.55 ? 0.0 : 1.0;
        if (m == CellMark::Missing) {  // hatched: no result
          any_missing = true;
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
          continue;
        }
        const double s = std::min(cw, ch);
        if (m == CellMark::Jammed) {
          any_jam = true;
          cairo_set_source_rgb(cr, ink, ink, ink);
          cross(cr, x0 + 0.5 * cw, y0 + 0.5 * ch, 0.22 * s);
        }
        const int dir = idx < p.direction.size() ? p.direction[idx] : 0;
        if (dir != 0) {
          any_dir = true;
          cairo_set_source_rgb(cr, ink, ink, ink);
          arrow(cr, x0 + (m == CellMark::Jammed ? 0.8 : (f.annotate && s >= 40 ? 0.78 : 0.5)) * cw, y0 + 0.5 * ch, 0.5 * s, dir);
        }
        if (f.annotate && s >= 40 && std::isfinite(v) && m != CellMark::Jammed) {
          cairo_set_source_rgb(cr, ink, ink, ink);
          text(cr, x0 + (dir ? 0.4 : 0.5) * cw, y0 + 0.5 * ch, number_text(v).substr(0, 7), std::min(10.0, s / 4.5), HAlign::Centre, VAlign::Middle);
        }
      }
    if (f.contours) {
      cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
      cairo_set_line_width(cr, 1.3);
      for (double level : nice_ticks(lo, hi, 6)) contour(cr, p, level, sx, sy);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_stroke(cr);
    // Category ticks: every label if they fit, else every k-th.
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
    text(cr, a.x + 0.5 * a.w, oy + fh - 8, f.xlabel, 12, HAlign::Centre, VAlign::Bottom);
    text(cr, a.x - wy - 12, a.y + 0.5 * a.h, fit_text(cr, f.ylabel, 12, a.h), 12, HAlign::Centre, VAlign::Bottom, M_PI / 2);
  }
  colour_bar(cr, Rect{20 + columns * fw - 4, head + top, 16, std::min(ah, rows * fh - top - bottom)}, lo, hi,
             f.colormap, f.metric_label);
  // Legend of the symbols used.
  std::string legend_text;
  if (any_jam) legend_text += "X = jammed    ";
  if (any_dir) legend_text += "arrow down = density waves travel with the flow, up = against it    ";
  if (any_missing) legend_text += "hatched = no result";
  if (!legend_text.empty()) {
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    text(cr, 10 + left - shift + 10, canvas.height() - 12, legend_text, 10.5, HAlign::Left, VAlign::Bottom);
  }
  canvas.finish();
}

}  // namespace pipeflow::plot
