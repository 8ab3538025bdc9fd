// Trace time-series plots (see trace_plot.hpp).
#include "src/render/trace_plot.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "src/render/image.hpp"
#include "src/render/ticks.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {

namespace {

struct TraceRow {
  std::string kind;
  double t, value, velocity;
};

/// The rows of one trace CSV: kind, t and the two components named by the style.
std::vector<TraceRow> read_trace(const std::string& path, const TracePlotStyle& style) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty (expected `odeatlas trace` output)");
  std::vector<std::string> header;
  for (std::stringstream s(line); std::getline(s, line, ',');) header.push_back(line);
  if (header.size() < 3 || header[0] != "kind" || header[1] != "t")
    throw InputError(path + ":1: not `odeatlas trace` output (the header must start with kind,t)");
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(path + ":1: no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c = column(style.component), v = column(style.velocity_component);
  std::vector<TraceRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    std::vector<std::string> cells;
    for (std::stringstream s(line); std::getline(s, line, ',');) cells.push_back(line);
    if (cells.size() != header.size())
      throw InputError(fmt::format("{}:{}: {} columns, the header has {}", path, number, cells.size(), header.size()));
    auto number_at = [&](std::size_t k) {
      char* end = nullptr;
      const double x = std::strtod(cells[k].c_str(), &end);
      if (end == cells[k].c_str() || *end != '\0' || !std::isfinite(x))
        throw InputError(fmt::format("{}:{}: {} = '{}' is not a finite number", path, number, header[k], cells[k]));
      return x;
    };
    rows.push_back({cells[0], number_at(1), number_at(c), number_at(v)});
  }
  if (rows.size() < 2) throw InputError(path + ": fewer than two rows to plot");
  return rows;
}

bool is_trajectory_row(const std::string& kind) { return kind == "step" || kind == "end" || kind == "section"; }

}  // namespace

void render_traces(const std::vector<std::string>& files, const std::vector<std::string>& labels, const TracePlotStyle& style,
                   const std::string& png) {
  if (!labels.empty() && labels.size() != files.size())
    throw InputError(fmt::format("--label given {} times for {} trace files", labels.size(), files.size()));
  std::vector<std::vector<TraceRow>> traces;
  for (const std::string& f : files) traces.push_back(read_trace(f, style));

  const int width = 900, panel = 300, left = 80, right = 24, top = 44, bottom = 56;
  Image img(width, panel * static_cast<int>(files.size()));
  bool font = true;
  for (std::size_t p = 0; p < traces.size(); ++p) {
    const std::vector<TraceRow>& rows = traces[p];
    double t0 = HUGE_VAL, t1 = -HUGE_VAL, v0 = 0, v1 = 0;  // the surface (0) is always shown
    for (const TraceRow& r : rows) {
      t0 = std::min(t0, r.t);
      t1 = std::max(t1, r.t);
      v0 = std::min(v0, r.value);
      v1 = std::max(v1, r.value);
    }
    const Ticks tx = nice_ticks(t0, t1), ty = nice_ticks(v0, v1, 5);
    const int ox = left, oy = static_cast<int>(p) * panel + top, pw = width - left - right, ph = panel - top - bottom;
    auto X = [&](double t) { return ox + (t - tx.low) / (tx.high - tx.low) * pw; };
    auto Y = [&](double v) { return oy + ph - (v - ty.low) / (ty.high - ty.low) * ph; };
    for (double v : ty.values) {
      img.line(ox, Y(v), ox + pw, Y(v), v == 0 ? Rgb{150, 150, 150} : Rgb{225, 225, 225}, 1);
      img.text(ox - 8, static_cast<int>(Y(v)) + 4, ty.text(v), 12, 2);
    }
    for (double t : tx.values) {
      img.fill(static_cast<int>(X(t)), oy + ph, 1, 6, {0, 0, 0});
      font = img.text(static_cast<int>(X(t)), oy + ph + 20, tx.text(t), 12, 1) && font;
    }
    img.frame(ox - 1, oy - 1, pw + 2, ph + 2, {0, 0, 0});
    const TraceRow* last = nullptr;
    for (const TraceRow& r : rows) {
      if (last) img.line(X(last->t), Y(last->value), X(r.t), Y(r.value), {0, 0, 0}, 1.3);
      last = &r;
    }
    int transversal = 0;
    for (const TraceRow& r : rows) {
      if (is_trajectory_row(r.kind) || std::fabs(r.value) >= style.surface_distance) continue;
      if (std::fabs(r.velocity) < style.grazing_velocity) {
        img.disc(X(r.t), Y(r.value), 5, {220, 0, 0});
        img.text(static_cast<int>(X(r.t)) + 7, static_cast<int>(Y(r.value)) - 8, fmt::format("G{}", transversal), 14, 0, false, {220, 0, 0});
      } else {
        img.square(X(r.t), Y(r.value), 4, {0, 60, 220}, 2);
        ++transversal;
      }
    }
    img.text(ox + pw / 2, oy - 14, labels.empty() ? files[p] : labels[p], 14, 1);
    img.text(ox + pw / 2, oy + ph + 44, "t", 14, 1);
    img.text(22, oy + ph / 2, style.component, 14, 1, true);
    img.disc(ox + pw - 230, oy + 14, 5, {220, 0, 0});
    img.text(ox + pw - 220, oy + 19, "grazing", 12);
    img.square(ox + pw - 140, oy + 14, 4, {0, 60, 220}, 2);
    img.text(ox + pw - 130, oy + 19, "transversal impact", 12);
  }
  if (!font) spdlog::warn("no font found (install fonts-dejavu-core or set ODEATLAS_FONT): the figure has no labels");
  img.write_png(png);
}

}  // namespace odeatlas
