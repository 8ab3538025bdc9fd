// What this binary is: version and build configuration, for --version and for every atlas.
#pragma once

#include <string>

namespace odeatlas {

std::string version_string();
/// Several lines: version, CUDA or not and its architectures, MPI and HDF5 library versions.
std::string build_description();
/// The first line of a build description, "odeatlas VERSION" (of this build's, or of an
/// atlas's `code_version`).
inline std::string build_name(const std::string& description) { return description.substr(0, description.find('\n')); }

}  // namespace odeatlas
