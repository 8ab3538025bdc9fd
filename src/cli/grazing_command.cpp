// `odeatlas grazing`: grazing lines and focal points of a y2E map (see grazing_command.hpp).
#include "src/cli/grazing_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "src/analysis/focal_points.hpp"
#include "src/analysis/job_points.hpp"
#include "src/atlas/h5.hpp"
#include "src/cli/render_command.hpp"
#include "src/job/job_parser.hpp"
#include "src/model_catalog.hpp"
#include "src/util/errors.hpp"
#include "src/util/output_path.hpp"

namespace odeatlas {

CLI::App* add_grazing_command(CLI::App& app, GrazingArguments& a) {
  CLI::App* c = app.add_subcommand("grazing", "extract the grazing lines and their focal points from a y2E map (JSON)");
  c->add_option("atlas", a.query.atlas, "atlas of the grazing protocol (stop at the (k+1)-th impact)")->required();
  c->add_option("--out", a.out, "JSON file for the lines and focal points")->required();
  c->add_option("--png", a.png, "also draw the map with the lines and focal points");
  c->add_option("--field", a.query.field, "the map (default event_state)");
  c->add_option("--select", a.query.selects, "DIM=VALUE as for render (default component=y2)");
  c->add_option("--order", a.order, "k of the lines (default: the atlas job's stop_count - 1)");
  c->add_option("--zero", a.jumps.zero, "a cell below this |value| is on the grazing side (default 0.35)");
  c->add_option("--jump", a.jumps.jump, "the least jump across a line (default 0.25)");
  c->add_option("--ratio", a.jumps.ratio, "the grazing side is below this fraction of the other (default 0.4)");
  c->add_option("--min-points", a.jumps.min_points, "shortest line kept, in points (default 3)");
  c->add_option("--line-depth", a.lines.depth, "bisection levels along each edge where the map jumps, to find and place the lines "
                "between its cells; 0: the lines from the map alone, to half a cell (default 6: 1/64 of a cell)");
  c->add_option("--line-budget", a.line_budget,
                "at most this many problems for the line sampling and tracing together (default: 8 a map cell, at least 2^21)");
  c->add_option("--trace-waves", a.tracing.waves, "blocks of cells followed past each open end of a line on a finer lattice; "
                "0: ends not followed (default 4096)");
  c->add_option("--trace-lattice", a.tracing.lattice, "intervals per region side of the tracing lattice (default 8)");
  c->add_option("--trace-levels", a.tracing.levels, "lattices within lattices where a traced line ends: followed to "
                "1 / lattice^levels of a map cell (default 3)");
  c->add_option("--candidate-threshold", a.search.threshold,
                 "focal-point candidates: local minima of min_speed below this fraction of the map's median (default 0.05)");
  c->add_option("--focal-radius", a.search.radius, "least distance between candidates in map cells (default 2)");
  c->add_option("--candidates", a.search.candidates, "at most this many candidates, the lowest first (default 4000)");
  c->add_option("--refine", a.search.refine.levels, "nested windows integrated per surviving candidate; 0: no refinement, "
                "the map's 6 lowest minima reported as they are (default 8)");
  c->add_option("--refine-cells", a.search.refine.cells, "problems per window side (default 64)");
  c->add_option("--backend", a.backend, "for the refinement: auto, cpu, cuda")->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  return c;
}

namespace {

Job atlas_job(const std::string& atlas) {
  h5::Handle file(H5Fopen(atlas.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + atlas);
  return parse_job(h5::read_string_attribute(file, "job_text"), atlas + " (job_text)");
}

std::size_t axis_named(const Job& job, const std::string& name) {
  for (std::size_t k = 0; k < job.axes.size(); ++k)
    if (job.axes[k].label == name) return k;
  throw InputError("the atlas job has no axis '" + name + "'");
}

void check(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

bool has_field(const std::string& atlas, const std::string& field) {
  h5::Handle file(H5Fopen(atlas.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + atlas);
  return H5Lexists(file, field.c_str(), H5P_DEFAULT) > 0;
}

/// The state component of the map when the job's problems can be sampled between its cells
/// (event_state of one component, of a refinable job, unmasked); why not otherwise.
std::optional<int> sampled_component(const Job& job, const FieldQuery& q, std::string& why_not) {
  why_not.clear();
  if (!refinable(job)) why_not = "that needs a job of exactly two single axes and no ensemble";
  else if (q.field != "event_state") why_not = "that needs the map of event_state";
  else if (!q.wheres.empty()) why_not = "the map is masked (--where)";
  else if (q.selects.size() != 1 || q.selects[0].rfind("component=", 0) != 0) why_not = "that needs --select component=NAME alone";
  if (!why_not.empty()) return std::nullopt;
  return find_model(job.model).component_index(q.selects[0].substr(std::string("component=").size()));
}

}  // namespace

void extract_grazing_lines(GrazingArguments a) {
  check(a.jumps.zero > 0 && a.jumps.jump > 0 && a.jumps.ratio > 0 && a.jumps.ratio < 1,
        "--zero and --jump must be > 0 and --ratio in (0, 1)");
  check(a.search.radius >= 0, "--focal-radius must be >= 0");
  check(a.search.threshold > 0, "--candidate-threshold must be > 0");
  check(a.search.candidates >= 1, "--candidates must be >= 1");
  check(a.search.refine.levels == 0 || a.search.refine.levels >= 3,
        "--refine must be 0 (no refinement) or at least 3 levels (convergence is judged over the finer half)");
  check(a.search.refine.cells >= 8, "--refine-cells must be >= 8");
  check(a.lines.depth >= 0 && a.lines.depth <= 20, "--line-depth must be in 0..20");
  check(!a.line_budget || *a.line_budget > 0, "--line-budget must be > 0");
  check(a.tracing.waves >= 0, "--trace-waves must be >= 0");
  check(a.tracing.lattice >= 2 && a.tracing.lattice <= 64, "--trace-lattice must be in 2..64");
  check(a.tracing.levels >= 1 && a.tracing.levels <= 6, "--trace-levels must be in 1..6");
  require_output_folder(a.out, "--out");
  if (!a.png.empty()) require_output_folder(a.png, "--png");  // before the refinement's integrations
  if (a.query.selects.empty() && a.query.field == "event_state") a.query.selects = {"component=y2"};
  const FieldGrid grid = read_field_grid(a.query);
  const Job job = atlas_job(a.query.atlas);
  if (!a.order) check(job.protocol.stop_event >= 0, a.query.atlas + ": its job does not stop at an event; give the order with --order");
  const long long order = a.order ? *a.order : job.protocol.stop_count - 1;
  check(order >= 0, "--order must be >= 0");
  const std::size_t nx = grid.x.size, ny = grid.y.size;
  a.lines.budget = a.line_budget ? *a.line_budget : std::max(8 * static_cast<long long>(nx * ny), 1LL << 21);

  std::unique_ptr<Backend> backend;  // made when something is integrated: the line sampling, the focal search
  const auto integrating = [&]() -> Backend& {
    if (!backend) backend = make_backend(backend_for_model(a.backend, job.model));
    return *backend;
  };

  // The lines: where the map's cells straddle them, or, sampled along the edges where it jumps,
  // also where they pass between its cells.
  std::vector<EdgeCrossing> crossings;
  nlohmann::ordered_json sampling, tracing;
  std::vector<Polyline> traced;
  std::string why_not;
  const std::optional<int> component = a.lines.depth > 0 ? sampled_component(job, a.query, why_not) : std::nullopt;
  if (component) {
    const PointSampler sampler =
        event_state_sampler(job, axis_named(job, grid.x.name), axis_named(job, grid.y.name), *component, integrating());
    const SampledCrossings s = sample_crossings(grid, a.jumps, a.lines, sampler);
    crossings = s.crossings;
    sampling = {{"depth", s.depth}, {"requested_depth", a.lines.depth}, {"budget", a.lines.budget},
                {"edges_sampled", s.edges}, {"crossings", s.crossings.size()}, {"hidden_on_map", s.hidden},
                {"dismissed", s.dismissed}, {"problems_integrated", s.problems}};
    spdlog::info("line sampling: {} edges where the map jumps, bisected {} times ({} problems): {} crossings, {} of them between cells "
                 "that straddle no line, {} straddles of the map dismissed",
                 s.edges, s.depth, s.problems, s.crossings.size(), s.hidden, s.dismissed);
    if (a.tracing.waves > 0) {
      const long long left = a.lines.budget - s.problems;
      TracedLines t = trace_line_ends(grid, crossings, a.jumps, a.tracing, left, sampler);
      if (t.budget_spent)
        spdlog::warn("line tracing stopped at the budget ({} problems with the sampling, --line-budget): some ends not followed "
                     "to the finest lattice", a.lines.budget);
      tracing = {{"lattice", a.tracing.lattice}, {"levels", a.tracing.levels}, {"waves", t.waves}, {"max_waves", a.tracing.waves}, {"ends", t.ends}, {"specks", t.specks},
                 {"regions_sampled", t.regions}, {"pieces", t.lines.size()}, {"budget_spent", t.budget_spent},
                 {"problems_integrated", t.problems}};
      spdlog::info("line tracing: {} open ends followed through {} regions on {}-lattices in {} waves ({} problems): {} pieces", t.ends,
                   t.regions, a.tracing.lattice, t.waves, t.problems, t.lines.size());
      traced = std::move(t.lines);
    }
  } else {
    if (a.lines.depth > 0)
      spdlog::warn("{}: the lines are not sampled between the map's cells ({}); they are the map's own, to half a cell (as with "
                   "--line-depth 0)", a.query.atlas, why_not);
    crossings = map_crossings(grid.values, nx, ny, a.jumps);
  }
  std::vector<Polyline> lines = link_crossings(crossings, nx, ny, a.jumps.min_points);
  const std::size_t from_map = lines.size();
  lines.insert(lines.end(), traced.begin(), traced.end());

  // Focal points: minima of the slowest passage, refined by nested windows of the job's problems.
  nlohmann::ordered_json jf = nlohmann::ordered_json::array(), jr = nlohmann::ordered_json::array(), search;
  Overlay overlay{lines, {}};
  if (!has_field(a.query.atlas, "min_speed")) {
    spdlog::warn("{} has no min_speed field: no focal points (add min_speed to the job's fields)", a.query.atlas);
  } else {
    // The same problems as the map: its selections and masks, but no component (min_speed has none).
    FieldQuery sq{a.query.atlas, "min_speed", {}, a.query.wheres, "first", false};
    for (const std::string& s : a.query.selects)
      if (s.rfind("component=", 0) != 0) sq.selects.push_back(s);
    const FieldGrid speeds = read_field_grid(sq);
    if (speeds.x.name != grid.x.name || speeds.y.name != grid.y.name || speeds.x.size != nx || speeds.y.size != ny)
      throw InputError(fmt::format("min_speed spans {} x {} but {} spans {} x {} after the selections", speeds.y.name, speeds.x.name,
                                   a.query.field, grid.y.name, grid.x.name));
    // Refinement re-integrates the job's problems around a point: jobs of exactly these two axes.
    bool refine = a.search.refine.levels > 0;
    if (refine && !refinable(job)) {
      spdlog::warn("{}: focal points are not refined (that needs a job of exactly two single axes and no ensemble); "
                   "they are the map's minima, to within a cell (as with --refine 0)", a.query.atlas);
      refine = false;
    }
    const auto estimate = [&](const std::string& x_name, double x, const std::string& y_name, double y) {
      return nlohmann::ordered_json{{x_name, x}, {y_name, y}};
    };
    if (!refine) {
      // Unrefined: the map's 6 lowest minima, a sixteenth of the grid apart (candidates, not verdicts).
      for (const GridMinimum& m : find_minima(speeds.values, nx, ny, static_cast<double>(std::max(nx, ny)) / 16.0, 6)) {
        nlohmann::ordered_json f = estimate(grid.x.name, grid.x.coordinate(m.x), grid.y.name, grid.y.coordinate(m.y));
        f["uncertainty_" + grid.x.name] = 2 * grid.x.half_spacing(m.x);
        f["uncertainty_" + grid.y.name] = 2 * grid.y.half_spacing(m.y);
        f["map_min_speed"] = m.value;
        f["refined"] = false;
        jf.push_back(f);
        overlay.points.push_back({m.x, m.y, 1.5, 1.5});
      }
    } else {
      const FocalSearch found =
          search_focal_points(speeds, job, axis_named(job, grid.x.name), axis_named(job, grid.y.name), a.search, integrating());
      for (const FocalCandidate& c : found.focal_points) {
        const RefinedFocalPoint& r = c.refined;
        nlohmann::ordered_json f = estimate(grid.x.name, r.x, grid.y.name, r.y);
        f["uncertainty_" + grid.x.name] = r.uncertainty_x;
        f["uncertainty_" + grid.y.name] = r.uncertainty_y;
        f["map_min_speed"] = c.map_min_speed;
        f["refined"] = true;
        f["map_estimate"] = estimate(grid.x.name, c.x, grid.y.name, c.y);
        f["min_speeds"] = r.min_speeds;
        f["estimates"] = {{grid.x.name, r.xs}, {grid.y.name, r.ys}};
        jf.push_back(f);
        spdlog::info("focal point {} = {:.10f} +- {:.2g}, {} = {:.10f} +- {:.2g} (min_speed {:.3g}; from the map's {:.6f}, {:.6f})",
                     grid.x.name, r.x, r.uncertainty_x, grid.y.name, r.y, r.uncertainty_y, r.min_speeds.back(), c.x, c.y);
        overlay.points.push_back({grid.x.index_of(r.x), grid.y.index_of(r.y), 1.5, 1.5});
      }
      for (const FocalCandidate& c : found.rejected) {
        nlohmann::ordered_json f = estimate(grid.x.name, c.x, grid.y.name, c.y);
        f["map_min_speed"] = c.map_min_speed;
        f["why"] = c.verdict;
        f["screened_min_speeds"] = c.screened.min_speeds;
        if (!c.refined.min_speeds.empty()) f["refined_min_speeds"] = c.refined.min_speeds;
        jr.push_back(f);
      }
      search = {{"threshold", found.threshold}, {"threshold_of_median", a.search.threshold},
                {"candidates", found.focal_points.size() + found.rejected.size()}, {"problems_integrated", found.problems},
                {"problems_per_candidate", {{"screening", static_cast<long long>(a.search.screen.levels) * a.search.screen.cells * a.search.screen.cells},
                                            {"refinement", static_cast<long long>(a.search.refine.levels) * a.search.refine.cells * a.search.refine.cells}}}};
      spdlog::info("focal points: {} of {} candidates (local minima of min_speed below {:.3g}); {} problems integrated",
                   found.focal_points.size(), found.focal_points.size() + found.rejected.size(), found.threshold, found.problems);
    }
  }

  nlohmann::ordered_json j;
  j["atlas"] = a.query.atlas;
  j["field"] = a.query.field;
  j["selection"] = grid.selection;
  j["order"] = order;
  j["x"] = {{"name", grid.x.name}, {"unit", grid.x.unit}, {"size", nx}};
  j["y"] = {{"name", grid.y.name}, {"unit", grid.y.unit}, {"size", ny}};
  j["criteria"] = {{"zero", a.jumps.zero}, {"jump", a.jumps.jump}, {"ratio", a.jumps.ratio}, {"min_points", a.jumps.min_points}};
  j["point_uncertainty"] =
      sampling.is_null() ? "half a cell along each axis: a point lies between the two cells it separates"
                         : fmt::format("a point lies on the edge between two cells, within {:g} of a cell of where the line crosses it "
                                       "(half the last bisection interval)", std::ldexp(1.0, -(sampling["depth"].get<int>() + 1)));
  if (!sampling.is_null()) j["line_sampling"] = sampling;
  if (!tracing.is_null()) j["line_tracing"] = tracing;
  nlohmann::ordered_json jl = nlohmann::ordered_json::array();
  double total_length = 0;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const Polyline& l = lines[n];
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    double length = 0;
    for (std::size_t i = 0; i < l.size(); ++i) {
      const double x = grid.x.coordinate(l[i].x), y = grid.y.coordinate(l[i].y);
      pts.push_back({x, y});
      if (i > 0) length += std::hypot(x - grid.x.coordinate(l[i - 1].x), y - grid.y.coordinate(l[i - 1].y));
    }
    total_length += length;
    jl.push_back({{"order", order}, {"closed", l.size() > 2 && l.front().x == l.back().x && l.front().y == l.back().y},
                  {"length", length}, {"traced", n >= from_map}, {"points", pts}});
  }
  j["lines"] = jl;
  j["focal_points"] = jf;
  j["rejected_candidates"] = jr;
  if (!search.is_null()) j["focal_search"] = search;
  std::ofstream out(a.out);
  if (!out) throw InputError("cannot write " + a.out);
  out << j.dump() << "\n";
  if (!out) throw InputError("cannot write " + a.out);
  spdlog::info("{}: {} grazing lines of order {} (total length {:.4g}), {} focal points", a.out, lines.size(), order, total_length,
               jf.size());

  if (!a.png.empty()) {
    RenderArguments r;
    r.query = a.query;
    r.out = a.png;
    r.palette = "whitered";
    r.low = 0;
    r.high = 1.5;
    render_field(grid, fmt::format("|{}|, grazing lines G({}) in blue, focal points in black", a.query.field, order), r, overlay);
  }
}

}  // namespace odeatlas
