// Models given at run time (a model file, or the model source kept in an atlas's job): compiled
// once into the cache (src/runtime/object_cache.hpp), loaded, and registered beside the built-in
// models under a key of their own, "NAME@HASH", so that a model file may share a built-in's name.
#pragma once

#include "src/model_catalog.hpp"
#include "src/runtime/model_source.hpp"

namespace odeatlas {

/// The model of `source`, compiled (or from the cache), loaded and registered: its info, named
/// by its key. InputError for a model that does not compile or load, naming its origin.
const ModelInfo& load_runtime_model(const ModelSource& source);

/// The key of the model's compiled objects in the cache: its source and type, the toolchain, the
/// headers and this odeatlas.
std::string runtime_model_key(const ModelSource& source);

}  // namespace odeatlas
