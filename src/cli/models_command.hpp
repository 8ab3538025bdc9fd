// `odeatlas models`: the registered models, their parameters and events.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace odeatlas {

struct ModelsArguments {
  std::string model_file;  ///< describe this model file's model alone (compiled at run time)
  std::string job;         ///< describe the model of this job alone
  bool source = false;     ///< print the model's source (with --job or --model-file) instead
  std::vector<std::string> sets;  ///< KEY=VALUE overrides of the job (as `run --set`)
  int cuda_arch = 0;  ///< compile the model's CUDA kernels for sm_N (NVRTC) and report their resources
};

/// Every built-in model, or the one of a model file or a job; or that model's source text.
void print_models(std::ostream& out, const ModelsArguments& args);

}  // namespace odeatlas
