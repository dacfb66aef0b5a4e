// Figures: a PNG that is a real picture (signature, not one colour), SVG and PDF from the same code.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cairo.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "analysis/plot/lines.hpp"
#include "analysis/plot/phase.hpp"
#include "analysis/plot/spacetime.hpp"
#include "analysis/plot/voronoi.hpp"

namespace pipeflow::plot {
namespace {

std::string temp(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("pipeflow_plot_" + std::to_string(getpid()) + "_" + name)).string();
}

std::string head(const std::string& path, std::size_t n) {
  std::ifstream f(path, std::ios::binary);
  std::string s(n, '\0');
  f.read(s.data(), static_cast<std::streamsize>(n));
  return s.substr(0, static_cast<std::size_t>(f.gcount()));
}

/// Number of distinct pixel values of a PNG (0 if it cannot be read).
int distinct_colours(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return 0;
  }
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* d = cairo_image_surface_get_data(s);
  std::vector<std::uint32_t> seen;
  for (int y = 0; y < h && seen.size() < 50; y += 3)
    for (int x = 0; x < w && seen.size() < 50; x += 3) {
      const auto px = *reinterpret_cast<const std::uint32_t*>(d + y * stride + 4 * x);
      if (std::find(seen.begin(), seen.end(), px) == seen.end()) seen.push_back(px);
    }
  cairo_surface_destroy(s);
  return static_cast<int>(seen.size());
}

PhaseFigure sample_phase() {
  PhaseFigure f;
  f.title = "campaign test: mass_flux_mean";
  f.subtitle = "fixed: L = 1 m";
  f.xlabel = "volume fraction phi [-]";
  f.ylabel = "aspect ratio D/d [-]";
  f.metric_label = "mass_flux_mean [kg/s]";
  f.contours = true;
  PhaseFacet p;
  p.xlevels = {"0.1", "0.2", "0.3", "0.4"};
  p.ylevels = {"4", "5", "6"};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      p.values.push_back(0.01 * (i + 1) * (j + 2));
      p.marks.push_back(i == 3 && j == 0 ? CellMark::Jammed : i == 0 && j == 2 ? CellMark::Missing : CellMark::None);
      p.direction.push_back(i == 1 ? 1 : i == 2 ? -1 : 0);
    }
  f.facets = {p, p};
  f.facets[1].title = "pipe.texture = helix";
  return f;
}

TEST(Plot, PhasePngIsAPicture) {
  const std::string path = temp("phase.png");
  render_phase(path, sample_phase());
  EXPECT_EQ(head(path, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(distinct_colours(path), 10);
  std::filesystem::remove(path);
}

/// The first match of `pattern`'s two groups in a file, as numbers (NaN if none).
std::pair<double, double> two_numbers(const std::string& path, const std::string& pattern) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return {NAN, NAN};
  return {std::stod(m[1].str()), std::stod(m[2].str())};
}

TEST(Plot, PngBytesInMemoryAreThoseOfTheFile) {
  const std::string path = temp("phase_bytes.png");
  render_phase(path, sample_phase());
  std::string bytes;
  render_phase(Target::png_bytes(bytes), sample_phase());
  std::ifstream f(path, std::ios::binary);
  std::stringstream file;
  file << f.rdbuf();
  EXPECT_GT(bytes.size(), 1000u);
  EXPECT_TRUE(bytes == file.str()) << bytes.size() << " bytes in memory, " << file.str().size() << " in the file";
  std::filesystem::remove(path);
}

TEST(Plot, SameFigureAsSvgAndPdf) {
  // One figure, three surfaces: the SVG's width and height, the PDF's page (MediaBox) and the PNG's
  // pixels (2 per point, figure.hpp) must be the same size, and the SVG must draw the figure's text
  // (cairo writes each drawn character as one <use> of a glyph: at least the title's letters).
  const std::string svg = temp("phase.svg"), pdf = temp("phase.pdf"), png = temp("phase_size.png");
  const PhaseFigure fig = sample_phase();
  render_phase(svg, fig);
  render_phase(pdf, fig);
  render_phase(png, fig);
  EXPECT_EQ(head(svg, 5), "<?xml");
  EXPECT_EQ(head(pdf, 5), "%PDF-");
  const auto [sw, sh] = two_numbers(svg, "<svg[^>]* width=\"([0-9.]+)pt\" height=\"([0-9.]+)pt\"");
  const auto [pw, ph] = two_numbers(pdf, "/MediaBox \\[ *0 +0 +([0-9.]+) +([0-9.]+) *\\]");
  cairo_surface_t* image = cairo_image_surface_create_from_png(png.c_str());
  ASSERT_EQ(cairo_surface_status(image), CAIRO_STATUS_SUCCESS);
  const double iw = cairo_image_surface_get_width(image), ih = cairo_image_surface_get_height(image);
  cairo_surface_destroy(image);
  EXPECT_GT(sw, 100);
  EXPECT_EQ(sw, pw);
  EXPECT_EQ(sh, ph);
  EXPECT_NEAR(iw, 2 * sw, 1);  // the PNG's size is rounded to whole pixels
  EXPECT_NEAR(ih, 2 * sh, 1);
  std::ifstream f(svg);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::size_t uses = 0;
  for (auto at = text.find("<use xlink:href=\"#glyph"); at != std::string::npos; at = text.find("<use xlink:href=\"#glyph", at + 1))
    ++uses;
  std::size_t letters = 0;
  for (char c : fig.title) letters += c != ' ' ? 1 : 0;
  EXPECT_GE(uses, letters);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  for (const auto& p : {svg, pdf, png}) std::filesystem::remove(p);
}

TEST(Plot, SpacetimeAndLinesArePictures) {
  SpacetimeFigure st;
  st.title = "run x";
  analysis::DensityMap m;
  m.rows = 200;
  m.cols = 50;
  m.dt = 1e-3;
  m.dz = 0.02;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.data.push_back(400 + 300 * std::sin(0.3 * c + 0.05 * r));
  st.panels = {{"species 0", m}, {"species 1", m}};
  const std::string a = temp("st.png"), b = temp("fd.png"), v = temp("vfd.png");
  render_spacetime(a, st);
  EXPECT_GT(distinct_colours(a), 10);
  FundamentalLine line{"D/d = 5", analysis::fundamental_diagram({{0.1, 0.01, 0.02}, {0.2, 0.03, 0.04}, {0.3, 0.02, 0.06}}),
                       {0.001, 0.001, 0.002}, {0.5, NAN, -0.2}, {true, false, true}};
  render_fundamental(b, "fundamental", "", {{"", {line}}});
  EXPECT_GT(distinct_colours(b), 5);
  analysis::SegregationSeries s;
  s.time = {0, 1, 2};
  s.vfd = {0.1, 0.3, 0.5};
  s.vfd_random = {0.1, 0.1, 0.1};
  s.lacey = {1, 0.7, 0.4};
  render_segregation_time(v, "vfd", "", s);
  EXPECT_GT(distinct_colours(v), 5);
  for (const auto& p : {a, b, v}) std::filesystem::remove(p);
}

TEST(Plot, UnknownExtensionIsRefusedByName) {
  try {
    render_phase(temp("phase.bmp"), sample_phase());
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase.bmp"), std::string::npos);
  }
}

double area(const std::vector<P2>& poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2 p = poly[i], q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

TEST(Voronoi, CornersOfTheSquareGetAQuarterEachAndFourEdges) {
  const std::vector<P2> pts = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  const auto cells = voronoi_cells(pts);
  for (const auto& c : cells) EXPECT_NEAR(area(c), 0.25, 1e-12);
  // The centre is equidistant from all four: the diagonal pairs touch in a point, not an edge.
  const auto edges = voronoi_edges(pts);
  EXPECT_EQ(edges.size(), 4u);
  for (const auto& e : edges) EXPECT_NEAR(std::hypot(e.q.x - e.p.x, e.q.y - e.p.y), 0.5, 1e-12);
}

TEST(Voronoi, CellsTileTheSquareAndHoldTheirPoints) {
  std::vector<P2> pts;
  unsigned s = 12345;
  auto next = [&]() { return (s = s * 1103515245u + 12345u) / 4294967296.0; };
  for (int i = 0; i < 40; ++i) pts.push_back({next(), next()});
  pts.push_back(pts[3]);  // a point given twice: its copy has no cell
  const auto cells = voronoi_cells(pts);
  double total = 0;
  for (const auto& c : cells) total += area(c);
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_TRUE(cells.back().empty());
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    // Inside a convex counter-clockwise polygon: left of every edge.
    const auto& c = cells[i];
    for (std::size_t k = 0; k < c.size(); ++k) {
      const P2 a = c[k], b = c[(k + 1) % c.size()];
      EXPECT_GE((b.x - a.x) * (pts[i].y - a.y) - (b.y - a.y) * (pts[i].x - a.x), -1e-12);
    }
  }
  // Every edge lies on the bisector of its two points.
  for (const auto& e : voronoi_edges(pts))
    for (const P2 m : {e.p, e.q})
      EXPECT_NEAR(std::hypot(m.x - pts[e.a].x, m.y - pts[e.a].y), std::hypot(m.x - pts[e.b].x, m.y - pts[e.b].y), 1e-9);
}

TEST(Plot, IrregularPointSetIsDrawnAsCells) {
  PhaseFigure f = sample_phase();
  f.facets.resize(1);
  f.boundary_label = "the regime changes";
  PhaseFacet& p = f.facets[0];
  for (double x : {0.1, 0.2, 0.3, 0.4})
    for (double y : {4.0, 6.0}) {
      PhasePoint q;
      q.x = x;
      q.y = y;
      q.value = x * y;
      q.category = x < 0.25 ? "free_fall" : "steady";
      q.missed_target = x == 0.4;
      p.points.push_back(q);
    }
  PhasePoint mid;  // a refined point
  mid.x = 0.25, mid.y = 5, mid.value = NAN, mid.mark = CellMark::Missing;
  p.points.push_back(mid);
  const std::string path = temp("cells.png"), svg = temp("cells.svg");
  render_phase(path, f);
  render_phase(svg, f);
  EXPECT_EQ(head(path, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(distinct_colours(path), 10);
  std::ifstream in(svg);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("</svg>"), std::string::npos);
  std::filesystem::remove(path);
  std::filesystem::remove(svg);
}

TEST(Plot, NiceTicks) {
  const auto t = nice_ticks(0, 1, 5);
  ASSERT_EQ(t.size(), 6u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.2 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(nice_ticks(0.013, 0.048, 5).front() >= 0.013, true);
  EXPECT_EQ(tick_label(0.25, 0.25), "0.25");
  EXPECT_EQ(tick_label(3, 1), "3");
}

}  // namespace
}  // namespace pipeflow::plot
