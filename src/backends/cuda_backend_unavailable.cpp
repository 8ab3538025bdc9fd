// Stands in for the CUDA backend in builds configured without CUDA.
#include <stdexcept>

#include "src/backends/backend.hpp"

namespace odeatlas {

bool cuda_usable(std::string* why) {
  if (why) *why = "this build of odeatlas has no CUDA backend (configure with -DODEATLAS_CUDA=ON)";
  return false;
}

int cuda_device_count() { return 0; }

std::unique_ptr<Backend> make_cuda_backend(int, int) {
  std::string why;
  cuda_usable(&why);
  throw std::runtime_error("CUDA backend unavailable: " + why);
}

}  // namespace odeatlas
