// `odeatlas upgrade` (see upgrade_command.hpp).
#include "src/cli/upgrade_command.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <memory>

#include "src/atlas/atlas.hpp"
#include "src/atlas/atlas_lock.hpp"
#include "src/atlas/atlas_upgrade.hpp"
#include "src/run/signals.hpp"
#include "src/util/errors.hpp"
#include "src/util/output_path.hpp"

namespace odeatlas {

CLI::App* add_upgrade_command(CLI::App& app, UpgradeArguments& a) {
  CLI::App* c = app.add_subcommand("upgrade", "convert an atlas of an earlier layout (odeatlas-atlas-1) into the current one, its results kept");
  c->add_option("atlas", a.atlas, "the atlas")->required();
  c->add_option("--out", a.out, "write the converted atlas here and leave ATLAS as it is (default: convert it in place)");
  return c;
}

int upgrade(const UpgradeArguments& a) {
  const std::string target = a.out.empty() ? a.atlas : a.out;
  if (const std::string folder = output_folder_problem(target, "--out"); !folder.empty()) throw InputError(folder);
  install_stop_handlers();
  std::unique_ptr<AtlasLock> source_lock = AtlasLock::acquire(a.atlas);  // InputError names a run writing it
  remove_on_forced_stop(source_lock->path());
  std::unique_ptr<AtlasLock> target_lock;
  if (target != a.atlas) {
    target_lock = AtlasLock::acquire(target);
    remove_on_forced_stop(target_lock->path());
    if (inspect_atlas(target).exists) throw InputError(target + " exists: choose another --out (nothing was written)");
  }
  const std::string tmp = creating_path(target);
  remove_on_forced_stop(tmp);
  try {
    const UpgradeReport r = upgrade_atlas(a.atlas, target, &stop_requested());
    if (r.already_current) {
      spdlog::info("{} is in the current layout ({}): nothing to do", a.atlas, atlas_format);
      return 0;
    }
    spdlog::info("converted {} to the layout {}{}: {} of {} tiles done, their results kept; `odeatlas run {} --out {}` resumes it",
                 a.atlas, atlas_format, target == a.atlas ? "" : " as " + target, r.tiles_kept, r.tiles,
                 r.job_source.empty() ? "JOB" : r.job_source, target);
    return 0;
  } catch (const CreationStopped&) {
    spdlog::warn("stopped: {} is as it was", a.atlas);
    return exit_interrupted;
  }
}

}  // namespace odeatlas
