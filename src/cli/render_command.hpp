// `odeatlas render ATLAS.h5 --field F [--select DIM=VALUE ...] --out F.png`: a field over two
// dimensions of an atlas, as a labelled PNG with a colour bar or legend.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace odeatlas {

struct RenderArguments {
  std::string atlas, field, out;
  std::vector<std::string> selects;  ///< DIM=VALUE (nearest coordinate), DIM=#INDEX, or a name (component=y2)
  std::vector<std::string> wheres;   ///< FIELD=VALUE: keep only problems whose FIELD has VALUE
  std::string reduce = "max";        ///< over the remaining dimensions (members): max, min, mean, first
  std::string palette = "auto";
  bool absolute = false;             ///< colour |value| (y2E is negative at an impact)
  std::optional<double> low, high;   ///< colour range (default: the data's)
};

CLI::App* add_render_command(CLI::App& app, RenderArguments& args);

/// Writes the PNG; InputError for unknown fields, dimensions, values or palettes.
void render_field(const RenderArguments& args);

}  // namespace odeatlas
