// `odeatlas upgrade ATLAS.h5 [--out NEW.h5]`: converts an atlas of an earlier layout into the
// current one (docs/atlas.md), its results kept, so that this build reads and resumes it.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace odeatlas {

struct UpgradeArguments {
  std::string atlas;
  std::string out;  ///< "" : in place
};

CLI::App* add_upgrade_command(CLI::App& app, UpgradeArguments& args);

/// Converts it, holding the locks of both paths (a run writing either is refused); the exit
/// code: 0 converted or already current, 2 bad input, 75 stopped by a signal (nothing changed).
int upgrade(const UpgradeArguments& args);

}  // namespace odeatlas
