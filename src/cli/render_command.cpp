// `odeatlas render`: a field of an atlas over two dimensions, or trace time series, as a PNG.
#include "src/cli/render_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "src/render/image.hpp"
#include "src/render/axis_ticks.hpp"
#include "src/render/palette.hpp"
#include "src/render/ticks.hpp"
#include "src/render/trace_plot.hpp"
#include "src/util/errors.hpp"
#include "src/util/output_path.hpp"

namespace odeatlas {

CLI::App* add_render_command(CLI::App& app, RenderArguments& a) {
  CLI::App* c = app.add_subcommand("render", "draw a field of an atlas over two of its dimensions, or trace CSV output, into a PNG");
  c->add_option("input", a.inputs, "an atlas file, or one or more CSV files written by `odeatlas trace`")->required();
  c->add_option("--field", a.query.field, "atlas: dataset to draw (e.g. period, max, event_state)");
  c->add_option("--out", a.out, "PNG file")->required();
  c->add_option("--select", a.query.selects, "atlas: DIM=VALUE (nearest coordinate), DIM=#INDEX or DIM=NAME (repeatable)");
  c->add_option("--where", a.query.wheres, "atlas: FIELD=VALUE: only problems whose FIELD equals VALUE (e.g. period=1)");
  c->add_option("--reduce", a.query.reduce, "atlas: over the dimensions left (ensemble members): max, min, mean, first, spread")
      ->check(CLI::IsMember({"max", "min", "mean", "first", "spread"}));
  c->add_option("--palette", a.palette, "atlas: auto, period, whitered, viridis");
  c->add_flag("--abs", a.query.absolute, "atlas: colour the absolute value");
  c->add_option("--level", a.query.finest_level,
                "atlas: an adaptive scan's finest level drawn (default: all, the composite; 0: level 0 alone)")
      ->check(CLI::Range(0, 30));
  c->add_flag("--level-boundaries", a.level_boundaries, "atlas: draw the borders between an adaptive scan's levels");
  c->add_option("--low", a.low, "atlas: value at the bottom of the colour range");
  c->add_option("--high", a.high, "atlas: value at the top of the colour range");
  c->add_option("--component", a.component, "trace: the component plotted against t (default y1)");
  c->add_option("--grazing-velocity", a.grazing_velocity,
                "trace: an event on the surface (|component| < 0.01) slower than this is a grazing (default 0.1)");
  c->add_option("--velocity-component", a.grazing_component, "trace: the velocity compared with it (default y2)");
  c->add_option("--label", a.labels, "trace: a panel title per CSV file (default: the file name)");
  return c;
}

namespace {

bool is_csv(const std::string& path) { return path.size() > 4 && path.substr(path.size() - 4) == ".csv"; }

}  // namespace

void render(const RenderArguments& a) {
  require_output_folder(a.out, "--out");
  if (std::all_of(a.inputs.begin(), a.inputs.end(), is_csv)) {
    TracePlotStyle style{a.component, a.grazing_component, a.grazing_velocity, 0.01};
    render_traces(a.inputs, a.labels, style, a.out);
    return;
  }
  if (a.inputs.size() != 1) throw InputError("render takes one atlas (or only .csv trace files)");
  if (a.query.field.empty()) throw InputError("render " + a.inputs[0] + ": --field is required for an atlas");
  FieldQuery q = a.query;
  q.atlas = a.inputs[0];
  const FieldGrid grid = read_field_grid(q);
  render_field(grid, a.query.field + (q.absolute ? " (absolute value)" : ""), a, {});
}

void render_field(const FieldGrid& g, const std::string& title, const RenderArguments& a, const Overlay& overlay) {
  const std::string& field = a.query.field;
  const Palette palette = palette_named(a.palette != "auto" ? a.palette
                                        : (field == "period" || field == "attractor_count") ? "period"
                                        : field == "event_state" ? "whitered" : "viridis");
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (double v : g.values)
    if (!std::isnan(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (a.low) lo = *a.low;
  if (a.high) hi = *a.high;
  if (!(lo <= hi)) lo = hi = 0;
  auto colour = [&](double v) {
    return palette == Palette::periods ? period_colour(v) : palette == Palette::white_red ? white_red(v, lo, hi) : viridis(v, lo, hi);
  };

  // Layout: plot area, axes, colour bar or legend.
  const std::size_t nx = g.x.size, ny = g.y.size;
  const int cell = std::max(1, std::min(600 / static_cast<int>(nx), 600 / static_cast<int>(ny)));
  const int pw = cell * static_cast<int>(nx), ph = cell * static_cast<int>(ny);
  const int left = 90, top = 50, right = 150, bottom = 70;
  Image img(left + pw + right, top + ph + bottom);
  for (std::size_t y = 0; y < ny; ++y)
    for (std::size_t x = 0; x < nx; ++x)
      img.fill(left + static_cast<int>(x) * cell, top + ph - (static_cast<int>(y) + 1) * cell, cell, cell, colour(g.at(y, x)));
  if (a.level_boundaries && !g.level.empty())  // where the finest covering level changes
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x) {
        const int l = g.level[y * nx + x];
        if ((x + 1 < nx && g.level[y * nx + x + 1] != l) || (y + 1 < ny && g.level[(y + 1) * nx + x] != l))
          img.fill(left + static_cast<int>(x) * cell, top + ph - (static_cast<int>(y) + 1) * cell, cell, cell, {40, 40, 40});
      }
  // Overlay: index (x, y) is the centre of cell (y, x).
  auto px = [&](double x) { return left + (x + 0.5) * cell; };
  auto py = [&](double y) { return top + ph - (y + 0.5) * cell; };
  for (const Polyline& l : overlay.lines)
    for (std::size_t i = 0; i + 1 < l.size(); ++i) img.line(px(l[i].x), py(l[i].y), px(l[i + 1].x), py(l[i + 1].y), {0, 90, 200}, 1.2);
  for (const Marker& f : overlay.points) {
    img.line(px(f.x - f.half_width_x), py(f.y), px(f.x + f.half_width_x), py(f.y), {0, 0, 0}, 2);
    img.line(px(f.x), py(f.y - f.half_width_y), px(f.x), py(f.y + f.half_width_y), {0, 0, 0}, 2);
    img.disc(px(f.x), py(f.y), 3, {0, 0, 0});
    for (int k = 0; k < 48; ++k) {  // a ring around it, white-edged so it shows on any colour
      const double a0 = 2 * M_PI * k / 48, a1 = 2 * M_PI * (k + 1) / 48;
      img.line(px(f.x) + 11 * std::cos(a0), py(f.y) + 11 * std::sin(a0), px(f.x) + 11 * std::cos(a1), py(f.y) + 11 * std::sin(a1), {255, 255, 255}, 4);
      img.line(px(f.x) + 11 * std::cos(a0), py(f.y) + 11 * std::sin(a0), px(f.x) + 11 * std::cos(a1), py(f.y) + 11 * std::sin(a1), {0, 0, 0}, 2);
    }
  }
  img.frame(left - 1, top - 1, pw + 2, ph + 2, {0, 0, 0});
  bool font = true;
  for (const AxisTick& t : axis_ticks(g.x)) {
    const int tx = left + static_cast<int>(std::lround((t.index + 0.5) * cell));
    img.fill(tx, top + ph, 1, 6, {0, 0, 0});
    font = img.text(tx, top + ph + 20, t.text, 12, 1) && font;
  }
  for (const AxisTick& t : axis_ticks(g.y)) {
    const int ty = top + ph - static_cast<int>(std::lround((t.index + 0.5) * cell));
    img.fill(left - 6, ty, 6, 1, {0, 0, 0});
    img.text(left - 9, ty + 4, t.text, 12, 2);
  }
  img.text(left + pw / 2, top + ph + 48, g.x.title(), 15, 1);
  img.text(22, top + ph / 2, g.y.title(), 15, 1, true);
  img.text(left + pw / 2, 30, title + (g.selection.empty() ? "" : "   (" + g.selection + ")"), 15, 1);
  const int bx = left + pw + 30;
  if (palette == Palette::periods) {
    for (int p = 1; p <= 7; ++p) {
      const int y = top + (p - 1) * 26;
      img.fill(bx, y, 20, 20, period_colour(p == 7 ? 0 : p));
      img.text(bx + 28, y + 15, p == 7 ? "none" : fmt::format("period {}", p), 13);
    }
  } else {
    for (int j = 0; j < ph; ++j) img.fill(bx, top + j, 20, 1, colour(hi - (hi - lo) * j / std::max(1, ph - 1)));
    img.frame(bx - 1, top - 1, 22, ph + 2, {0, 0, 0});
    const Ticks ticks = ticks_within(lo, hi);
    for (double v : ticks.values) {
      const int y = top + ph - 1 - static_cast<int>(std::lround(hi > lo ? (v - lo) / (hi - lo) * (ph - 1) : 0.0));
      img.fill(bx + 20, y, 5, 1, {0, 0, 0});
      img.text(bx + 28, y + 5, ticks.text(v), 12);
    }
  }
  if (!font) spdlog::warn("no font found (install fonts-dejavu-core or set ODEATLAS_FONT): the figure has no labels");
  img.write_png(a.out);
}

}  // namespace odeatlas
