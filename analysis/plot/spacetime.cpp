#include "analysis/plot/spacetime.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/plot/figure.hpp"

namespace pipeflow::plot {

void render_spacetime(const Target& to, const SpacetimeFigure& f) {
  const int n = std::max<int>(1, static_cast<int>(f.panels.size()));
  const double left = 70, right = 110, pw = 640, ph = 210, ptop = 26, pbottom = 46;
  const double head = header_height(left + pw + right, f.title, f.subtitle);
  Canvas canvas(to, left + pw + right, head + n * (ptop + ph + pbottom) + 6);
  cairo_t* cr = canvas.cr();
  double vmax = f.vmax;
  if (!(vmax > 0)) {
    std::vector<double> all;
    for (const auto& p : f.panels) all.insert(all.end(), p.map.data.begin(), p.map.data.end());
    if (!all.empty()) {
      const auto k = static_cast<std::size_t>(0.99 * static_cast<double>(all.size() - 1));
      std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
      vmax = all[k];
    }
    if (!(vmax > 0)) vmax = 1;
  }
  draw_header(cr, canvas.width(), f.title, f.subtitle);
  for (int k = 0; k < static_cast<int>(f.panels.size()); ++k) {
    const auto& m = f.panels[static_cast<std::size_t>(k)].map;
    const Rect a{left, head + k * (ptop + ph + pbottom) + ptop, pw, ph};
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, a.x + 0.5 * a.w, a.y - 6, f.panels[static_cast<std::size_t>(k)].title, 12.5, HAlign::Centre, VAlign::Bottom, 0, true);
    if (m.rows > 0 && m.cols > 0) {
      // Raster: pixel (x = row in time, y = column in z, z upward).
      cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, m.rows, m.cols);
      cairo_surface_flush(img);
      unsigned char* data = cairo_image_surface_get_data(img);
      const int stride = cairo_image_surface_get_stride(img);
      for (int r = 0; r < m.rows; ++r)
        for (int c = 0; c < m.cols; ++c) {
          const Rgb col = colour(Colormap::Viridis, m.at(r, c) / vmax);
          auto* px = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(m.cols - 1 - c) * stride) + r;
          *px = (static_cast<std::uint32_t>(std::lround(col.r * 255)) << 16) |
                (static_cast<std::uint32_t>(std::lround(col.g * 255)) << 8) | static_cast<std::uint32_t>(std::lround(col.b * 255));
        }
      cairo_surface_mark_dirty(img);
      cairo_save(cr);
      cairo_rectangle(cr, a.x, a.y, a.w, a.h);
      cairo_clip(cr);
      cairo_translate(cr, a.x, a.y);
      cairo_scale(cr, a.w / m.rows, a.h / m.cols);
      cairo_set_source_surface(cr, img, 0, 0);
      cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
      cairo_paint(cr);
      cairo_restore(cr);
      cairo_surface_destroy(img);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, a.x, a.y, a.w, a.h);
    cairo_stroke(cr);
    // Axes: time of the row edges, z of the bin edges.
    const double t_lo = m.t0 - 0.5 * m.dt, t_hi = m.t0 + (m.rows - 0.5) * m.dt;
    const double z_lo = m.z0 - 0.5 * m.dz, z_hi = m.z0 + (m.cols - 0.5) * m.dz;
    const Scale sx{t_lo, t_hi, a.x, a.x + a.w}, sy{z_lo, z_hi, a.y + a.h, a.y};
    cairo_set_line_width(cr, 0.8);
    const auto xt = nice_ticks(t_lo, t_hi, 8), yt = nice_ticks(z_lo, z_hi, 4);
    const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
    for (double t : xt) {
      cairo_move_to(cr, sx(t), a.y + a.h);
      cairo_line_to(cr, sx(t), a.y + a.h + 4);
      cairo_stroke(cr);
      text(cr, sx(t), a.y + a.h + 6, tick_label(t, xs), 11, HAlign::Centre, VAlign::Top);
    }
    for (double z : yt) {
      cairo_move_to(cr, a.x - 4, sy(z));
      cairo_line_to(cr, a.x, sy(z));
      cairo_stroke(cr);
      text(cr, a.x - 6, sy(z), tick_label(z, ys), 11, HAlign::Right, VAlign::Middle);
    }
    text(cr, a.x + 0.5 * a.w, a.y + a.h + 24, "time t [s]", 12, HAlign::Centre, VAlign::Top);
    text(cr, a.x - 44, a.y + 0.5 * a.h, "height z [m]", 12, HAlign::Centre, VAlign::Bottom, M_PI / 2);
  }
  colour_bar(cr, Rect{left + pw + 14, head + ptop, 16, n * (ptop + ph + pbottom) - ptop - pbottom}, 0, vmax,
             Colormap::Viridis, f.value_label);
  canvas.finish();
}

}  // namespace pipeflow::plot
