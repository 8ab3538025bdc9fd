// spdlog set-up: one stderr logger whose lines carry the MPI rank.
#include "src/util/logging.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>

#include "src/util/errors.hpp"

namespace odeatlas {

int launcher_rank() {
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "SLURM_PROCID"})
    if (const char* v = std::getenv(var)) return std::atoi(v);
  return 0;
}

void init_logging(int rank, const std::string& level) {
  auto logger = spdlog::stderr_logger_mt("odeatlas");
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [rank " + std::to_string(rank) + "] [%l] %v");
  const auto lv = spdlog::level::from_str(level);
  if (lv == spdlog::level::off && level != "off")
    throw InputError("unknown log level '" + level + "' (trace, debug, info, warn, error, critical, off)");
  logger->set_level(lv);
  spdlog::set_default_logger(logger);
}

}  // namespace odeatlas
