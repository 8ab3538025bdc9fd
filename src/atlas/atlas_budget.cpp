// The budget of an atlas (see atlas_budget.hpp).
#include "src/atlas/atlas_budget.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>

#include "src/atlas/atlas.hpp"
#include "src/atlas/field_layout.hpp"
#include "src/model_catalog.hpp"
#include "src/util/disk_space.hpp"
#include "src/util/errors.hpp"

namespace odeatlas {
namespace {

/// Bytes per chunk of the chunk index (a B-tree entry and its share of the nodes; measured on
/// HDF5 1.10: about 40 B, rounded up).
constexpr double index_bytes_per_chunk = 64;
/// Bytes per tile of the progress tables: done flag, 7 status counts, provenance strings.
constexpr double progress_bytes_per_tile = 1 + 7 * 8 + provenance_backend_chars + provenance_build_chars + provenance_host_chars;

}  // namespace

AtlasBudget atlas_budget(const Job& job, const ScanSpace& space, int workers) {
  const ModelInfo& model = find_model(job.model);
  AtlasBudget b;
  const double members = job.ensemble.present ? static_cast<double>(job.ensemble.count) : 1.0;
  double per_problem = 0;
  // Chunks are tiles, allocated whole (also where the tile sticks out of the grid).
  double tile_volume = 1;
  for (long long d : space.tile_shape()) tile_volume *= static_cast<double>(d);
  const double tile_members = job.ensemble.present ? static_cast<double>(space.tile_shape().back()) : 1.0;
  for (const FieldLayout& f : field_layouts(job, model)) {
    const double entries = static_cast<double>(space.tile_count()) * (f.per_grid_point ? tile_volume / tile_members : tile_volume);
    b.atlas_bytes += entries * field_entry_bytes(f);
    per_problem += field_entry_bytes(f) / (f.per_grid_point ? members : 1.0);
    b.chunks += space.tile_count();
  }
  const double tiles = static_cast<double>(space.tile_count());
  b.atlas_bytes += static_cast<double>(b.chunks) * index_bytes_per_chunk + tiles * progress_bytes_per_tile;
  double coords = 0;
  for (const Axis& a : job.axes) coords += static_cast<double>(a.size() * static_cast<long long>(a.targets.size())) * 8.0;
  b.atlas_bytes += coords + static_cast<double>(job.text.size()) + 64e3;  // attributes, headers

  // A rank holds every axis's values, the tile tables, and per tile in flight its batch (the
  // request and every result row, about 4 state rows, the section ring) and the atlas's copies.
  const double dim = model.dimension, np = static_cast<double>(job.parameters.size());
  const double ring = kept_section_points(job) * dim;
  const double batch_per_problem = 8.0 * (np + 6 * dim + ring + 16 + static_cast<double>(model.events.size()));
  const double tile = static_cast<double>(std::min<long long>(job.tile_size, space.problem_count()));
  b.rank_memory_bytes = coords + tiles * 32.0 + (workers + 1) * tile * (2 * batch_per_problem + 2 * per_problem) + 64e6;
  return b;
}

std::string budget_problem(const Job& job, const ScanSpace& space, const AtlasBudget& budget, const std::string& path,
                           double max_atlas_bytes, int ranks_on_node) {
  const double problems = static_cast<double>(space.problem_count());
  if (problems > max_problems)
    return fmt::format("{}: {:.4g} problems; one atlas holds at most {:.0e}", job.source, problems, max_problems);
  if (static_cast<double>(space.tile_count()) > max_tiles)
    return fmt::format("{}: {} tiles of up to {} problems; one atlas holds at most {:.0e} tiles (raise output.tile_size)",
                       job.source, space.tile_count(), job.tile_size, max_tiles);
  const std::string size = format_bytes(budget.atlas_bytes);
  if (max_atlas_bytes > 0 && budget.atlas_bytes > max_atlas_bytes)
    return fmt::format("{}: the atlas would take about {} ({:.4g} problems), above --max-atlas-size {}", path, size, problems,
                       format_bytes(max_atlas_bytes));
  const FileSystemSpace fs = file_system_of(path);
  if (fs.known && budget.atlas_bytes > fs.free_bytes)
    return fmt::format("no space left on {} for {}: the atlas needs about {}, {} free", describe_file_system(fs, path), path,
                       size, format_bytes(fs.free_bytes));
  const double memory = available_memory_bytes(), needed = budget.rank_memory_bytes * std::max(1, ranks_on_node);
  if (memory > 0 && needed > memory)
    return fmt::format("{}: the scan needs about {} of host memory per rank ({} rank(s) on this node), {} available",
                       job.source, format_bytes(budget.rank_memory_bytes), ranks_on_node, format_bytes(memory));
  return "";
}

double parse_size(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit = text.substr(used);
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!unit.empty() && unit.back() == 'b' && unit != "b") unit.pop_back();  // "GB" as "G", "GiB" as "Gi"
  const struct { const char* name; double factor; } units[] = {
      {"", 1}, {"b", 1}, {"k", 1e3}, {"m", 1e6}, {"g", 1e9}, {"t", 1e12}, {"p", 1e15},
      {"ki", 1024.0}, {"mi", 1048576.0}, {"gi", 1073741824.0}, {"ti", 1099511627776.0}};
  if (used > 0 && std::isfinite(value) && value > 0)
    for (const auto& u : units)
      if (unit == u.name) return value * u.factor;
  throw InputError(option + ": expected a size such as 500G, 2T or 750GiB, got '" + text + "'");
}

}  // namespace odeatlas
