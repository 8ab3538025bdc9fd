// A job's [refine] table (docs/jobs.md, "Adaptive scans"), read and checked against the job's
// axes, fields and model: each mistake an InputError naming the file, line and key.
#pragma once

#include "src/job/job.hpp"
#include "src/job/toml_reader.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {

/// The refinement the table asks for; `job` is complete but for it (axes, fields, components).
RefineSettings read_refine_table(const Reader& r, const toml::table& t, const Job& job, const ModelInfo& model);

}  // namespace odeatlas
