// Reads a job file (TOML) with `--set key=value` overrides into a checked Job.
#pragma once

#include <string>
#include <vector>

#include "src/job/job.hpp"

namespace odeatlas {

/// Parses `text` (named `source` in messages) with the overrides applied in order. Every
/// problem (TOML syntax, unknown key, wrong type, empty axis, out-of-range value) is an
/// InputError "SOURCE:LINE: KEY: what is wrong" (or "--set KEY=VALUE: ..." for an override).
Job parse_job(const std::string& text, const std::string& source, const std::vector<std::string>& overrides = {});

/// Reads the file and parses it; InputError when it cannot be read.
Job load_job(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace odeatlas
