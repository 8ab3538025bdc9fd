// A model given at run time: the text of a model header (docs/models.md, "The model contract")
// and where it came from, for messages and provenance.
#pragma once

#include <string>

namespace odeatlas {

struct ModelSource {
  std::string text;
  std::string origin;  ///< the model file's path, or where the text was kept (an atlas's job_text)
};

/// Reads a model file; InputError when it cannot be read.
ModelSource read_model_file(const std::string& path);

/// The qualified C++ type of the model the header defines: the struct or class (not nested in
/// another) that declares a `static constexpr const char* name`, in the namespace blocks around
/// it (one model a file).
/// InputError naming the file when there is none, or more than one.
std::string model_type(const ModelSource& source);

}  // namespace odeatlas
