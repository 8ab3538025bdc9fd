// What this binary is: version and build configuration, for --version and for every atlas.
#pragma once

#include <string>

namespace odeatlas {

std::string version_string();
/// Several lines: version, CUDA or not and its architectures, MPI and HDF5 library versions.
std::string build_description();

}  // namespace odeatlas
